"""An exception is never a fitness (issue 20), over the real local process pool.

A batch that raises in the worker is retried at once up to ``max_attempts``; then the job ends
FAILED with the exception and where it happened, and no generation is told on its rows. A
pool process that dies (SIGKILL here, as the kernel's OOM killer would) breaks the pool: the
batches in flight come back failed, a new pool takes the retries, and the job still reproduces
the undisturbed run. The deterministic fault is a real one: the job's frozen context is
changed in the database after submission (as a worker of another version would read it), so
the worker's ``VehicleParameters`` validation raises on every attempt.
"""

from __future__ import annotations

import os
import signal
import time

from sqlalchemy import func, select, update

from services.coordinator import Coordinator
from services.db.models import Generation, Job
from services.executors import LocalExecutor
from services.results_store import BATCH_FAILED
from services.states import IndividualStatus, JobStatus
from tests.services.test_coordinator import (
    SPEC,
    _assert_same_result,
    _events,
    _job,
    _rows,
    _submit,
    library_run,
)

#: Direct targets (no target tire to simulate in the coordinator), 6 designs, 2 generations.
DIRECT = {
    **{k: v for k, v in SPEC.items() if k != "targets_from_tire"},
    "targets": [{"omc": "ay_max", "value": 9.0}, {"omc": "dbeta_day", "value": -0.0012}],
    "optimizer": {"strategy": "ga", "settings": {"pop0": 6, "pop_min": 4, "max_generations": 2}},
}


def _poison_context(db, job_id: str) -> None:
    """Make every evaluation of the job raise: a vehicle mass that is not a number."""
    with db.transaction() as s:
        job = s.get(Job, job_id)
        job.context = {**job.context, "vehicle": {**job.context["vehicle"], "mass": "heavy"}}


def _told_generations(db, job_id: str) -> int:
    with db.transaction() as s:
        return s.scalar(select(func.count()).select_from(Generation).where(
            Generation.job_id == job_id, Generation.status == "EVALUATED"))  # fmt: skip


def test_a_batch_that_raises_fails_the_job_within_the_attempt_cap(service, executor):
    db, settings = service
    settings = settings.model_copy(update={"max_attempts": 3})
    job_id = _submit(db, settings, DIRECT)
    _poison_context(db, job_id)
    failures: list[dict] = []
    coord = Coordinator(db, executor, settings, on_failure=lambda _j, f: failures.append(f))
    t0 = time.monotonic()
    status = coord.run_until_finished(job_id, timeout_s=120)
    elapsed = time.monotonic() - t0
    job = _job(db, job_id)
    assert status == JobStatus.FAILED
    assert elapsed < settings.lease_s  # at once: no lease had to expire
    msg = job.error_message
    assert msg.startswith("generation 0: a batch of ") and "failed 3 of 3 attempts" in msg, msg
    assert "ValidationError" in msg and "mass" in msg  # the exception, naming the field
    assert "(at " in msg and ".py:" in msg  # and where it was raised
    # the first failure was reported at once, with its text, and then retried
    assert failures[0]["retry"] is True and "ValidationError" in failures[0]["error"]
    assert failures[-1]["retry"] is False
    rows = _rows(db, job_id)
    assert {r.generation for r in rows} == {0}
    assert all(1 <= r.attempt <= 3 for r in rows)
    assert all(r.error is None and r.omc is None for r in rows)  # nothing became a fitness
    assert {r.status for r in rows} == {IndividualStatus.ABANDONED}  # none left leased
    assert _told_generations(db, job_id) == 0 and job.objective.get("ranges") is None
    events = _events(db, job_id)
    failed = [e.payload for e in events if e.kind == BATCH_FAILED]
    assert {f["attempt"] for f in failed} == {1, 2, 3} and not any(
        f["retry"] for f in failed if f["attempt"] == 3
    )
    assert [e.payload["status"] for e in events if e.kind == "status"] == [
        "QUEUED", "RUNNING", "FAILED",
    ]  # fmt: skip
    assert not any(e.kind == "individual" for e in events)


def test_a_killed_pool_process_is_retried_in_a_new_pool(service):
    """SIGKILL of a pool process mid-batch: the batches in flight fail (BrokenProcessPool),
    are dispatched again to a new pool, and the job ends as the undisturbed run does."""
    db, settings = service
    data = {**SPEC, "optimizer": {"strategy": "ga", "settings": {
        "pop0": 8, "pop_min": 6, "max_generations": 2}}}  # fmt: skip
    reference = library_run(data)
    job_id = _submit(db, settings, data)
    executor = LocalExecutor(2)
    try:
        coord = Coordinator(db, executor, settings)
        coord.run_once()  # generation 0 and the target's OMC
        coord.run_once()  # dispatched: the pool's processes start
        deadline = time.monotonic() + 60
        while not executor._pool._processes and time.monotonic() < deadline:
            time.sleep(0.01)
        assert any(r.status == IndividualStatus.LEASED for r in _rows(db, job_id))
        victim = next(iter(executor._pool._processes))
        os.kill(victim, signal.SIGKILL)
        status = coord.run_until_finished(job_id, timeout_s=300)
    finally:
        executor.close()
    job = _job(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    _assert_same_result(job.result, reference)
    failed = [e.payload for e in _events(db, job_id) if e.kind == BATCH_FAILED]
    assert failed and all("BrokenProcessPool" in f["error"] and f["retry"] for f in failed)
    rows = _rows(db, job_id)
    assert all(r.status in (IndividualStatus.DONE, IndividualStatus.INVALID) for r in rows)
    assert max(r.attempt for r in rows if r.generation == 0) == 2  # retried once


def test_a_late_failure_of_a_finished_job_changes_nothing(service, executor):
    """A failure report for rows that are no longer leased (the job ended) is ignored."""
    from services.evaluation import BatchResult
    from services.results_store import record_batch_failure

    db, settings = service
    job_id = _submit(db, settings, DIRECT)
    assert Coordinator(db, executor, settings).run_until_finished(job_id, 120) == "COMPLETED"
    before = _job(db, job_id).version
    ids = [r.id for r in _rows(db, job_id)]
    late = BatchResult(job_id, 0, ids, [], [], [], 0.0, "w", "RuntimeError: late")
    assert record_batch_failure(db, late, settings.max_attempts) == "ignored"
    with db.transaction() as s:
        s.execute(update(Job).where(Job.id == job_id).values(status=JobStatus.RUNNING))
    assert record_batch_failure(db, late, settings.max_attempts) == "ignored"  # none leased
    assert _job(db, job_id).version == before
