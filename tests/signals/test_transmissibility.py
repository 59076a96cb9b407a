"""Reduction %, transmissibility spectra and bands, TR_M/TR_H, H1 with coherence."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from havlab.signals import (
    band_means,
    band_transmissibility,
    frequency_response_h1,
    psd,
    reduction_percent,
    third_octave_bands,
    third_octave_rms,
    transmissibility_spectrum,
)

FS = 8192.0


def test_paper_table3() -> None:
    # paper Table 3: RMS without isolator 0.9162, silicon rubber 0.6063, nitrile rubber 0.8138
    red = reduction_percent(np.array([0.6063, 0.8138]), 0.9162)
    assert_allclose(np.round(red, 2), [33.82, 11.18])
    assert_allclose(red, [33.8245, 11.1766], atol=5e-5)
    with pytest.raises(ValueError, match="baseline RMS"):
        reduction_percent(1.0, 0.0)


def _filtered_noise(seconds: float = 60.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(11)
    x = rng.normal(size=round(seconds * FS))
    sos = signal.butter(2, [40.0, 400.0], btype="bandpass", fs=FS, output="sos")  # known "isolator"
    return x, signal.sosfilt(sos, x), sos


def test_h1_recovers_known_filter() -> None:
    x, y, sos = _filtered_noise()
    fr = frequency_response_h1(x, y, fs=FS, nperseg=4096)
    _, h_true = signal.sosfreqz(sos, worN=fr.frequencies_hz, fs=FS)
    sel = (fr.frequencies_hz > 20) & (fr.frequencies_hz < 1000)
    assert_allclose(np.abs(fr.h[sel]), np.abs(h_true[sel]), rtol=0.03, atol=2e-3)
    assert np.all(fr.coherence[sel] > 0.97)
    phase_err = np.angle(fr.h[sel] / h_true[sel])
    assert np.abs(phase_err).max() < 0.05
    # against scipy's own estimators
    _, pxy = signal.csd(x, y, fs=FS, nperseg=4096, detrend=False)
    _, pxx = signal.welch(x, fs=FS, nperseg=4096, detrend=False)
    _, coh = signal.coherence(x, y, fs=FS, nperseg=4096, detrend=False)
    assert_allclose(fr.h[1:], (pxy / pxx)[1:], rtol=1e-7)
    assert_allclose(fr.coherence[1:], coh[1:], rtol=1e-7)


def test_coherence_drops_with_uncorrelated_noise() -> None:
    x, y, _ = _filtered_noise(30.0)
    y_noisy = y + np.random.default_rng(2).normal(size=y.size) * 1.0
    fr = frequency_response_h1(x, y_noisy, fs=FS, nperseg=4096)
    k = np.argmin(np.abs(fr.frequencies_hz - 2000.0))  # filter gain ~0.2 there, noise dominates
    assert fr.coherence[k] < 0.2


def test_transmissibility_between_recordings_and_band_means() -> None:
    x, y, sos = _filtered_noise()
    t = transmissibility_spectrum(psd(x, fs=FS, nperseg=4096), psd(y, fs=FS, nperseg=4096))
    _, h = signal.sosfreqz(sos, worN=t.frequencies_hz, fs=FS)
    sel = (t.frequencies_hz > 20) & (t.frequencies_hz < 1000)
    assert_allclose(t.values[sel], np.abs(h[sel]), rtol=0.1)
    b = third_octave_bands()
    tr = band_transmissibility(third_octave_rms(psd(x, fs=FS), b), third_octave_rms(psd(y, fs=FS), b))
    _, hc = signal.sosfreqz(sos, worN=b.centre_hz, fs=FS)
    mid = (b.nominal_hz >= 50) & (b.nominal_hz <= 315)
    assert_allclose(tr[mid], np.abs(hc[mid]), rtol=0.08)
    means = band_means(b, tr)
    assert_allclose(means.tr_m, np.mean(tr[(b.nominal_hz >= 25) & (b.nominal_hz <= 200)]))
    assert_allclose(means.tr_h, np.mean(tr[(b.nominal_hz >= 200) & (b.nominal_hz <= 1250)]))
    assert np.isnan(band_transmissibility(np.array([0.0]), np.array([1.0]))[0])


def test_spectra_on_different_grids_are_refused() -> None:
    x = np.random.default_rng(0).normal(size=20_000)
    with pytest.raises(ValueError, match="one frequency grid"):
        transmissibility_spectrum(psd(x, fs=FS, nperseg=1024), psd(x, fs=FS, nperseg=2048))
