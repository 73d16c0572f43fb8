"""Fixtures of the distributed tests: a service database, the broker, worker/coordinator
subprocesses, the reference run, and the invariants every finished job must satisfy.

The Redis and PostgreSQL servers are the session's (``tests.infra.fixtures``, registered by
``tests/conftest.py``); each test gets a fresh database (``postgres_url``) and its own Celery
queue on the shared Redis, so tests never see each other's messages.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy import func, select

from services.config import Settings
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.db.models import Generation, Individual, Job, JobEvent
from services.jobs import create_job
from services.security import create_key
from services.spec import JobSpec
from services.states import TERMINAL_JOB, IndividualStatus, JobStatus
from tests.distributed.procs import FAST_SETTINGS, ProcessSet, base_env, wait_until
from tests.infra.redis_server import RedisServer
from tests.paths import MF61_TIR, MF62_TIR
from tests.services.test_coordinator import library_run

#: The small job of every test (3 generations of 12 designs, fixed seed).
JOB = {
    "base_tire": {"tir": MF62_TIR.read_text()},
    "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
    "targets_from_tire": {"tire": {"tir": MF61_TIR.read_text()}},
    "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}, {"cv": "alpha_peak_norm"}],
    "optimizer": {
        "strategy": "ga",
        "settings": {"pop0": 12, "pop_min": 8, "max_generations": 3},
    },
    "seed": 7,
}
#: The same job with many generations (cancelled long before its end).
LONG_JOB = {
    **JOB,
    "optimizer": {"strategy": "ga", "settings": {"pop0": 12, "pop_min": 8, "max_generations": 60}},
}
MAX_ATTEMPTS = int(FAST_SETTINGS["TIREOPT_MAX_ATTEMPTS"])
#: Seconds a job of :data:`JOB` may take in any test (it needs a few).
JOB_TIMEOUT_S = 90.0


class Service:
    """A migrated service database with user ``alice`` and read helpers for one test."""

    def __init__(self, url: str) -> None:
        ensure_schema(url)
        self.url = url
        self.db = Database(url)
        with self.db.transaction() as s:
            create_key(s, "alice")
        self.settings = Settings(
            database_url=url, workers=2, lease_s=float(FAST_SETTINGS["TIREOPT_LEASE_S"]),
            queue_lease_s=float(FAST_SETTINGS["TIREOPT_QUEUE_LEASE_S"]),
            job_lease_s=float(FAST_SETTINGS["TIREOPT_JOB_LEASE_S"]),
            poll_s=float(FAST_SETTINGS["TIREOPT_POLL_S"]), max_attempts=MAX_ATTEMPTS,
        )  # fmt: skip

    def submit(self, data: dict = JOB) -> str:
        with self.db.transaction() as s:
            return create_job(s, 1, JobSpec.model_validate(data), self.settings).id

    def job(self, job_id: str) -> Job:
        with self.db.transaction() as s:
            return s.get(Job, job_id)

    def status(self, job_id: str) -> str:
        return self.job(job_id).status

    def rows(self, job_id: str, generation: int | None = None) -> list[Individual]:
        q = select(Individual).where(Individual.job_id == job_id)
        if generation is not None:
            q = q.where(Individual.generation == generation)
        with self.db.transaction() as s:
            return list(s.scalars(q.order_by(Individual.generation, Individual.index)))

    def events(self, job_id: str) -> list[JobEvent]:
        with self.db.transaction() as s:
            return list(
                s.scalars(select(JobEvent).where(JobEvent.job_id == job_id).order_by(JobEvent.seq))
            )

    def generations(self, job_id: str, status: str | None = None) -> int:
        q = select(func.count()).select_from(Generation).where(Generation.job_id == job_id)
        if status is not None:
            q = q.where(Generation.status == status)
        with self.db.transaction() as s:
            return int(s.scalar(q))

    def wait_terminal(self, job_id: str, timeout_s: float = JOB_TIMEOUT_S) -> str:
        """The job's terminal status; TimeoutError if it is still active after ``timeout_s``."""
        return wait_until(
            lambda: (st := self.status(job_id)) in TERMINAL_JOB and st, timeout_s,
            f"job {job_id} terminal", interval_s=0.1,
        )  # fmt: skip

    def wait_rows(self, job_id: str, predicate, timeout_s: float, what: str) -> list:
        """Poll until some rows of the job satisfy ``predicate``; return them."""

        def hit():
            return [r for r in self.rows(job_id) if predicate(r)]

        return wait_until(hit, timeout_s, what, interval_s=0.05)

    def close(self) -> None:
        self.db.dispose()


