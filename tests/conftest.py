"""Shared fixtures: paths to the real recordings in ../shared/data/real (skipped where absent)."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
REAL_DATA = REPO_ROOT.parent / "shared" / "data" / "real"


@pytest.fixture(scope="session")
def real_data() -> Path:
    """The folder of real instrument recordings; skips the test where it is absent."""
    if not REAL_DATA.is_dir():
        pytest.skip(f"real recordings folder {REAL_DATA} is absent (it lives beside the repository)")
    return REAL_DATA
