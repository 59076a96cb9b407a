"""FFT amplitude, Welch PSD, third-octave bands: sine line heights, Parseval, scipy agreement, chunking."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from havlab.signals import (
    WelchAccumulator,
    amplitude_spectrum,
    band_power,
    psd,
    rms,
    spectrogram,
    third_octave_bands,
    third_octave_rms,
    wh_filter,
)

FS = 10240.0


def _t(seconds: float, fs: float = FS) -> np.ndarray:
    return np.arange(round(seconds * fs)) / fs


@pytest.mark.parametrize("window", ["hann", "boxcar", "flattop", "hamming"])
def test_sine_line_height_is_amplitude(window: str) -> None:
    t = _t(2.0)
    x = 1.7 * np.sin(2 * np.pi * 160.0 * t)  # on a bin (df = 0.5 Hz)
    s = amplitude_spectrum(x, fs=FS, window=window)
    k = np.argmax(s.values)
    assert_allclose(s.frequencies_hz[k], 160.0)
    assert_allclose(s.values[k], 1.7, rtol=1e-9)


def test_off_bin_sine_with_flattop_and_segment_average() -> None:
    t = _t(8.0)
    x = 0.8 * np.sin(2 * np.pi * 123.37 * t)
    s = amplitude_spectrum(x, fs=FS, window="flattop", nperseg=4096)
    assert_allclose(s.values.max(), 0.8, rtol=2e-3)  # flat-top scalloping < 0.02 dB


def test_parseval_full_fft_exact() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=4096) + 0.3
    s = psd(x, fs=FS, nperseg=4096)  # one segment
    w = signal.get_window("hann", 4096)
    df = s.frequencies_hz[1]
    assert_allclose(np.sum(s.values) * df, np.sum((x * w) ** 2) / np.sum(w**2), rtol=1e-12)
    box = WelchAccumulator(1, fs=FS, nperseg=4096, window="boxcar")
    box.update(x[None])
    assert_allclose(np.sqrt(np.sum(box.psd().values) * df), rms(x), rtol=1e-12)


def test_parseval_welch_time_rms_equals_spectral_rms_equals_band_sum() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=round(60 * FS))
    s = psd(x, fs=FS)
    total = np.sum(s.values) * s.frequencies_hz[1]
    assert_allclose(np.sqrt(total), rms(x), rtol=3e-3)
    # third-octave bands tiling 0.1 Hz .. Nyquist plus the rest above 4 kHz carry all the power
    bands = third_octave_bands(0.1, 4000.0)
    lo = np.r_[-1.0, bands.upper_hz[:-1]]  # from below the DC line
    p = band_power(s.frequencies_hz, s.values, lo, bands.upper_hz)
    rest = band_power(s.frequencies_hz, s.values, np.array([bands.upper_hz[-1]]), np.array([FS]))
    assert_allclose(np.sum(p) + rest[0], total, rtol=1e-12)


def test_psd_matches_scipy_welch() -> None:
    rng = np.random.default_rng(2)
    x = rng.normal(size=(2, 100_000))
    s = psd(x, fs=FS, nperseg=8192)
    f, p = signal.welch(x, fs=FS, nperseg=8192, detrend=False)
    assert_allclose(s.frequencies_hz, f)
    assert_allclose(s.values, p, rtol=1e-10, atol=1e-18)


def test_chunked_welch_equals_whole() -> None:
    rng = np.random.default_rng(4)
    x = rng.normal(size=(3, 70_001))
    whole = WelchAccumulator(3, fs=FS, nperseg=4096, cross=True)
    whole.update(x)
    parts = WelchAccumulator(3, fs=FS, nperseg=4096, cross=True, batch_segments=3)
    for a in range(0, x.shape[1], 5000):
        parts.update(x[:, a : a + 5000])
    assert parts.n_segments == whole.n_segments == (70_001 - 4096) // 2048 + 1
    assert_allclose(parts.psd().values, whole.psd().values, rtol=1e-12)
    assert_allclose(parts.cross_spectral_matrix(), whole.cross_spectral_matrix(), rtol=1e-10, atol=1e-18)


def test_iec61260_base10_bands() -> None:
    b = third_octave_bands()
    assert b.nominal_hz[0] == 6.3 and b.nominal_hz[-1] == 1250.0 and b.nominal_hz.size == 24
    assert_allclose(b.centre_hz, 10 ** (np.arange(8, 32) / 10))
    assert_allclose(b.upper_hz / b.lower_hz, 10**0.1)
    assert_allclose(b.upper_hz[:-1], b.lower_hz[1:])  # contiguous
    assert_allclose(np.sqrt(b.lower_hz * b.upper_hz), b.centre_hz)
    wide = third_octave_bands(1.0, 20000.0)
    assert list(wide.nominal_hz[:4]) == [1.0, 1.25, 1.6, 2.0] and wide.nominal_hz[-1] == 20000.0


def test_third_octave_of_sines_and_wh_bands() -> None:
    t = _t(40.0)
    b = third_octave_bands()
    f80, f500 = b.centre_hz[11], b.centre_hz[19]
    x = 2.0 * np.sin(2 * np.pi * f80 * t) + 0.5 * np.sin(2 * np.pi * f500 * t)
    s = psd(x, fs=FS)
    band = third_octave_rms(s, b)
    assert_allclose(band[11], 2.0 / np.sqrt(2), rtol=1e-3)
    assert_allclose(band[19], 0.5 / np.sqrt(2), rtol=1e-3)
    others = np.delete(band, [11, 19])
    assert np.all(others < 1e-3)
    wband = third_octave_rms(s, b, weighting="wh")
    assert_allclose(wband[11], 0.202 * 2.0 / np.sqrt(2), rtol=4e-3)  # Table A.2 factor at 80 Hz
    assert_allclose(wband[19], 0.0314 * 0.5 / np.sqrt(2), rtol=4e-3)  # and at 500 Hz
    # spectral Wh (sum of weighted band powers) agrees with the time-domain filter
    y = wh_filter(x, fs=FS)[round(2 * FS) :]
    assert_allclose(np.sqrt(np.sum(wband**2)), rms(y), rtol=5e-3)


def test_bands_above_nyquist_are_nan() -> None:
    x = np.random.default_rng(0).normal(size=20_000)
    band = third_octave_rms(psd(x, fs=1000.0), third_octave_bands())
    assert np.isnan(band[-1]) and np.isfinite(band[0])
    with pytest.raises(ValueError, match="unknown weighting"):
        third_octave_rms(psd(x, fs=1000.0), third_octave_bands(), weighting="wk")


def test_spectrogram_matches_psd_on_average() -> None:
    rng = np.random.default_rng(6)
    x = rng.normal(size=200_000)
    sg = spectrogram(x, fs=FS, nperseg=2048)
    assert sg.psd.shape == (1025, sg.times_s.size)
    assert_allclose(np.sum(sg.psd.mean(axis=-1)) * sg.frequencies_hz[1], np.mean(x**2), rtol=1e-2)


def test_bands_narrower_than_the_line_spacing_are_nan() -> None:
    # 0.04 s at 50 kHz: df = 25 Hz, so bands narrower than 25 Hz (centres below ~108 Hz) cannot be resolved;
    # before, they reported a share of the neighbouring lines (for a 10-sample file, of the DC line).
    x = np.random.default_rng(7).normal(size=2000) + 3.0
    s = psd(x, fs=50_000.0)
    b = third_octave_bands()
    band = third_octave_rms(s, b)
    width = b.upper_hz - b.lower_hz
    assert_allclose(s.frequencies_hz[1], 25.0)
    assert np.all(np.isnan(band[width < 25.0])) and np.all(np.isfinite(band[width >= 25.0]))
    assert np.all(np.isnan(third_octave_rms(psd(x[:10], fs=25_600.0), b)))
