"""SQLite: ids of materials, parameter sets and recordings are never reused (AUTOINCREMENT); PostgreSQL: no-op.

Without AUTOINCREMENT SQLite gives a new row max(id)+1, so after the newest recording is deleted the next upload
took its id and a saved link (/api/recordings/7) silently pointed at a different recording. PostgreSQL sequences
never reuse. The tables are recreated in batch mode (copy, drop, rename); the migration connection has foreign
keys OFF (havlab.store.db.migration_connection) so the DROP does not cascade into channels, samples, files and
cache rows, and `PRAGMA foreign_key_check` is verified before the commit. Ids deleted before this migration
are not known any more; from now on no id is handed out twice.

Revision ID: 0004
Revises: 0003
"""

from __future__ import annotations

from collections.abc import Sequence

from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

#: parents before children (recordings reference materials)
TABLES = ("materials", "parameter_sets", "recordings")


def _recreate(autoincrement: bool) -> None:
    bind = op.get_bind()
    if bind.dialect.name != "sqlite":
        return
    if bind.exec_driver_sql("PRAGMA foreign_keys").scalar():
        # DROP TABLE would run ON DELETE CASCADE on every channel, sample chunk, file and cache row.
        raise RuntimeError(
            "migration 0004 recreates tables and needs SQLite foreign keys OFF; run it with `havlab db upgrade` "
            "or alembic through migrations/env.py (both use havlab.store.db.migration_connection)"
        )
    for name in TABLES:
        with op.batch_alter_table(name, recreate="always", table_kwargs={"sqlite_autoincrement": autoincrement}):
            pass


def upgrade() -> None:
    _recreate(autoincrement=True)


def downgrade() -> None:
    _recreate(autoincrement=False)
