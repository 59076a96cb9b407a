"""/api/recordings: upload (multipart), list, get, patch, delete, the original file, decimated samples."""

from __future__ import annotations

from fastapi import APIRouter

from havlab.api.schemas.common import error_responses

router = APIRouter(prefix="/recordings", tags=["recordings"], responses=error_responses(401, 422))
