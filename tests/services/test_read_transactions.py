"""Reads never wait for a writer on SQLite (issue 21): ``Database.read`` begins a deferred
transaction, so under WAL it reads the last committed state while another connection holds
the write lock; a write transaction (``BEGIN IMMEDIATE``) waits for that lock."""

from __future__ import annotations

import threading
import time

from sqlalchemy import func, select

from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.db.models import User, utcnow

HOLD_S = 1.5


def test_a_read_does_not_wait_for_a_writer_but_a_write_does(tmp_path):
    url = f"sqlite:///{tmp_path / 'r.db'}"
    ensure_schema(url)
    db = Database(url)
    holding = threading.Event()

    def writer() -> None:
        with db.transaction() as s:
            s.add(User(name="w", created_at=utcnow()))
            s.flush()
            holding.set()
            time.sleep(HOLD_S)

    th = threading.Thread(target=writer)
    th.start()
    try:
        assert holding.wait(10)
        t0 = time.perf_counter()
        with db.read() as s:
            seen = s.scalar(select(func.count()).select_from(User))
        read_s = time.perf_counter() - t0
        assert seen == 0  # the committed state: the writer's row is not committed yet
        assert read_s < 0.2 * HOLD_S, read_s
        t0 = time.perf_counter()
        with db.transaction() as s:  # waits for the lock, then sees the row
            assert s.scalar(select(func.count()).select_from(User)) == 1
        assert time.perf_counter() - t0 > 0.5 * HOLD_S
    finally:
        th.join()
        db.dispose()
