"""Comparison against a baseline: paper Table 3 through analyse_recording + compare_analyses, channel matching."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from havlab.io.recording import Channel, Recording
from havlab.signals import analyse_recording, compare_analyses, comparison_to_dict

FS = 5120.0


def _rec(rms_values: list[float], names: tuple[str, ...] = ("handle",), f: float = 80.0) -> Recording:
    t = np.arange(round(4 * FS)) / FS
    chans = tuple(
        Channel(name=n, unit="m/s^2", samples=np.sqrt(2) * r * np.sin(2 * np.pi * f * t))
        for n, r in zip(names, rms_values, strict=True)
    )
    return Recording(channels=chans, sample_rate_hz=FS, source_format="csv")


def test_table3_rows() -> None:
    base = analyse_recording(_rec([0.9162]))
    others = [analyse_recording(_rec([0.6063])), analyse_recording(_rec([0.8138]))]
    c = compare_analyses(base, others, ["silicon rubber 2 mm", "nitrile rubber 2 mm"], baseline_label="none")
    assert [r.label for r in c.rows] == ["silicon rubber 2 mm", "nitrile rubber 2 mm"]
    assert [round(r.reduction_percent, 2) for r in c.rows] == [33.82, 11.18]
    assert_allclose([r.weighted_reduction_percent for r in c.rows], [33.8245, 11.1766], atol=1e-3)
    k = list(c.band_nominal_hz).index(80.0)
    assert_allclose(c.rows[1].band_transmissibility[k], 0.8138 / 0.9162, rtol=1e-6)
    assert_allclose(c.rows[0].tr_m, 0.6063 / 0.9162, rtol=0.05)  # only the 80 Hz band carries signal
    d = comparison_to_dict(c)
    assert d["baseline"]["label"] == "none" and d["rows"][0]["channel"] == "handle"
    assert all(v is None or np.isfinite(v) for v in d["rows"][0]["band_transmissibility"])


def test_channels_matched_by_name_then_position() -> None:
    base = analyse_recording(_rec([1.0, 2.0], names=("a", "b")))
    swapped = analyse_recording(_rec([1.0, 1.0], names=("b", "a")))
    c = compare_analyses(base, [swapped], ["s"])
    by = {r.channel: r for r in c.rows}
    assert_allclose(by["b"].reduction_percent, 50.0)  # b: 1.0 against baseline b 2.0
    assert_allclose(by["a"].reduction_percent, 0.0)
    other_names = analyse_recording(_rec([0.5, 1.0], names=("x", "y")))
    c2 = compare_analyses(base, [other_names], ["o"])
    assert [(r.channel, r.baseline_channel) for r in c2.rows] == [("x", "a"), ("y", "b")]
    with pytest.raises(ValueError, match="cannot match the channels"):
        compare_analyses(base, [analyse_recording(_rec([1.0]))], ["one"])
