"""Frequency response against closed forms, a general linear solve and python-control."""

from __future__ import annotations

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from havlab.biodynamics import (
    PAPER_4DOF,
    PAPER_5DOF_ISOLATOR,
    ParameterError,
    ParameterSet,
    chain_matrices,
    frequency_grid,
    frequency_response,
    insertion_ratio,
    isolator_variants,
    state_space,
    with_isolator,
)
from tests.biodynamics.conftest import one_dof, random_chain


def test_one_dof_closed_form() -> None:
    m, c, k = 2.0, 8.0, 800.0
    f = frequency_grid(0.1, 100.0, 300)
    w = 2 * np.pi * f
    r = frequency_response(one_dof(m, c, k), f)
    h = 1.0 / (k - m * w**2 + 1j * c * w)
    assert_allclose(r.receptance_m_per_n[0], h, rtol=1e-12)
    assert_allclose(r.accelerance_m_per_s2_per_n[0], -(w**2) * h, rtol=1e-12)
    assert_allclose(r.impedance_ns_per_m, c + 1j * (m * w - k / w), rtol=1e-12)
    assert_allclose(r.transmissibility[0], 1.0)


def test_two_dof_by_hand() -> None:
    # m1 = 2, m2 = 0.5; k1 = 100, k2 = 40; c1 = 3, c2 = 7. Cramer's rule on [[a, -z2], [-z2, b]] X = (0, F):
    # X2 = a / (a b - z2^2), X1 = z2 / (a b - z2^2), a = z1 + z2 - w^2 m1, b = z2 - w^2 m2.
    p = ParameterSet("two", ("a", "b"), (2.0, 0.5), (3.0, 7.0), (100.0, 40.0))
    f = np.array([0.5, 1.0, 1.7, 3.0, 10.0])
    w = 2 * np.pi * f
    z1, z2 = 100 + 3j * w, 40 + 7j * w
    a, b = z1 + z2 - 2.0 * w**2, z2 - 0.5 * w**2
    det = a * b - z2**2
    r = frequency_response(p, f)
    assert_allclose(r.receptance_m_per_n, [z2 / det, a / det], rtol=1e-12)
    assert_allclose(r.transmissibility[0], z2 / a, rtol=1e-12)
    assert_allclose(r.apparent_mass_kg, det / a / -(w**2), rtol=1e-12)


def test_recursion_matches_linear_solve_and_python_control(rng: np.random.Generator) -> None:
    f = frequency_grid(1.0, 2000.0, 200)
    w = 2 * np.pi * f
    for p in [PAPER_4DOF, PAPER_5DOF_ISOLATOR] + [random_chain(rng, n) for n in (1, 3, 7, 10)]:
        ch = chain_matrices(p)
        dyn = ch.stiffness_n_per_m - w[:, None, None] ** 2 * ch.mass_kg + 1j * w[:, None, None] * ch.damping_ns_per_m
        x = np.linalg.solve(dyn, np.broadcast_to(ch.input_vector, (f.size, p.n_dof))[..., None])[..., 0].T
        r = frequency_response(p, f)
        assert_allclose(r.receptance_m_per_n, x, rtol=1e-9)
    sys = state_space(PAPER_5DOF_ISOLATOR)
    h = np.asarray(control.frequency_response(sys, w).complex)[:, 0, :]
    r = frequency_response(PAPER_5DOF_ISOLATOR, f)
    assert_allclose(h[10:], r.accelerance_m_per_s2_per_n, rtol=1e-6)


def test_batch_equals_single(rng: np.random.Generator) -> None:
    sets = [random_chain(rng, 4, name=f"r{i}") for i in range(6)]
    f = frequency_grid(1, 1000, 50)
    batch = frequency_response(sets, f)
    assert batch.transmissibility.shape == (6, 4, 50)
    for i, p in enumerate(sets):
        single = frequency_response(p, f)
        assert_allclose(batch.transmissibility[i], single.transmissibility, rtol=1e-14)
        assert_allclose(batch.impedance_ns_per_m[i], single.impedance_ns_per_m, rtol=1e-14)
    with pytest.raises(ValueError, match=r"\[1\]"):
        frequency_response([PAPER_4DOF, PAPER_5DOF_ISOLATOR], f)


