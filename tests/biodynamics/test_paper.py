"""The paper reproduction: segment 1 (upper arm) under a 5 N force step (docs/paper-reproduction.md)."""

from __future__ import annotations

from numpy.testing import assert_allclose

from havlab.biodynamics.paper import (
    PAPER_PEAK_4DOF_M_PER_S2,
    PAPER_PEAK_5DOF_M_PER_S2,
    PAPER_REST_TIME_S,
    PAPER_STEP_AMPLITUDE_N,
    amplitude_candidates,
    reproduce_paper,
)


def test_search_singles_out_the_upper_arm_and_5_newton() -> None:
    cands = {c.label: c for c in amplitude_candidates()}
    resting = [c for c in cands.values() if abs(c.rest_time_s - PAPER_REST_TIME_S) < 0.05]
    assert [c.label for c in resting] == ["segment 1"]
    c = cands["segment 1"]
    # both figures ask for nearly the same amplitude, and 5 N lies between them
    assert c.amplitude_5dof_n < PAPER_STEP_AMPLITUDE_N < c.amplitude_4dof_n
    assert c.spread < 0.03
    # other segments ask for very different amplitudes in the two figures (not one common step)
    for label in ("segment 2", "segment 3", "segment 4"):
        assert cands[label].spread > 0.1


def test_reproduction_matches_paper_values() -> None:
    r = reproduce_paper()
    assert_allclose(r.peak_5dof_m_per_s2, PAPER_PEAK_5DOF_M_PER_S2, rtol=0.01)  # about 3.7
    assert r.peak_4dof_m_per_s2 < PAPER_PEAK_4DOF_M_PER_S2  # nearly 3.8
    assert_allclose(r.peak_4dof_m_per_s2, PAPER_PEAK_4DOF_M_PER_S2, rtol=0.025)
    assert_allclose(r.rest_time_5dof_s, PAPER_REST_TIME_S, atol=0.03)  # rests at about 0.25 s
    # the paper's validation: the two solvers give the same curves
    assert r.five_dof.solver_max_difference < 1e-6
    assert r.four_dof.solver_max_difference < 1e-6
    assert r.four_dof.time_s[-1] == 0.35
    # the upper arm's acceleration rises to its peak (it is not the instantaneous jump F/m of the handle mass)
    assert 0.005 < r.five_dof.metrics[0].time_of_peak_s < 0.01
