"""ParameterSet validation: one error type naming the field and the index."""

from __future__ import annotations

import math

import pytest

from havlab.biodynamics import (
    PAPER_4DOF,
    PAPER_5DOF_ISOLATOR,
    PAPER_ISOLATOR,
    ParameterError,
    ParameterSet,
    with_isolator,
)


def make(**kw: object) -> ParameterSet:
    base: dict[str, object] = {
        "name": "t",
        "segment_names": ("a", "b", "c"),
        "masses_kg": (1.0, 0.1, 0.01),
        "damping_ns_per_m": (10.0, 20.0, 30.0),
        "stiffness_n_per_m": (1e3, 1e4, 1e5),
    }
    base.update(kw)
    return ParameterSet(**base)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("field", "values", "index"),
    [
        ("masses_kg", (1.0, 0.0, 0.01), 1),
        ("masses_kg", (1.0, 0.1, -2.0), 2),
        ("stiffness_n_per_m", (0.0, 1e4, 1e5), 0),
        ("damping_ns_per_m", (10.0, -1.0, 30.0), 1),
        ("damping_ns_per_m", (10.0, 20.0, math.nan), 2),
        ("stiffness_n_per_m", (1e3, math.inf, 1e5), 1),
        ("masses_kg", (1.0, "x", 0.01), 1),
    ],
)
def test_bad_value_names_field_and_index(field: str, values: tuple, index: int) -> None:
    with pytest.raises(ParameterError) as info:
        make(**{field: values})
    assert info.value.field == field
    assert info.value.index == index
    assert f"{field}[{index}]" in str(info.value)


def test_length_mismatch_and_too_many_dof() -> None:
    with pytest.raises(ParameterError, match=r"masses_kg: has 2 values, expected 3") as info:
        make(masses_kg=(1.0, 2.0))
    assert info.value.index is None
    with pytest.raises(ParameterError, match="at most 10") as info:
        make(segment_names=tuple("abcdefghijk"), masses_kg=(1.0,) * 11)
    assert info.value.field == "segment_names"


def test_damping_zero_allowed_and_values_become_floats() -> None:
    p = make(damping_ns_per_m=(0, 0, 0))
    assert p.damping_ns_per_m == (0.0, 0.0, 0.0)
    assert all(isinstance(v, float) for v in p.masses_kg)


def test_paper_presets_compose() -> None:
    p = with_isolator(PAPER_4DOF, name="x", **PAPER_ISOLATOR)
    assert p.masses_kg == PAPER_5DOF_ISOLATOR.masses_kg
    assert p.stiffness_n_per_m[-1] == 5269.0
    assert PAPER_5DOF_ISOLATOR.n_dof == 5
