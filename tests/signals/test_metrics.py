"""RMS, peak, crest factor, running RMS and MTVV against closed forms and brute force."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from havlab.signals import SignalStats, crest_factor, mtvv, peak, rms, running_rms, time_window, vector_sum

FS = 2000.0


def _sine(a: float, f: float, seconds: float, fs: float = FS) -> np.ndarray:
    t = np.arange(round(seconds * fs)) / fs
    return a * np.sin(2 * np.pi * f * t)


def test_sine_rms_peak_crest() -> None:
    x = _sine(2.5, 50.0, 2.0)  # whole number of periods
    assert_allclose(rms(x), 2.5 / np.sqrt(2), rtol=1e-12)
    assert_allclose(peak(x), 2.5, rtol=1e-3)
    assert_allclose(crest_factor(x), np.sqrt(2), rtol=1e-3)


def test_square_wave_and_axes() -> None:
    x = np.sign(_sine(1.0, 10.0, 1.0) + 1e-9) * 3.0
    assert_allclose(rms(x), 3.0)
    assert_allclose(crest_factor(x), 1.0)
    both = np.vstack([x, 2 * x])
    assert_allclose(rms(both), [3.0, 6.0])
    assert np.isnan(crest_factor(np.zeros(10)))


def test_time_window_selects_samples() -> None:
    x = np.arange(100.0)
    w = time_window(x, fs=10.0, start_s=2.0, stop_s=5.0)
    assert_allclose(w, np.arange(20.0, 50.0))
    with pytest.raises(ValueError, match="empty time window"):
        time_window(x, fs=10.0, start_s=5.0, stop_s=5.0)


def test_vector_sum() -> None:
    assert vector_sum(3.0, 4.0, 12.0) == 13.0


def test_running_rms_against_brute_force() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=500)
    r = running_rms(x, fs=100.0, window_s=0.5)
    brute = np.array([np.sqrt(np.mean(x[k : k + 50] ** 2)) for k in range(500 - 49)])
    assert_allclose(r, brute, rtol=1e-10)
    assert_allclose(mtvv(x, fs=100.0, window_s=0.5), brute.max(), rtol=1e-10)


def test_mtvv_of_burst() -> None:
    # 0.5 s burst of a 1 m/s^2 amplitude sine in 10 s of silence: best 1 s window holds the whole burst
    x = np.zeros(round(10 * FS))
    x[4000:5000] = _sine(1.0, 40.0, 0.5)
    assert_allclose(mtvv(x, fs=FS), np.sqrt(0.5 * 0.5), rtol=1e-9)


def test_chunked_stats_equal_whole_array() -> None:
    rng = np.random.default_rng(5)
    x = rng.normal(size=(3, 10_007)) * np.array([[1.0], [2.0], [0.5]])
    x[1, 6000:6100] += 8.0
    s = SignalStats(3, fs=FS, window_s=1.0)
    for a in range(0, x.shape[1], 777):
        s.update(x[:, a : a + 777])
    r = s.result()
    assert r.n_samples == 10_007
    assert_allclose(r.rms, rms(x), rtol=1e-12)
    assert_allclose(r.peak, peak(x), rtol=0)
    assert_allclose(r.crest_factor, crest_factor(x), rtol=1e-12)
    assert_allclose(r.mtvv, mtvv(x, fs=FS), rtol=1e-10)
