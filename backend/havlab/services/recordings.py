"""Recordings: upload (parse + store in one transaction), list, update, delete, file, samples windows."""

from __future__ import annotations

from sqlalchemy.orm import Session

from havlab.services.errors import NotFoundError
from havlab.store import repository
from havlab.store.tables import RecordingRow


def get_recording(session: Session, recording_id: int) -> RecordingRow:
    """The recording `recording_id` (with channels); NotFoundError otherwise."""
    row = repository.get(session, RecordingRow, recording_id)
    if row is None:
        raise NotFoundError(f"recording {recording_id} does not exist", loc=["path", "recording_id"])
    return row
