"""Schema behaviour: cascades with the recording, RESTRICT on materials in use, unique names, UTC timestamps,
the analysis cache, and SQLite's pragmas."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest
from sqlalchemy import func, select, text
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from havlab.store import cache
from havlab.store.db import Database
from havlab.store.tables import AnalysisCacheRow, ChannelRow, Material, RecordingFile, RecordingRow, SampleChunk
from tests.store.helpers import add_recording


def _count(s: Session, model: type, **where: object) -> int:
    return int(s.scalar(select(func.count()).select_from(model).filter_by(**where)))


def test_deleting_a_recording_cascades_to_channels_samples_files_and_cache(database: Database) -> None:
    with database.write_session() as s:
        row = add_recording(s, [np.arange(1000.0), np.ones(1000)])
        rid = row.id
        s.add(RecordingFile(recording_id=rid, chunk_index=0, raw_size=3, data=b"abc"))
        s.commit()
        cache.put(s, cache.make_key("test", recording_id=rid), {"rms": 1.0}, kind="test", recording_id=rid)
        other = add_recording(s, [np.zeros(10)], name="other").id
    with database.write_session() as s:
        assert _count(s, SampleChunk, recording_id=rid) > 2
        s.delete(s.get(RecordingRow, rid))
        s.commit()
    with database.session() as s:
        for model in (ChannelRow, SampleChunk, RecordingFile, AnalysisCacheRow):
            assert _count(s, model, recording_id=rid) == 0, model
        assert _count(s, SampleChunk, recording_id=other) > 0


def test_material_in_use_cannot_be_deleted_and_names_are_unique(database: Database) -> None:
    with database.write_session() as s:
        mat = Material(name="Foam 5 mm", thickness_mm=5.0)
        s.add(mat)
        s.commit()
        add_recording(s, [np.zeros(10)], material_id=mat.id)
        s.delete(mat)
        with pytest.raises(IntegrityError):
            s.commit()
        s.rollback()
        s.add(Material(name="Foam 5 mm"))
        with pytest.raises(IntegrityError):
            s.commit()


def test_timestamps_are_utc_aware(database: Database) -> None:
    local = datetime(2026, 1, 2, 12, 0, tzinfo=timezone(timedelta(hours=2)))
    with database.write_session() as s:
        m = Material(name="Cork", created_at=local)
        s.add(m)
        s.commit()
        mid = m.id
    with database.session() as s:
        got = s.get(Material, mid).created_at
        assert got.tzinfo is not None and got.utcoffset() == timedelta(0)
        assert got == datetime(2026, 1, 2, 10, 0, tzinfo=UTC)


def test_cache_get_put_and_key(database: Database) -> None:
    k1 = cache.make_key("analysis", recording_id=1, channel=0, weighting="wh")
    assert k1 == cache.make_key("analysis", weighting="wh", channel=0, recording_id=1)  # order-independent
    assert k1 != cache.make_key("analysis", recording_id=1, channel=1, weighting="wh")
    with database.session() as s:  # a read session: put switches to a write transaction itself
        assert cache.get(s, k1) is None
        cache.put(s, k1, {"rms_m_per_s2": [1.5, None]}, kind="analysis")
        cache.put(s, k1, {"rms_m_per_s2": [1.5, None]}, kind="analysis")  # second put of the same key: harmless
        assert cache.get(s, k1) == {"rms_m_per_s2": [1.5, None]}
        with pytest.raises(ValueError):
            cache.put(s, "k2", {"x": float("nan")}, kind="analysis")
        assert cache.clear(s) == 1
        assert cache.get(s, k1) is None


def test_sqlite_pragmas(database: Database) -> None:
    if database.kind != "sqlite":
        pytest.skip("SQLite only")
    with database.session() as s:
        assert s.execute(text("PRAGMA journal_mode")).scalar() == "wal"
        assert s.execute(text("PRAGMA foreign_keys")).scalar() == 1
        assert s.execute(text("PRAGMA busy_timeout")).scalar() == 30000
