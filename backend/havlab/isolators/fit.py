"""Identify an isolator's stiffness and damping from two rides: one on the bare handle, one with the isolator.

The accelerometer on the isolator sits where the fingers grip; on the bare handle the fingers move with the
handle. So the measured ratio of the two rides' third-octave band RMS values (isolator ride over bare ride) is
modelled as the 5-DOF handle-motion transmissibility from the handle (mass 5) to the fingers (mass 4),

    T(f) = z_5 / (z_5 + D_hand(f)),   z_5 = k_5 + i 2 pi f c_5,

with D_hand the dynamic stiffness of the 4-DOF hand chain at the fingers (`havlab.biodynamics.isolator_variants`).
The isolator's mass m_5 moves with the handle and does not enter T: only k_5 and c_5 are identifiable this way.

Per band b (IEC 61260-1 base-10 third octaves, 6.3-1250 Hz by default) the model value is the band RMS ratio that
T produces on the bare ride's own spectrum, R_b = sqrt(sum_{j in b} |T(f_j)|^2 P_j / sum_{j in b} P_j), not |T| at
the band centre (the bands are 23 % wide and T changes across them). Bands where either ride is more than
`noise_floor_db` below its strongest band in the range are dropped (too little signal for a ratio).

`scipy.optimize.least_squares` (trust-region reflective) minimises the log-magnitude residuals
ln R_b(k, c) - ln R_b,measured over ln k and ln c, started from the best point of a coarse grid (the residual
surface has long, flat valleys; the grid keeps the start out of the wrong one). Uncertainties come from the
Jacobian at the solution: cov(ln k, ln c) = s^2 (J^T J)^-1 with s^2 = sum r^2 / (m - 2), so sigma_k = k sigma_ln k.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from havlab.biodynamics import PAPER_4DOF, PAPER_ISOLATOR, ParameterSet, isolator_variants
from havlab.isolators.ride import RideError, RideSpectrum, ride_spectrum, transmissibility_with_dc
from havlab.jsonsafe import finite_or_none
from havlab.signals import reduction_percent, third_octave_bands, wh_response
from havlab.signals.spectra import HAND_ARM_BAND_MAX_HZ, HAND_ARM_BAND_MIN_HZ
from havlab.signals.weighting import WH_MIN_SAMPLE_RATE_HZ

DEFAULT_NOISE_FLOOR_DB = -50.0
#: Search box of the fit [N/m], [N s/m]: wide enough for rubber layers, gels and air cushions.
STIFFNESS_BOUNDS_N_PER_M = (1.0, 1e8)
DAMPING_BOUNDS_NS_PER_M = (1e-3, 1e5)
_GRID_POINTS = 25
MIN_BANDS = 3


class FitError(ValueError):
    """The isolator cannot be fitted from these rides (too few usable bands, bad inputs); the message says why."""


@dataclass(frozen=True)
class IsolatorFit:
    """Fitted isolator (k_5 [N/m], c_5 [N s/m]) with 1-sigma uncertainties and the fit's evidence.

    band_nominal_hz / measured / model: every band in the range (NaN where unusable); used: the fitted bands.
    r_squared: of the log band ratios; rms_log_error_db: RMS residual in dB (20 log10).
    Reductions in % (paper Table 3 form) over the whole rides: measured from the two recordings, predicted
    from the bare ride through the fitted model; weighted (Wh, ISO 5349-1) ones are None below 5 kHz.
    """

    hand: str
    stiffness_n_per_m: float
    damping_ns_per_m: float
    stiffness_uncertainty_n_per_m: float
    damping_uncertainty_ns_per_m: float
    correlation: float
    r_squared: float
    rms_log_error_db: float
    n_bands: int
    band_range_hz: tuple[float, float]
    band_nominal_hz: np.ndarray
    measured_transmissibility: np.ndarray
    model_transmissibility: np.ndarray
    used: np.ndarray
    measured_reduction_percent: float
    predicted_reduction_percent: float
    measured_weighted_reduction_percent: float | None
    predicted_weighted_reduction_percent: float | None
    iterations: int
    message: str


@dataclass(frozen=True)
class _BandModel:
    """Bins of the bare ride that fall in each usable band, for R_b(k, c)."""

    frequencies_hz: np.ndarray  # bins inside the usable bands
    power: np.ndarray
    band_of_bin: np.ndarray  # index into the usable bands
    band_power: np.ndarray


def band_power_from_spectrum(spectrum: RideSpectrum, lower_hz: np.ndarray, upper_hz: np.ndarray) -> np.ndarray:
    """Power [(m/s^2)^2] of a binned ride spectrum in each band [lower, upper) (bins assigned by their centre)."""
    f = spectrum.frequencies_hz
    edges = np.column_stack([lower_hz, upper_hz])
    return np.array([spectrum.power_m2_per_s4[(f >= lo) & (f < hi)].sum() for lo, hi in edges])


def _usable(bare_bp: np.ndarray, iso_bp: np.ndarray, inside: np.ndarray, noise_floor_db: float) -> np.ndarray:
    ok = inside & (bare_bp > 0) & (iso_bp > 0)
    if not ok.any():
        return ok
    floor = 10 ** (noise_floor_db / 10.0)  # power ratio
    return ok & (bare_bp >= floor * bare_bp[ok].max()) & (iso_bp >= floor * iso_bp[ok].max())


def model_band_transmissibility(
    hand: ParameterSet,
    stiffness_n_per_m: np.ndarray,
    damping_ns_per_m: np.ndarray,
    spectrum: RideSpectrum,
    lower_hz: np.ndarray,
    upper_hz: np.ndarray,
) -> np.ndarray:
    """R_b = sqrt(sum |T|^2 P / sum P) over the bins of `spectrum` in each band, for P isolator variants (P, B)."""
    k = np.atleast_1d(np.asarray(stiffness_n_per_m, dtype=float))
    c = np.atleast_1d(np.asarray(damping_ns_per_m, dtype=float))
    model = _band_model(spectrum, np.asarray(lower_hz), np.asarray(upper_hz))
    return _model_ratio(hand, model, k, c)


def _band_model(spectrum: RideSpectrum, lower_hz: np.ndarray, upper_hz: np.ndarray) -> _BandModel:
    f = spectrum.frequencies_hz
    band = np.full(f.size, -1)
    for b, (lo, hi) in enumerate(zip(lower_hz, upper_hz, strict=True)):
        band[(f >= lo) & (f < hi)] = b
    sel = band >= 0
    p = spectrum.power_m2_per_s4[sel]
    bp = np.bincount(band[sel], weights=p, minlength=lower_hz.size)
    return _BandModel(frequencies_hz=f[sel], power=p, band_of_bin=band[sel], band_power=bp)


def _model_ratio(hand: ParameterSet, model: _BandModel, k: np.ndarray, c: np.ndarray) -> np.ndarray:
    t = isolator_variants(hand, PAPER_ISOLATOR["mass_kg"], k, c, model.frequencies_hz).fingers_transmissibility
    weighted = (t.real**2 + t.imag**2) * model.power  # (P, bins)
    n_b = model.band_power.size
    out = np.empty((k.size, n_b))
    for j in range(k.size):
        out[j] = np.bincount(model.band_of_bin, weights=weighted[j], minlength=n_b)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(out / model.band_power)


def _reductions(
    hand: ParameterSet, k: float, c: float, bare: RideSpectrum, iso: RideSpectrum
) -> tuple[float, float, float | None, float | None]:
    t2 = np.abs(isolator_variants(hand, PAPER_ISOLATOR["mass_kg"], [k], [c],
                                  np.maximum(bare.frequencies_hz, 1e-9)).fingers_transmissibility[0]) ** 2
    pred_ms = float(t2 @ bare.power_m2_per_s4)
    measured = float(reduction_percent(np.sqrt(iso.mean_square_m2_per_s4), np.sqrt(bare.mean_square_m2_per_s4)))
    predicted = float(reduction_percent(np.sqrt(pred_ms), np.sqrt(bare.mean_square_m2_per_s4)))
    if min(bare.sample_rate_hz, iso.sample_rate_hz) < WH_MIN_SAMPLE_RATE_HZ:
        return measured, predicted, None, None
    wb = np.abs(wh_response(bare.frequencies_hz)) ** 2 * bare.power_m2_per_s4
    wi = np.abs(wh_response(iso.frequencies_hz)) ** 2 * iso.power_m2_per_s4
    m_w = float(reduction_percent(np.sqrt(wi.sum()), np.sqrt(wb.sum())))
    p_w = float(reduction_percent(np.sqrt(t2 @ wb), np.sqrt(wb.sum())))
    return measured, predicted, m_w, p_w


def fit_isolator_spectra(
    bare: RideSpectrum,
    isolator: RideSpectrum,
    *,
    hand: ParameterSet = PAPER_4DOF,
    band_range_hz: tuple[float, float] = (HAND_ARM_BAND_MIN_HZ, HAND_ARM_BAND_MAX_HZ),
    noise_floor_db: float = DEFAULT_NOISE_FLOOR_DB,
) -> IsolatorFit:
    """Fit k_5, c_5 to the band ratio isolator / bare of two binned ride spectra (see module doc)."""
    lo_hz, hi_hz = (float(v) for v in band_range_hz)
    if not (0 < lo_hz <= hi_hz):
        raise FitError(f"band_range_hz must satisfy 0 < low <= high, got {band_range_hz}")
    bands = third_octave_bands(lo_hz, hi_hz)
    nyquist = min(bare.sample_rate_hz, isolator.sample_rate_hz) / 2.0
    inside = bands.upper_hz <= nyquist
    bare_bp = band_power_from_spectrum(bare, bands.lower_hz, bands.upper_hz)
    iso_bp = band_power_from_spectrum(isolator, bands.lower_hz, bands.upper_hz)
    used = _usable(bare_bp, iso_bp, inside, noise_floor_db)
    n_used = int(used.sum())
    if n_used < MIN_BANDS:
        raise FitError(
            f"only {n_used} third-octave band(s) between {lo_hz:g} and {hi_hz:g} Hz carry enough signal in both "
            f"rides (noise floor {noise_floor_db:g} dB below the strongest band, below Nyquist {nyquist:g} Hz); "
            f"a fit of stiffness and damping needs at least {MIN_BANDS}"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        measured_all = np.where(bare_bp > 0, np.sqrt(iso_bp / np.where(bare_bp > 0, bare_bp, 1.0)), np.nan)
    measured = measured_all[used]
    model = _band_model(bare, bands.lower_hz[used], bands.upper_hz[used])
    log_meas = np.log(measured)

    # Coarse grid start (vectorised: one isolator_variants call), then least squares in log parameters.
    lk = np.linspace(*np.log(STIFFNESS_BOUNDS_N_PER_M), _GRID_POINTS)
    lc = np.linspace(*np.log(DAMPING_BOUNDS_NS_PER_M), _GRID_POINTS)
    gk, gc = (a.ravel() for a in np.meshgrid(lk, lc, indexing="ij"))
    grid = np.log(_model_ratio(hand, model, np.exp(gk), np.exp(gc))) - log_meas
    best = int(np.nanargmin(np.nansum(grid**2, axis=1)))
    x0 = np.array([gk[best], gc[best]])

    def residuals(theta: np.ndarray) -> np.ndarray:
        k, c = np.exp(theta)
        return np.log(_model_ratio(hand, model, np.array([k]), np.array([c]))[0]) - log_meas

    lower = np.log([STIFFNESS_BOUNDS_N_PER_M[0], DAMPING_BOUNDS_NS_PER_M[0]])
    upper = np.log([STIFFNESS_BOUNDS_N_PER_M[1], DAMPING_BOUNDS_NS_PER_M[1]])
    res = least_squares(residuals, x0, bounds=(lower, upper), method="trf", x_scale=1.0, xtol=1e-12, ftol=1e-12,
                        gtol=1e-12)
    k_fit, c_fit = (float(v) for v in np.exp(res.x))
    r = res.fun
    dof = max(n_used - 2, 1)
    s2 = float(r @ r) / dof
    jtj = res.jac.T @ res.jac
    try:
        cov = s2 * np.linalg.inv(jtj)
    except np.linalg.LinAlgError:
        cov = np.full((2, 2), np.inf)
    sig = np.sqrt(np.abs(np.diag(cov)))
    corr = float(cov[0, 1] / (sig[0] * sig[1])) if np.all(np.isfinite(sig)) and np.all(sig > 0) else float("nan")
    ss_tot = float(np.sum((log_meas - log_meas.mean()) ** 2))
    r2 = 1.0 - float(r @ r) / ss_tot if ss_tot > 0 else float("nan")
    model_all = np.full(bands.nominal_hz.size, np.nan)
    full_model = _band_model(bare, bands.lower_hz[inside], bands.upper_hz[inside])
    model_all[inside] = _model_ratio(hand, full_model, np.array([k_fit]), np.array([c_fit]))[0]
    meas_red, pred_red, meas_w, pred_w = _reductions(hand, k_fit, c_fit, bare, isolator)
    nominal = bands.nominal_hz[used]
    return IsolatorFit(
        hand=hand.name,
        stiffness_n_per_m=k_fit,
        damping_ns_per_m=c_fit,
        stiffness_uncertainty_n_per_m=float(k_fit * sig[0]),
        damping_uncertainty_ns_per_m=float(c_fit * sig[1]),
        correlation=corr,
        r_squared=r2,
        rms_log_error_db=float(20.0 / np.log(10.0) * np.sqrt(np.mean(r**2))),
        n_bands=n_used,
        band_range_hz=(float(nominal[0]), float(nominal[-1])),
        band_nominal_hz=bands.nominal_hz,
        measured_transmissibility=np.where(inside, measured_all, np.nan),
        model_transmissibility=model_all,
        used=used,
        measured_reduction_percent=meas_red,
        predicted_reduction_percent=pred_red,
        measured_weighted_reduction_percent=meas_w,
        predicted_weighted_reduction_percent=pred_w,
        iterations=int(res.nfev),
        message=str(res.message),
    )


def fit_isolator(
    bare_accel: np.ndarray,
    isolator_accel: np.ndarray,
    *,
    fs: float,
    fs_isolator: float | None = None,
    hand: ParameterSet = PAPER_4DOF,
    band_range_hz: tuple[float, float] = (HAND_ARM_BAND_MIN_HZ, HAND_ARM_BAND_MAX_HZ),
    noise_floor_db: float = DEFAULT_NOISE_FLOOR_DB,
) -> IsolatorFit:
    """Fit the isolator (k_5 [N/m], c_5 [N s/m]) from a bare-handle ride and an isolator ride [m/s^2].

    fs: sample rate of the bare ride [Hz]; fs_isolator: of the isolator ride (default fs). The rides need not be
    equally long. hand: the 4-DOF hand chain (default the paper's Table 1). See the module doc for the method.
    """
    try:
        bare = ride_spectrum(bare_accel, fs=fs)
        iso = ride_spectrum(isolator_accel, fs=fs if fs_isolator is None else fs_isolator)
    except RideError as e:
        raise FitError(str(e)) from None
    return fit_isolator_spectra(bare, iso, hand=hand, band_range_hz=band_range_hz, noise_floor_db=noise_floor_db)


def isolated_transmissibility(hand: ParameterSet, stiffness_n_per_m: float, damping_ns_per_m: float,
                              frequencies_hz: np.ndarray) -> np.ndarray:
    """|T(f)| handle -> fingers of the hand plus an isolator (k, c) [dimensionless] (for plots of the fit)."""
    from havlab.biodynamics import with_isolator

    p = with_isolator(hand, mass_kg=PAPER_ISOLATOR["mass_kg"], stiffness_n_per_m=stiffness_n_per_m,
                      damping_ns_per_m=damping_ns_per_m)
    return np.abs(transmissibility_with_dc(p, np.asarray(frequencies_hz, dtype=float))[hand.n_dof - 1])


def fit_to_dict(fit: IsolatorFit) -> dict[str, Any]:
    """JSON-ready view of an IsolatorFit (the API's and `havlab fit-isolator --json`'s shape): k [N/m], c [N s/m],
    their 1-sigma uncertainties, fit quality, the band table, reductions [%]; NaN as None (JSON has no NaN)."""
    n = finite_or_none
    return {
        "hand": fit.hand,
        "stiffness_n_per_m": fit.stiffness_n_per_m,
        "damping_ns_per_m": fit.damping_ns_per_m,
        "stiffness_uncertainty_n_per_m": n(fit.stiffness_uncertainty_n_per_m),
        "damping_uncertainty_ns_per_m": n(fit.damping_uncertainty_ns_per_m),
        "correlation": n(fit.correlation),
        "r_squared": n(fit.r_squared),
        "rms_log_error_db": n(fit.rms_log_error_db),
        "n_bands": fit.n_bands,
        "band_range_hz": list(fit.band_range_hz),
        "bands": [
            {"nominal_hz": float(f), "measured": n(float(m)), "model": n(float(md)), "used": bool(u)}
            for f, m, md, u in zip(fit.band_nominal_hz, fit.measured_transmissibility, fit.model_transmissibility,
                                   fit.used, strict=True)
        ],
        "measured_reduction_percent": n(fit.measured_reduction_percent),
        "predicted_reduction_percent": n(fit.predicted_reduction_percent),
        "measured_weighted_reduction_percent": n(fit.measured_weighted_reduction_percent),
        "predicted_weighted_reduction_percent": n(fit.predicted_weighted_reduction_percent),
    }
