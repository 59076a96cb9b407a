"""Schemas of /api/parameter-sets: lumped hand-arm chains (havlab.biodynamics.ParameterSet)."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from pydantic import Field, StringConstraints

from havlab.api.schemas.common import BodyModel, OrmModel

Name = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=200)]
Kind = Literal["4dof", "5dof", "custom"]


class ParameterSetCreate(BodyModel):
    """Index 0 = segment 1 (next to the shoulder); the handle acts on the last segment."""

    name: Name
    kind: Kind | None = Field(default=None, description="default: 4dof for 4 segments, 5dof for 5, else custom")
    segment_names: list[str] = Field(min_length=1)
    masses_kg: list[float] = Field(description="segment masses [kg], > 0")
    damping_ns_per_m: list[float] = Field(description="damping [N s/m], >= 0")
    stiffness_n_per_m: list[float] = Field(description="stiffness [N/m], > 0")
    source: str = Field(default="", max_length=2000)
    notes: str = Field(default="", max_length=10_000)


class ParameterSetUpdate(BodyModel):
    name: Name | None = None
    kind: Kind | None = None
    segment_names: list[str] | None = None
    masses_kg: list[float] | None = None
    damping_ns_per_m: list[float] | None = None
    stiffness_n_per_m: list[float] | None = None
    source: str | None = Field(default=None, max_length=2000)
    notes: str | None = Field(default=None, max_length=10_000)


class ParameterSetPublic(OrmModel):
    id: int
    name: str
    kind: str
    n_dof: int
    segment_names: list[str]
    masses_kg: list[float]
    damping_ns_per_m: list[float]
    stiffness_n_per_m: list[float]
    is_preset: bool = Field(description="presets (the paper's models) are read-only")
    source: str
    notes: str
    created_at: datetime
    updated_at: datetime
