"""Store fixtures: `database` = a fresh migrated Database (SQLite, and PostgreSQL when HAVLAB_TEST_POSTGRES_URL
is set), reusing the per-test database machinery of tests/api/conftest.py."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from havlab.store.db import Database
from tests.api.conftest import _pg_template, _sqlite_template, database_url  # noqa: F401  (fixtures)


@pytest.fixture
def database(database_url: str) -> Iterator[Database]:  # noqa: F811
    db = Database.from_url(database_url)
    yield db
    db.dispose()
