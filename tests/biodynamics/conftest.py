"""Shared helpers for the biodynamics tests."""

from __future__ import annotations

import numpy as np
import pytest

from havlab.biodynamics import ParameterSet


def random_chain(rng: np.random.Generator, n: int, name: str = "random") -> ParameterSet:
    """A physically plausible random chain of n segments (masses 0.01-2 kg, k 1e3-2e5 N/m, c 0-300 N s/m)."""
    return ParameterSet(
        name=name,
        segment_names=tuple(f"s{i + 1}" for i in range(n)),
        masses_kg=tuple(rng.uniform(0.01, 2.0, n)),
        damping_ns_per_m=tuple(rng.uniform(0.0, 300.0, n)),
        stiffness_n_per_m=tuple(rng.uniform(1e3, 2e5, n)),
    )


def one_dof(m: float = 2.0, c: float = 8.0, k: float = 800.0) -> ParameterSet:
    """A single mass on a spring and damper to ground."""
    return ParameterSet("one", ("m",), (m,), (c,), (k,))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
