"""Routes filled by helper bio (issue 2): /simulations/time-response, /simulations/frequency-response and
/simulations/modes.

Paths are relative to /api (see routes/__init__.py and docs/api-conventions.md); use the dependencies in
havlab.api.deps (SessionDep, RecordingDep, ...) and raise havlab.services.errors types for 4xx answers.
"""

from __future__ import annotations

from fastapi import APIRouter

router = APIRouter(tags=["simulations"])
