"""Fixtures of the service tests: a local process pool per module and a fresh SQLite service."""

from __future__ import annotations

import pytest

from services.config import Settings
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.executors import LocalExecutor
from services.security import create_key


@pytest.fixture(scope="module")
def executor():
    ex = LocalExecutor(2)
    yield ex
    ex.close()


@pytest.fixture
def service(tmp_path):
    """A migrated SQLite database with user ``alice`` (id 1), and settings for it."""
    url = f"sqlite:///{tmp_path / 'svc.db'}"
    ensure_schema(url)
    db = Database(url)
    with db.transaction() as s:
        create_key(s, "alice")
    yield db, Settings(database_url=url, workers=2, poll_s=0.02)
    db.dispose()
