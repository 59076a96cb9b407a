"""Figures of the isolator results: the heat map's axes and orientation, the tornado's bars around the baseline."""

from __future__ import annotations

from typing import Any

import pytest

from havlab.plots.isolators import design_figure, fit_figure, prediction_figure, tornado_figure


def _design_result() -> dict[str, Any]:
    ks, cs = [1e3, 1e4, 1e5], [1.0, 10.0]
    return {
        "recording_name": "ride <1>",
        "stiffness_n_per_m": ks,
        "damping_ns_per_m": cs,
        "reduction_percent": [[10.0 * i + j for j in range(2)] for i in range(3)],  # [stiffness][damping]
        "optimum": {"stiffness_n_per_m": 1e3, "damping_ns_per_m": 1.0, "reduction_percent": 20.0},
        "materials": [{"name": "A", "stiffness_n_per_m": 5e3, "damping_ns_per_m": 2.0, "in_range": True},
                      {"name": "B", "stiffness_n_per_m": 1e9, "damping_ns_per_m": 2.0, "in_range": False}],
        "sensitivity": {"fraction": 0.2, "baseline_reduction_percent": 50.0, "stiffness_n_per_m": 1e3,
                        "damping_ns_per_m": 1.0,
                        "bars": [{"parameter": "k1 (upper arm)", "low_reduction_percent": 45.0,
                                  "high_reduction_percent": 53.0},
                                 {"parameter": "m4 (fingers)", "low_reduction_percent": 49.0,
                                  "high_reduction_percent": None}]},
    }


def test_heat_map_rows_are_damping_and_materials_in_range() -> None:
    fig = design_figure(_design_result())
    heat = fig["data"][0]
    assert heat["x"] == [1e3, 1e4, 1e5] and heat["y"] == [1.0, 10.0]
    assert heat["z"][1][2] == 21.0  # z[damping j][stiffness i] = reduction[i][j]
    mats = next(t for t in fig["data"] if t.get("name") == "materials")
    assert mats["text"] == ["A"]  # B lies outside the grid
    assert fig["layout"]["xaxis"]["type"] == "log" and "N/m" in fig["layout"]["xaxis"]["title"]["text"]


def test_tornado_bars_start_at_the_baseline() -> None:
    fig = tornado_figure(_design_result())
    low, high = fig["data"]
    assert low["y"] == ["m4 (fingers)", "k1 (upper arm)"]  # largest swing drawn on top
    assert low["base"] == high["base"] == 50.0
    assert low["x"] == [-1.0, -5.0] and high["x"] == [None, 3.0]
    assert "−20 %" in low["name"] and "+20 %" in high["name"]


def test_prediction_and_fit_figures_carry_units() -> None:
    segs = [{"name": "fingers", "bare_rms_m_per_s2": 1.0, "isolated_rms_m_per_s2": 0.5, "reduction_percent": 50.0,
             "bare_weighted_rms_m_per_s2": None, "isolated_weighted_rms_m_per_s2": None}]
    pred = prediction_figure({"segments": segs, "isolator": {"name": "gel"}, "recording_name": "r", "channel": "z",
                              "handle_rms_m_per_s2": 1.0})
    assert [t["name"] for t in pred["data"]] == ["bare hand", "with gel"]
    assert pred["data"][1]["text"] == ["50 %"] and "[m/s²]" in pred["layout"]["yaxis"]["title"]["text"]
    bands = [{"nominal_hz": 10.0, "measured": 0.9, "model": 0.91, "used": True},
             {"nominal_hz": 1000.0, "measured": 0.01, "model": 0.02, "used": False}]
    fit = fit_figure({"bands": bands, "model_curve": {"frequencies_hz": [5, 2000], "transmissibility": [1, 0.01]},
                      "stiffness_n_per_m": 5269.0, "stiffness_uncertainty_n_per_m": 40.0, "damping_ns_per_m": 280.0,
                      "damping_uncertainty_ns_per_m": 0.2, "r_squared": 0.999})
    names = [t["name"] for t in fit["data"]]
    assert any("dropped" in n for n in names)
    assert "5269 N/m" in fit["layout"]["title"]["text"] and "N s/m" in fit["layout"]["title"]["text"]


@pytest.mark.parametrize("figure", [design_figure, tornado_figure])
def test_figures_are_json_ready(figure: Any) -> None:
    import json

    json.dumps(figure(_design_result()), allow_nan=False)
