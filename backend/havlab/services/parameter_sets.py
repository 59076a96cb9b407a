"""Parameter sets of lumped hand-arm chains, validated through havlab.biodynamics.ParameterSet.

Presets (the paper's 4-DOF and 5-DOF models) are read-only: changing or deleting them is ForbiddenError (403).
"""

from __future__ import annotations

from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from havlab.biodynamics.parameters import ParameterError, ParameterSet
from havlab.services.errors import ConflictError, ForbiddenError, InvalidInputError, NotFoundError
from havlab.services.paging import page
from havlab.store import repository
from havlab.store.tables import ParameterSetRow

SORTABLE = {"id": ParameterSetRow.id, "name": ParameterSetRow.name, "created_at": ParameterSetRow.created_at}
VALUE_FIELDS = ("segment_names", "masses_kg", "damping_ns_per_m", "stiffness_n_per_m")
KIND_DOF = {"4dof": 4, "5dof": 5}


def get_parameter_set(session: Session, parameter_set_id: int) -> ParameterSetRow:
    row = repository.get(session, ParameterSetRow, parameter_set_id)
    if row is None:
        raise NotFoundError(f"parameter set {parameter_set_id} does not exist", loc=["path", "parameter_set_id"])
    return row


def to_parameter_set(row: ParameterSetRow) -> ParameterSet:
    """The stored row as the biodynamics type (used by the simulation service)."""
    return ParameterSet(
        name=row.name,
        segment_names=tuple(row.segment_names),
        masses_kg=tuple(row.masses_kg),
        damping_ns_per_m=tuple(row.damping_ns_per_m),
        stiffness_n_per_m=tuple(row.stiffness_n_per_m),
        source=row.source,
        notes=row.notes,
    )


def validate(values: dict[str, Any]) -> tuple[ParameterSet, str]:
    """The validated ParameterSet and its kind; InvalidInputError naming field and index otherwise."""
    try:
        ps = ParameterSet(
            name=values["name"],
            segment_names=tuple(values["segment_names"]),
            masses_kg=tuple(values["masses_kg"]),
            damping_ns_per_m=tuple(values["damping_ns_per_m"]),
            stiffness_n_per_m=tuple(values["stiffness_n_per_m"]),
            source=values.get("source") or "",
            notes=values.get("notes") or "",
        )
    except ParameterError as e:
        loc: list[str | int] = [e.field] if e.index is None else [e.field, e.index]
        raise InvalidInputError(str(e), loc=loc) from None
    kind = values.get("kind") or {4: "4dof", 5: "5dof"}.get(ps.n_dof, "custom")
    if kind in KIND_DOF and ps.n_dof != KIND_DOF[kind]:
        raise InvalidInputError(
            f"kind {kind!r} needs {KIND_DOF[kind]} segments, the set has {ps.n_dof}", field="kind"
        )
    return ps, kind


def _check_name_free(session: Session, name: str, exclude_id: int | None = None) -> None:
    stmt = select(ParameterSetRow.id).where(func.lower(ParameterSetRow.name) == name.lower())
    if exclude_id is not None:
        stmt = stmt.where(ParameterSetRow.id != exclude_id)
    if session.scalar(stmt) is not None:
        raise ConflictError(f"a parameter set called {name!r} already exists", field="name")


def _apply(row: ParameterSetRow, ps: ParameterSet, kind: str) -> None:
    row.name = ps.name
    row.kind = kind
    row.segment_names = list(ps.segment_names)
    row.masses_kg = list(ps.masses_kg)
    row.damping_ns_per_m = list(ps.damping_ns_per_m)
    row.stiffness_n_per_m = list(ps.stiffness_n_per_m)
    row.source = ps.source
    row.notes = ps.notes


def list_parameter_sets(
    session: Session, *, preset: bool | None = None, sort: str = "id", limit: int = 100, offset: int = 0
) -> tuple[list[ParameterSetRow], int]:
    stmt = select(ParameterSetRow)
    if preset is not None:
        stmt = stmt.where(ParameterSetRow.is_preset == preset)
    return page(session, stmt, sortable=SORTABLE, sort=sort, limit=limit, offset=offset, tiebreak=ParameterSetRow.id)


def create_parameter_set(session: Session, values: dict[str, Any], *, preset: bool = False) -> ParameterSetRow:
    """Validate and store; ConflictError on a duplicate name; commits."""
    ps, kind = validate(values)
    _check_name_free(session, ps.name)
    row = ParameterSetRow(is_preset=preset)
    _apply(row, ps, kind)
    session.add(row)
    session.commit()
    return row


def _forbid_preset(row: ParameterSetRow, action: str) -> None:
    if row.is_preset:
        raise ForbiddenError(
            f"parameter set {row.name!r} is a preset and cannot be {action}; create a copy under a new name",
            loc=["path", "parameter_set_id"],
        )


def update_parameter_set(session: Session, row: ParameterSetRow, changes: dict[str, Any]) -> ParameterSetRow:
    """Merge the fields sent in a PATCH into the stored set, validate the result, store; commits."""
    _forbid_preset(row, "changed")
    for key in ("name", *VALUE_FIELDS):
        if key in changes and changes[key] is None:
            raise InvalidInputError(f"{key} cannot be null", field=key)
    merged: dict[str, Any] = {
        "name": row.name,
        "kind": changes.get("kind"),
        "source": row.source,
        "notes": row.notes,
        **{f: getattr(row, f) for f in VALUE_FIELDS},
    }
    merged.update({k: v for k, v in changes.items() if k != "kind" and v is not None})
    if "kind" not in changes and len(merged["segment_names"]) == KIND_DOF.get(row.kind, len(merged["segment_names"])):
        merged["kind"] = row.kind  # keep the stored kind while it still fits the number of segments
    ps, kind = validate(merged)
    if ps.name != row.name:
        _check_name_free(session, ps.name, exclude_id=row.id)
    _apply(row, ps, kind)
    session.commit()
    return row


def delete_parameter_set(session: Session, row: ParameterSetRow) -> None:
    _forbid_preset(row, "deleted")
    session.delete(row)
    session.commit()
