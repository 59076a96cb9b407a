"""A(8), EAV/ELV times and HSE points against worked examples (ISO 5349-1/-2, HSE INDG175 / L140)."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from havlab.signals import (
    assess_exposure,
    combined_daily_exposure,
    daily_exposure,
    exposure_points,
    time_to_reach,
)

H = 3600.0


def test_a8_examples() -> None:
    assert_allclose(daily_exposure(5.0, 2 * H), 2.5)  # 5 m/s^2 for 2 h reaches the EAV
    assert_allclose(daily_exposure(2.5, 8 * H), 2.5)
    assert_allclose(daily_exposure(4.0, 2 * H), 2.0)  # HSE: 4 m/s^2 for 2 h -> A(8) 2.0
    assert_allclose(daily_exposure(12.0, 0.5 * H), 3.0)


def test_hse_points() -> None:
    assert_allclose(exposure_points(5.0, 1 * H), 50.0)  # HSE ready reckoner
    assert_allclose(exposure_points(2.5, 8 * H), 100.0)  # = EAV
    assert_allclose(exposure_points(5.0, 8 * H), 400.0)  # = ELV
    assert_allclose(exposure_points(4.0, 2 * H), 64.0)


def test_combination_of_operations() -> None:
    # ISO 5349-1 eq. 3: partial exposures add as squares; HSE points add linearly (points = 16 A(8)^2)
    a, t = [3.5, 6.0, 10.0], [2 * H, 0.75 * H, 0.25 * H]
    a8 = combined_daily_exposure(a, t)
    assert_allclose(a8, (sum(daily_exposure(ai, ti) ** 2 for ai, ti in zip(a, t, strict=True))) ** 0.5)
    assert_allclose(16 * a8**2, sum(exposure_points(ai, ti) for ai, ti in zip(a, t, strict=True)))
    # 3.5^2*2 + 6^2*0.75 + 10^2*0.25 = 24.5 + 27 + 25 = 76.5 m^2/s^4 h -> A(8) = sqrt(76.5/8)
    assert_allclose(a8, (76.5 / 8) ** 0.5)
    with pytest.raises(ValueError, match="one duration per operation"):
        combined_daily_exposure([1.0, 2.0], [H])


def test_time_to_action_and_limit_values() -> None:
    assert_allclose(time_to_reach(5.0, 2.5) / 60, 120.0)
    assert_allclose(time_to_reach(5.0, 5.0) / 60, 480.0)
    assert_allclose(time_to_reach(10.0, 2.5) / 60, 30.0)
    assert time_to_reach(0.0, 2.5) == float("inf")


def test_assessment_bundle() -> None:
    e = assess_exposure(7.0, 3 * H)
    assert_allclose(e.a8_m_per_s2, 7.0 * (3 / 8) ** 0.5)
    assert_allclose(e.minutes_to_eav, 480 * (2.5 / 7) ** 2)
    assert_allclose(e.minutes_to_elv, 480 * (5 / 7) ** 2)
    assert_allclose(e.exposure_points, 2 * 49 * 3)
    assert e.above_eav and not e.above_elv
    with pytest.raises(ValueError, match="duration"):
        assess_exposure(1.0, -1.0)
