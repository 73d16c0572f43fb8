"""Quotas hold under concurrency on PostgreSQL (issue 21): active jobs and stored tires per user.

Several transactions submit for one user at the same moment (a barrier releases them after
each has opened its transaction). The quota check counts the user's rows and inserts in the
same transaction, after locking the user's row (``services.db.owner_lock.lock_owner``); without that
lock every transaction would count the same rows and all would pass. Exactly the quota's worth
must succeed, the others fail with the quota error, and the rows stored must match.
"""

from __future__ import annotations

import threading

from sqlalchemy import func, select, text

from services.config import Settings
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.db.models import Job, Tire
from services.jobs import QuotaError, create_job
from services.security import create_key
from services.spec import JobSpec
from services.tires import TireQuotaError, create_tire
from tests.paths import MF61_TIR
from tests.services.test_coordinator import SPEC

LIMIT = 3
CONCURRENT = 8


def _race(db: Database, make) -> list[str]:
    """Run ``make(session)`` in ``CONCURRENT`` threads released together; their outcomes."""
    barrier = threading.Barrier(CONCURRENT)
    outcomes: list[str] = []
    lock = threading.Lock()

    def one() -> None:
        try:
            with db.transaction() as s:
                s.execute(text("SELECT 1"))  # the transaction is open before the race
                barrier.wait(timeout=30)
                make(s)
            result = "ok"
        except (QuotaError, TireQuotaError):
            result = "quota"
        with lock:
            outcomes.append(result)

    threads = [threading.Thread(target=one) for _ in range(CONCURRENT)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    return outcomes


def test_concurrent_submissions_respect_the_active_job_quota(postgres_url):
    ensure_schema(postgres_url)
    db = Database(postgres_url)
    try:
        with db.transaction() as s:
            create_key(s, "alice")
        settings = Settings(database_url=postgres_url, max_running_jobs_per_user=LIMIT)
        spec = JobSpec.model_validate(SPEC)
        outcomes = _race(db, lambda s: create_job(s, 1, spec, settings))
        assert sorted(outcomes) == ["ok"] * LIMIT + ["quota"] * (CONCURRENT - LIMIT), outcomes
        with db.transaction() as s:
            assert s.scalar(select(func.count()).select_from(Job)) == LIMIT
    finally:
        db.dispose()


def test_concurrent_uploads_respect_the_tire_quota(postgres_url):
    ensure_schema(postgres_url)
    db = Database(postgres_url)
    try:
        with db.transaction() as s:
            create_key(s, "alice")
        text_ = MF61_TIR.read_text()
        outcomes = _race(db, lambda s: create_tire(s, 1, "t", text_, LIMIT))
        assert sorted(outcomes) == ["ok"] * LIMIT + ["quota"] * (CONCURRENT - LIMIT), outcomes
        with db.transaction() as s:
            assert s.scalar(select(func.count()).select_from(Tire)) == LIMIT
    finally:
        db.dispose()
