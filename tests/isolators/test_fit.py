"""Isolator identification: synthetic truth (a bare ride through a known isolator plus noise) is fitted back."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from havlab.biodynamics import PAPER_4DOF, PAPER_ISOLATOR, with_isolator
from havlab.isolators import FitError, fit_isolator, fit_to_dict, isolated_transmissibility, predict_ride
from tests.isolators.conftest import band_limited_ride, broadband_ride

FS = 5120.0


def isolator_ride(bare: np.ndarray, k: float, c: float, *, noise: float, seed: int = 11) -> np.ndarray:
    """The finger acceleration of the 5-DOF model driven by `bare` (what the accelerometer on the isolator reads),
    plus white measurement noise of `noise` x its RMS."""
    p = with_isolator(PAPER_4DOF, mass_kg=PAPER_ISOLATOR["mass_kg"], stiffness_n_per_m=k, damping_ns_per_m=c)
    y = predict_ride(p, bare, fs=FS, keep_signals=True).acceleration_m_per_s2[3]
    return y + noise * np.std(y) * np.random.default_rng(seed).standard_normal(y.size)


@pytest.mark.parametrize(
    ("k", "c"),
    [(PAPER_ISOLATOR["stiffness_n_per_m"], PAPER_ISOLATOR["damping_ns_per_m"]), (2.0e4, 50.0), (2.0e5, 20.0)],
    ids=["paper", "soft", "stiff"],
)
def test_synthetic_truth_is_fitted_back(k: float, c: float) -> None:
    """1 % noise, 30 s at 5120 Hz: the paper's isolator comes back within 1.7 % (k) and 0.1 % (c), the others
    within 0.05 %; asserted 3 % (the issue: "within a few percent")."""
    bare = broadband_ride(30.0, FS)
    iso = isolator_ride(bare, k, c, noise=0.01)
    fit = fit_isolator(bare, iso, fs=FS)
    assert_allclose(fit.stiffness_n_per_m, k, rtol=0.03)
    assert_allclose(fit.damping_ns_per_m, c, rtol=0.03)
    assert abs(fit.stiffness_n_per_m - k) < 4 * fit.stiffness_uncertainty_n_per_m + 1e-3 * k
    assert abs(fit.damping_ns_per_m - c) < 4 * fit.damping_uncertainty_ns_per_m + 1e-3 * c
    assert fit.r_squared > 0.999 and fit.rms_log_error_db < 0.1
    assert fit.band_range_hz == (6.3, 1250.0) and fit.n_bands == 24
    # the fitted model predicts the RMS reduction that the two "recordings" show
    assert abs(fit.predicted_reduction_percent - fit.measured_reduction_percent) < 0.5
    assert abs(fit.predicted_weighted_reduction_percent - fit.measured_weighted_reduction_percent) < 0.5


def test_noise_free_truth_is_recovered_closely() -> None:
    bare = broadband_ride(20.0, FS, seed=2)
    iso = isolator_ride(bare, 3.0e4, 120.0, noise=0.0)
    fit = fit_isolator(bare, iso, fs=FS)
    assert_allclose([fit.stiffness_n_per_m, fit.damping_ns_per_m], [3.0e4, 120.0], rtol=2e-3)
    used = fit.used
    assert_allclose(fit.model_transmissibility[used], fit.measured_transmissibility[used], rtol=2e-3)


def test_model_band_values_follow_the_closed_transmissibility() -> None:
    """Band model values lie near |T| at the band centres (the bands are narrow enough where T is smooth)."""
    bare = broadband_ride(20.0, FS, seed=3)
    iso = isolator_ride(bare, 2.0e4, 50.0, noise=0.0)
    fit = fit_isolator(bare, iso, fs=FS)
    t = isolated_transmissibility(PAPER_4DOF, fit.stiffness_n_per_m, fit.damping_ns_per_m, fit.band_nominal_hz)
    assert_allclose(fit.model_transmissibility, t, rtol=0.1)


def test_bands_without_signal_are_dropped() -> None:
    """A ride with no power above ~400 Hz: the bands up there are not used, the fit still works below."""
    bare = band_limited_ride(30.0, FS, band_hz=(4.0, 300.0), seed=4)
    iso = isolator_ride(bare, 2.0e4, 50.0, noise=0.0)
    fit = fit_isolator(bare, iso, fs=FS, noise_floor_db=-40.0)
    assert fit.band_range_hz[1] < 1250.0
    assert not fit.used[fit.band_nominal_hz >= 800].any()
    assert_allclose([fit.stiffness_n_per_m, fit.damping_ns_per_m], [2.0e4, 50.0], rtol=0.02)
    # the JSON view (API and CLI): unusable bands (NaN) are null, the rest as fitted
    out = fit_to_dict(fit)
    json.dumps(out, allow_nan=False)
    measured = [b["measured"] for b in out["bands"]]
    assert [m is None for m in measured] == np.isnan(fit.measured_transmissibility).tolist()
    assert out["stiffness_n_per_m"] == fit.stiffness_n_per_m and out["n_bands"] == int(fit.used.sum())


def test_too_few_bands_is_a_fit_error() -> None:
    bare = broadband_ride(5.0, FS)
    with pytest.raises(FitError, match="only 2 third-octave band"):
        fit_isolator(bare, bare, fs=FS, band_range_hz=(6.3, 8.0))
    with pytest.raises(FitError, match="band_range_hz"):
        fit_isolator(bare, bare, fs=FS, band_range_hz=(100.0, 10.0))
    with pytest.raises(FitError, match="not finite"):
        fit_isolator(np.full(100, np.nan), bare, fs=FS)
