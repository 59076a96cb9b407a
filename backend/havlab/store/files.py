"""The original upload of a recording, kept byte for byte: zlib-compressed chunks in `recording_files`.

Chunks of FILE_CHUNK_BYTES raw bytes, each compressed on its own (level 1: cheap; CSV/LVM text shrinks 3-5x,
TDMS float data stays about the same), so a download streams chunk by chunk with bounded memory.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator
from pathlib import Path

from sqlalchemy import func, insert, select
from sqlalchemy.orm import Session

from havlab.store.tables import RecordingFile

FILE_CHUNK_BYTES = 4 << 20  # 4 MiB of the original file per row
ZLIB_LEVEL = 1


def write_file(session: Session, recording_id: int, path: Path) -> int:
    """Store the file at `path` for `recording_id`; returns its size [bytes]. No commit."""
    size = 0
    with open(path, "rb") as fh:
        for i, raw in enumerate(iter(lambda: fh.read(FILE_CHUNK_BYTES), b"")):
            session.execute(
                insert(RecordingFile),
                [{"recording_id": recording_id, "chunk_index": i, "raw_size": len(raw),
                  "data": zlib.compress(raw, ZLIB_LEVEL)}],
            )
            size += len(raw)
    return size


def chunk_indexes(session: Session, recording_id: int) -> list[int]:
    """Indexes of the stored file chunks, in order."""
    stmt = select(RecordingFile.chunk_index).where(RecordingFile.recording_id == recording_id)
    return list(session.scalars(stmt.order_by(RecordingFile.chunk_index)))


def read_chunk(session: Session, recording_id: int, chunk_index: int) -> bytes:
    """The decompressed bytes of one chunk."""
    data = session.scalar(
        select(RecordingFile.data).where(
            RecordingFile.recording_id == recording_id, RecordingFile.chunk_index == chunk_index
        )
    )
    if data is None:
        raise LookupError(f"recording {recording_id}: file chunk {chunk_index} is missing")
    return zlib.decompress(data)


def iter_file(session: Session, recording_id: int) -> Iterator[bytes]:
    """The original file as a stream of byte chunks."""
    for i in chunk_indexes(session, recording_id):
        yield read_chunk(session, recording_id, i)


def stored_size(session: Session, recording_id: int) -> int:
    """Sum of the raw sizes of the stored chunks [bytes]."""
    stmt = select(func.coalesce(func.sum(RecordingFile.raw_size), 0)).where(
        RecordingFile.recording_id == recording_id
    )
    return int(session.scalar(stmt) or 0)
