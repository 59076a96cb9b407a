"""Fingerprints of a store for round-trip tests: per recording, the sha256 of its samples and original file."""

from __future__ import annotations

import hashlib

import numpy as np
from sqlalchemy import select

from havlab.store import db as store_db
from havlab.store import files, samples
from havlab.store.check import check
from havlab.store.tables import RecordingRow


def fingerprint(url: str) -> dict[str, tuple[str, str, tuple[str, ...]]]:
    """{recording name: (sha256 stored at upload, sha256 of the stored original file, sha256 per channel of the
    float32 samples)}; asserts the store is consistent (`havlab db check --deep`)."""
    database = store_db.Database.from_url(url)
    try:
        with database.session() as session:
            report = check(session, deep=True)
            assert report.ok, report.problems
            out = {}
            for row in session.scalars(select(RecordingRow).order_by(RecordingRow.id)):
                h = hashlib.sha256()
                for chunk in files.iter_file(session, row.id):
                    h.update(chunk)
                per_channel = tuple(
                    hashlib.sha256(
                        np.ascontiguousarray(samples.load_channel(session, row.id, ch.index, dtype=np.float32))
                    ).hexdigest()
                    for ch in row.channels
                )
                out[row.name] = (row.sha256, h.hexdigest(), per_channel)
            return out
    finally:
        database.dispose()