def assert_same_result(result: dict, reference) -> None:
    """The job's result is the library run's: best error, CVs, generations, evaluations."""
    opt_result, _names = reference
    assert result["best_error"] == pytest.approx(opt_result.best_error, rel=1e-12)
    np.testing.assert_allclose(list(result["cvs"].values()), opt_result.best_x, rtol=1e-12)
    assert result["generations"] == opt_result.generations
    assert result["evaluations"] == opt_result.evaluations
    assert result["stop_reason"] == opt_result.stop_reason


def assert_completed_exactly_once(service: Service, job_id: str, reference) -> list[Individual]:
    """Every invariant of a finished job; returns its rows.

    COMPLETED; one final (DONE/INVALID) row per (generation, index) and as many as the job
    counted evaluations; no row used more than ``max_attempts`` attempts; a gap-free event
    log 1..N with every individual's fitness exactly once; the library run's result.
    """
    job = service.job(job_id)
    assert job.status == JobStatus.COMPLETED, job.error_message
    rows = service.rows(job_id)
    keys = [(r.generation, r.index) for r in rows]
    assert len(keys) == len(set(keys)), "duplicated individual"
    assert len(rows) == job.evaluations == job.result["evaluations"], "lost or double-counted"
    assert sorted({g for g, _ in keys}) == list(range(job.result["generations"]))
    bad = [(r.generation, r.index, r.status) for r in rows if r.status not in
           (IndividualStatus.DONE, IndividualStatus.INVALID)]  # fmt: skip
    assert not bad, f"not evaluated: {bad}"
    over = [(r.generation, r.index, r.attempt) for r in rows if not 1 <= r.attempt <= MAX_ATTEMPTS]
    assert not over, f"attempts outside 1..{MAX_ATTEMPTS}: {over}"
    assert all(r.lease_owner is None and r.error is not None for r in rows)
    events = service.events(job_id)
    assert [e.seq for e in events] == list(range(1, len(events) + 1)), "event log has gaps"
    assert job.event_seq == len(events)
    fitness = [(e.payload["generation"], e.payload["index"]) for e in events
               if e.kind == "individual"]  # fmt: skip
    assert sorted(fitness) == sorted(keys), "a fitness event missing or repeated"
    statuses = [e.payload["status"] for e in events if e.kind == "status"]
    assert statuses == ["QUEUED", "RUNNING", "COMPLETED"]
    assert [e.payload["generation"] for e in events if e.kind == "generation"] == list(
        range(job.result["generations"])
    )
    assert job.objective["names"] == reference[1]  # the same criteria compared
    assert_same_result(job.result, reference)
    return rows


@pytest.fixture(scope="session")
def reference():
    """``library_run`` of :data:`JOB`: the ga library driven by hand (no service)."""
    return library_run(JOB)


@pytest.fixture
def pg_service(postgres_url: str) -> Iterator[Service]:
    """A fresh PostgreSQL service database."""
    service = Service(postgres_url)
    yield service
    service.close()


@pytest.fixture
def broker(redis_server: RedisServer) -> tuple[str, str]:
    """(broker URL, a Celery queue of this test's own) on the session's Redis."""
    if not redis_server.ping():  # a previous test left it down
        redis_server.restart()
    return redis_server.url, f"tireopt.test.{uuid.uuid4().hex[:10]}"


@pytest.fixture
def procs(pg_service: Service, broker: tuple[str, str], tmp_path: Path) -> Iterator[ProcessSet]:
    """Workers and coordinators of this test (database, broker and queue in their
    environment); all SIGKILLed at teardown, their log tails printed (shown on failure)."""
    url, queue = broker
    env = base_env(
        TIREOPT_DATABASE_URL=pg_service.url, TIREOPT_BROKER_URL=url,
        TIREOPT_CELERY_QUEUE=queue, TIREOPT_WORKERS="1",
    )  # fmt: skip
    ps = ProcessSet(env, tmp_path / "logs")
    try:
        yield ps
    finally:
        ps.close()
        print(ps.logs())
