"""Seed data, loaded idempotently at start-up: the paper's presets and three materials."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from havlab.biodynamics.parameters import PAPER_ISOLATOR, PAPER_SOURCE, PRESETS
from havlab.store.tables import Material, ParameterSetRow

#: Materials of the paper. The paper gives no dynamic properties per rubber, only the isolator of Table 1.
SEED_MATERIALS: tuple[dict[str, object], ...] = (
    {"name": "Silicon rubber 2 mm", "thickness_mm": 2.0, "notes": "Handle cover used in the paper's rides."},
    {"name": "Nitrile rubber 2 mm", "thickness_mm": 2.0, "notes": "Handle cover used in the paper's rides."},
    {
        "name": "Paper isolator (Table 1)",
        "mass_kg": PAPER_ISOLATOR["mass_kg"],
        "stiffness_n_per_m": PAPER_ISOLATOR["stiffness_n_per_m"],
        "damping_ns_per_m": PAPER_ISOLATOR["damping_ns_per_m"],
        "properties_origin": "paper",
        "properties_source": "paper Table 1 row 5 (m5, k5, c5)",
        "notes": f"m5, k5, c5 of {PAPER_SOURCE}.",
    },
)


def seed(session: Session) -> None:
    """Insert the presets and seed materials that are missing (by name); commits. Safe to run concurrently."""
    have_sets = set(session.scalars(select(ParameterSetRow.name)))
    # read both before adding anything: a query after session.add() autoflushes, outside the try below
    have_materials = set(session.scalars(select(Material.name)))
    for ps in PRESETS.values():
        if ps.name in have_sets:
            continue
        session.add(
            ParameterSetRow(
                name=ps.name,
                kind={4: "4dof", 5: "5dof"}.get(ps.n_dof, "custom"),
                segment_names=list(ps.segment_names),
                masses_kg=list(ps.masses_kg),
                damping_ns_per_m=list(ps.damping_ns_per_m),
                stiffness_n_per_m=list(ps.stiffness_n_per_m),
                is_preset=True,
                source=ps.source,
                notes=ps.notes,
            )
        )
    for values in SEED_MATERIALS:
        if values["name"] not in have_materials:
            session.add(Material(**values))
    try:
        session.commit()
    except IntegrityError:  # another process seeded at the same moment: its rows are as good as ours
        session.rollback()
