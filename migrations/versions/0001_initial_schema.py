"""Initial schema: materials, parameter sets, recordings, channels, sample chunks, files, analysis cache.

Revision ID: 0001
Revises:
Create Date: 2026-12-12 19:56:51.131398
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:

    op.create_table(
        "materials",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("thickness_mm", sa.Float(), nullable=True),
        sa.Column("mass_kg", sa.Float(), nullable=True),
        sa.Column("stiffness_n_per_m", sa.Float(), nullable=True),
        sa.Column("damping_ns_per_m", sa.Float(), nullable=True),
        sa.Column("properties_origin", sa.String(length=20), nullable=True),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_materials")),
        sa.UniqueConstraint("name", name=op.f("uq_materials_name")),
    )
    op.create_table(
        "parameter_sets",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("kind", sa.String(length=10), nullable=False),
        sa.Column("segment_names", sa.JSON(), nullable=False),
        sa.Column("masses_kg", sa.JSON(), nullable=False),
        sa.Column("damping_ns_per_m", sa.JSON(), nullable=False),
        sa.Column("stiffness_n_per_m", sa.JSON(), nullable=False),
        sa.Column("is_preset", sa.Boolean(), nullable=False),
        sa.Column("source", sa.Text(), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_parameter_sets")),
        sa.UniqueConstraint("name", name=op.f("uq_parameter_sets_name")),
    )
    op.create_table(
        "recordings",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=300), nullable=False),
        sa.Column("original_filename", sa.String(length=300), nullable=False),
        sa.Column("source_format", sa.String(length=10), nullable=False),
        sa.Column("sha256", sa.String(length=64), nullable=False),
        sa.Column("file_size_bytes", sa.BigInteger(), nullable=False),
        sa.Column("sample_rate_hz", sa.Float(), nullable=False),
        sa.Column("n_samples", sa.BigInteger(), nullable=False),
        sa.Column("duration_s", sa.Float(), nullable=False),
        sa.Column("start_time", sa.DateTime(timezone=True), nullable=True),
        sa.Column("material_id", sa.Integer(), nullable=True),
        sa.Column("vehicle_or_tool", sa.String(length=300), nullable=False),
        sa.Column("speed_kmh", sa.Float(), nullable=True),
        sa.Column("surface", sa.String(length=300), nullable=False),
        sa.Column("operator", sa.String(length=300), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column("file_metadata", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["material_id"], ["materials.id"], name=op.f("fk_recordings_material_id_materials"), ondelete="RESTRICT"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_recordings")),
    )
    with op.batch_alter_table("recordings", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_recordings_created_at"), ["created_at"], unique=False)
        batch_op.create_index(batch_op.f("ix_recordings_material_id"), ["material_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_recordings_name"), ["name"], unique=False)
        batch_op.create_index(batch_op.f("ix_recordings_sha256"), ["sha256"], unique=False)

    op.create_table(
        "analysis_cache",
        sa.Column("key", sa.String(length=64), nullable=False),
        sa.Column("recording_id", sa.Integer(), nullable=True),
        sa.Column("kind", sa.String(length=40), nullable=False),
        sa.Column("result", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["recording_id"],
            ["recordings.id"],
            name=op.f("fk_analysis_cache_recording_id_recordings"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("key", name=op.f("pk_analysis_cache")),
    )
    with op.batch_alter_table("analysis_cache", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_analysis_cache_recording_id"), ["recording_id"], unique=False)

    op.create_table(
        "recording_channels",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("recording_id", sa.Integer(), nullable=False),
        sa.Column("index", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=300), nullable=False),
        sa.Column("unit", sa.String(length=40), nullable=False),
        sa.Column("axis", sa.String(length=10), nullable=True),
        sa.Column("sensitivity_mv_per_m_per_s2", sa.Float(), nullable=True),
        sa.Column("min_value", sa.Float(), nullable=True),
        sa.Column("max_value", sa.Float(), nullable=True),
        sa.Column("properties", sa.JSON(), nullable=False),
        sa.ForeignKeyConstraint(
            ["recording_id"],
            ["recordings.id"],
            name=op.f("fk_recording_channels_recording_id_recordings"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_recording_channels")),
        sa.UniqueConstraint("recording_id", "index", name="uq_recording_channels_recording_index"),
    )
    op.create_table(
        "recording_files",
        sa.Column("recording_id", sa.Integer(), nullable=False),
        sa.Column("chunk_index", sa.Integer(), nullable=False),
        sa.Column("raw_size", sa.Integer(), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(
            ["recording_id"],
            ["recordings.id"],
            name=op.f("fk_recording_files_recording_id_recordings"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("recording_id", "chunk_index", name=op.f("pk_recording_files")),
    )
    op.create_table(
        "sample_chunks",
        sa.Column("recording_id", sa.Integer(), nullable=False),
        sa.Column("channel_index", sa.Integer(), nullable=False),
        sa.Column("level", sa.Integer(), nullable=False),
        sa.Column("chunk_index", sa.Integer(), nullable=False),
        sa.Column("n_values", sa.Integer(), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(
            ["recording_id", "channel_index"],
            ["recording_channels.recording_id", "recording_channels.index"],
            name="fk_sample_chunks_channel",
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("recording_id", "channel_index", "level", "chunk_index", name=op.f("pk_sample_chunks")),
    )
    if op.get_bind().dialect.name == "postgresql":
        # float32 chunks and zlib data do not compress: skip PostgreSQL's TOAST compression (faster, same size).
        op.execute("ALTER TABLE sample_chunks ALTER COLUMN data SET STORAGE EXTERNAL")
        op.execute("ALTER TABLE recording_files ALTER COLUMN data SET STORAGE EXTERNAL")


def downgrade() -> None:

    op.drop_table("sample_chunks")
    op.drop_table("recording_files")
    op.drop_table("recording_channels")
    with op.batch_alter_table("analysis_cache", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_analysis_cache_recording_id"))

    op.drop_table("analysis_cache")
    with op.batch_alter_table("recordings", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_recordings_sha256"))
        batch_op.drop_index(batch_op.f("ix_recordings_name"))
        batch_op.drop_index(batch_op.f("ix_recordings_material_id"))
        batch_op.drop_index(batch_op.f("ix_recordings_created_at"))

    op.drop_table("recordings")
    op.drop_table("parameter_sets")
    op.drop_table("materials")
