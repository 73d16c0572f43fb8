"""One contract for every way of running jobs: {local, Celery} executor × {SQLite, PostgreSQL}.

The ``backend`` fixture (the Optuna ``STORAGE_MODES`` pattern) yields a database and a way to
run its jobs:

* ``local+sqlite`` / ``local+postgresql``: an in-process :class:`Coordinator` with a
  :class:`LocalExecutor` (process pool; the coordinator stores the results);
* ``celery+postgresql``: a ``tireopt coordinator`` subprocess publishing to a real Redis and
  two ``tireopt worker -c 1`` subprocesses writing their results to PostgreSQL themselves.

Every backend must end a job exactly as the ga library driven by hand does
(``library_run``), with one row and one fitness event per individual, must take a
surrogate-assisted job's decisions as the analysis library does (rows evaluated partially,
then in full, by whoever holds them), and must stop a job promptly when it is cancelled.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from sqlalchemy import select

from services.coordinator import Coordinator
from services.db.models import Generation, Individual, Job
from services.executors import LocalExecutor
from services.jobs import cancel_job
from services.states import GenerationStatus, JobStatus
from tests.distributed.conftest import (
    JOB_TIMEOUT_S,
    LONG_JOB,
    Service,
    assert_completed_exactly_once,
)
from tests.distributed.procs import WorkerProcess, wait_until
from tests.services.surrogate_case import SPEC as SURROGATE_JOB
from tests.services.surrogate_case import assert_matches_library
from tests.services.surrogate_case import library_run as surrogate_library_run

BACKENDS = ["local+sqlite", "local+postgresql", "celery+postgresql"]


@dataclass
class Backend:
    """A service database and what runs its jobs (started by :meth:`start`)."""

    name: str
    service: Service
    start: Callable[[], None]
    workers: list[WorkerProcess] = field(default_factory=list)

    @property
    def url(self) -> str:
        return self.service.url

    def run(self, job_id: str, timeout_s: float = JOB_TIMEOUT_S) -> str:
        """Run the job to its end; its terminal status."""
        self.start()
        return self.service.wait_terminal(job_id, timeout_s)


@pytest.fixture(scope="module")
def local_executor() -> Iterator[LocalExecutor]:
    """One process pool for the module's local backends (spawning it takes seconds)."""
    ex = LocalExecutor(2)
    yield ex
    ex.close()


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Backend]:
    executor_kind, db_kind = request.param.split("+")
    if db_kind == "sqlite":
        service = Service(f"sqlite:///{tmp_path / 'service.db'}")
    else:
        service = request.getfixturevalue("pg_service")
    if executor_kind == "celery":
        procs = request.getfixturevalue("procs")
        workers = [procs.worker(wait=False), procs.worker(wait=False)]
        # idles until the test submits a job; at least 2 batches a generation even if the
        # inspected worker count comes back short under load
        procs.coordinator(TIREOPT_BATCHES_PER_WORKER="2")
        for w in workers:
            w.wait_ready()
        yield Backend(request.param, service, lambda: None, workers)
        return
    coordinator = Coordinator(service.db, request.getfixturevalue("local_executor"),
                              service.settings)  # fmt: skip
    thread = threading.Thread(target=coordinator.run_forever, name="coordinator", daemon=True)

    def start() -> None:
        if thread.ident is None:
            thread.start()

    try:
        yield Backend(request.param, service, start)
    finally:
        coordinator.stop()
        if thread.ident is not None:
            thread.join(timeout=30)
            assert not thread.is_alive(), "the coordinator thread did not stop"
        if db_kind == "sqlite":
            service.close()


def test_job_completes_exactly_once_with_the_library_result(backend: Backend, reference):
    """The job reaches COMPLETED with exactly one final (DONE/INVALID) row per
    (generation, index), a gap-free event log carrying every fitness once, and the same
    best error, CVs, generations and evaluations as the library run (rel 1e-12). With
    Celery, both workers stored batches and together exactly one result per individual."""
    job_id = backend.service.submit()
    assert backend.run(job_id) == JobStatus.COMPLETED
    rows = assert_completed_exactly_once(backend.service, job_id, reference)
    if backend.workers:
        stored = {w.name: w.stored() for w in backend.workers}
        assert all(sum(n) > 0 for n in stored.values()), f"a worker stored nothing: {stored}"
        assert sum(map(sum, stored.values())) == len(rows)


@pytest.fixture(scope="module")
def surrogate_reference():
    """The analysis library's run of the surrogate-assisted job (no service)."""
    return surrogate_library_run(SURROGATE_JOB)


def test_surrogate_job_takes_the_library_decisions(backend: Backend, surrogate_reference):
    """A surrogate-assisted job: the same per-generation modes, Kendall τ, best design and
    simulation counts as the library, one row per (generation, index); with Celery the
    workers read each row's scope (partial, then full) from the database themselves."""
    job_id = backend.service.submit(SURROGATE_JOB)
    assert backend.run(job_id) == JobStatus.COMPLETED, backend.service.job(job_id).error_message
    with backend.service.db.transaction() as s:
        job = s.get(Job, job_id)
        gens = list(s.scalars(select(Generation).where(Generation.job_id == job_id)
                              .order_by(Generation.number)))  # fmt: skip
        rows = list(s.scalars(select(Individual).where(Individual.job_id == job_id)))
        s.expunge_all()
    assert_matches_library(job, gens, surrogate_reference)
    keys = [(r.generation, r.index) for r in rows]
    assert len(keys) == len(set(keys))
    assert job.result["surrogate"]["real_evaluations"] == sum(r.error is not None for r in rows)


def test_cancel_mid_job_stops_within_five_seconds(backend: Backend):
    """Cancelling a running job (after its first generation) ends it CANCELLED within 5 s;
    from the cancel on no generation is created, no result is stored and no event follows
    CANCELLED, even while batches that were in flight finish."""
    service = backend.service
    job_id = service.submit(LONG_JOB)
    backend.start()
    wait_until(
        lambda: service.generations(job_id, GenerationStatus.EVALUATED) >= 1, JOB_TIMEOUT_S,
        "first generation evaluated", interval_s=0.05,
    )  # fmt: skip
    with service.db.transaction() as s:
        assert cancel_job(s, s.get(Job, job_id))
    t_cancel = time.monotonic()
    generations = service.generations(job_id)  # final: _advance needs a RUNNING job
    evaluations = service.job(job_id).evaluations
    assert service.wait_terminal(job_id, timeout_s=5.0) == JobStatus.CANCELLED
    assert time.monotonic() - t_cancel < 5.0
    events = service.events(job_id)
    time.sleep(1.5)  # several coordinator passes; in-flight batches land and are dropped
    job = service.job(job_id)
    assert job.status == JobStatus.CANCELLED
    assert service.generations(job_id) == generations
    assert job.evaluations == evaluations
    later = service.events(job_id)
    assert [e.seq for e in later] == [e.seq for e in events] == list(range(1, len(events) + 1))
    statuses = [e.payload["status"] for e in later if e.kind == "status"]
    assert statuses == ["QUEUED", "RUNNING", "CANCELLING", "CANCELLED"]
    assert later[-1].kind == "status"
    assert job.result["status"] == JobStatus.CANCELLED
    assert service.generations(job_id) < LONG_JOB["optimizer"]["settings"]["max_generations"]
