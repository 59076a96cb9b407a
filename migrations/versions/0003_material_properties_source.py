"""materials.properties_source: where the dynamic properties came from, in words ("fitted from recordings 12 and 13").

Revision ID: 0003
Revises: 0002
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("materials") as batch:
        batch.add_column(sa.Column("properties_source", sa.String(length=300), nullable=True))
    op.execute(
        "UPDATE materials SET properties_source = 'paper Table 1 row 5 (m5, k5, c5)' WHERE properties_origin = 'paper'"
    )


def downgrade() -> None:
    with op.batch_alter_table("materials") as batch:
        batch.drop_column("properties_source")
