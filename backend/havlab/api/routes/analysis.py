"""Routes filled by helper sig (issue 3): /recordings/{recording_id}/analysis and /recordings/{recording_id}/spectrum.

Paths are relative to /api (see routes/__init__.py and docs/api-conventions.md); use the dependencies in
havlab.api.deps (SessionDep, RecordingDep, ...) and raise havlab.services.errors types for 4xx answers.
"""

from __future__ import annotations

from fastapi import APIRouter

router = APIRouter(tags=["analysis"])