def test_passivity_and_high_frequency_limit(rng: np.random.Generator) -> None:
    f = frequency_grid(0.1, 1e4, 500)
    for p in [PAPER_4DOF, PAPER_5DOF_ISOLATOR] + [random_chain(rng, n) for n in range(1, 11)]:
        z = frequency_response(p, f).impedance_ns_per_m
        assert np.all(z.real >= -1e-12 * np.abs(z))
    # far above every resonance the handle only feels its own mass: F / a -> m_n
    am = frequency_response(PAPER_5DOF_ISOLATOR, [1e7]).apparent_mass_kg[0]
    assert_allclose(am, PAPER_5DOF_ISOLATOR.masses_kg[-1], rtol=1e-3)


def test_transmissibility_same_under_motion_excitation() -> None:
    p = PAPER_5DOF_ISOLATOR
    f = frequency_grid(1, 2000, 100)
    sys = state_space(p, excitation="motion")
    h = np.asarray(control.frequency_response(sys, 2 * np.pi * f).complex)[:, 0, :]
    # outputs a_1..a_n per unit handle acceleration = X_i / X_n
    assert_allclose(h[10:], frequency_response(p, f).transmissibility, rtol=1e-6)


def test_insertion_ratio_segment_independent_and_variants_agree() -> None:
    f = frequency_grid(1, 2000, 120)
    ir = insertion_ratio(PAPER_4DOF, PAPER_5DOF_ISOLATOR, f)
    assert ir.same_force.shape == (4, 120)
    for row in range(1, 4):
        assert_allclose(ir.same_force[row], ir.same_force[0], rtol=1e-10)
        assert_allclose(ir.same_motion[row], ir.same_motion[0], rtol=1e-10)
    # an isolator stiffer than everything barely changes the same-motion response at low frequency
    stiff = with_isolator(PAPER_4DOF, mass_kg=1e-6, stiffness_n_per_m=1e12, damping_ns_per_m=0.0)
    assert_allclose(insertion_ratio(PAPER_4DOF, stiff, [5.0]).same_motion, 1.0, rtol=1e-6)

    rng = np.random.default_rng(3)
    mm, kk, cc = rng.uniform(0.005, 0.05, 20), rng.uniform(1e3, 1e5, 20), rng.uniform(0, 500, 20)
    v = isolator_variants(PAPER_4DOF, mm, kk, cc, f)
    for j in range(20):
        iso = with_isolator(PAPER_4DOF, mass_kg=mm[j], stiffness_n_per_m=kk[j], damping_ns_per_m=cc[j])
        ref = insertion_ratio(PAPER_4DOF, iso, f)
        full = frequency_response(iso, f)
        assert_allclose(v.insertion_ratio_force[j], ref.same_force[0], rtol=1e-10)
        assert_allclose(v.fingers_transmissibility[j], ref.same_motion[0], rtol=1e-10)
        assert_allclose(v.impedance_ns_per_m[j], full.impedance_ns_per_m, rtol=1e-10)
        assert_allclose(v.fingers_transmissibility[j] * v.hand_transmissibility, full.transmissibility[:4], rtol=1e-10)


def test_variant_and_grid_validation() -> None:
    with pytest.raises(ParameterError) as info:
        isolator_variants(PAPER_4DOF, [0.01, 0.02], [1e3, -5.0], [1.0, 1.0])
    assert info.value.field == "stiffness_n_per_m" and info.value.index == 1
    with pytest.raises(ParameterError, match="lengths differ"):
        isolator_variants(PAPER_4DOF, [0.01, 0.02], [1e3, 2e3, 3e3], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"frequencies_hz\[2\]"):
        frequency_response(PAPER_4DOF, [1.0, 2.0, 0.0])
