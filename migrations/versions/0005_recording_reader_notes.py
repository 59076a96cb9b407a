"""recordings.reader_notes: the reader's remarks on the upload (units not recognised, rate snapped, channels left out).

Revision ID: 0005
Revises: 0004
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


# Plain ALTER TABLE ADD/DROP COLUMN (SQLite >= 3.35 has both), not batch mode: a batch recreate of `recordings`
# would drop its AUTOINCREMENT (migration 0004).


def upgrade() -> None:
    op.add_column("recordings", sa.Column("reader_notes", sa.JSON(), nullable=False, server_default=sa.text("'[]'")))


def downgrade() -> None:
    op.drop_column("recordings", "reader_notes")
