"""GET /api/health: status, version, database kind and schema revision (open even with an API token)."""

from __future__ import annotations

from fastapi import APIRouter
from sqlalchemy import text

from havlab import __version__
from havlab.api.deps import DatabaseDep, SessionDep
from havlab.api.schemas.common import HealthPublic
from havlab.store.db import current_revision

router = APIRouter(tags=["health"])


@router.get("/health", response_model=HealthPublic)
def health(session: SessionDep, database: DatabaseDep) -> HealthPublic:
    """Liveness and readiness: answers 200 only when the database answers a query."""
    session.execute(text("SELECT 1"))
    return HealthPublic(
        status="ok", version=__version__, database=database.kind, schema_revision=current_revision(database.engine)
    )
