"""One job never stops the coordinator for the others (issue 21).

A job whose start raises (here: a stored spec that no longer validates — what the service wrote
before finite numbers were enforced, ``"mass": null`` where ``Infinity`` had been sent) and a
job whose advance raises (its stored objective broken mid-run) end FAILED with the cause; the
coordinator's passes never raise, and another user's good job, submitted after the poisoned
one, completes with the result it has alone.
"""

from __future__ import annotations

import time

from sqlalchemy import select

from services.coordinator import Coordinator
from services.db.events import append_event
from services.db.models import Generation, Job
from services.security import create_key
from services.states import JobStatus
from tests.services.test_coordinator import SPEC, _assert_same_result, _job, _submit, library_run


def _submit_as(db, settings, owner_id: int) -> str:
    from services.jobs import create_job
    from services.spec import JobSpec

    with db.transaction() as s:
        return create_job(s, owner_id, JobSpec.model_validate(SPEC), settings).id


def _poison(db, job_id: str) -> None:
    """The stored spec of ``job_id`` no longer validates (``"mass": null``)."""
    with db.transaction() as s:
        job = s.get(Job, job_id)
        job.spec = {**job.spec, "vehicle": {"mass": None}}


def test_a_poisoned_start_fails_alone_and_a_bystander_completes(service, executor):
    db, settings = service
    with db.transaction() as s:
        create_key(s, "bob")  # user 2
    poisoned = _submit_as(db, settings, 1)
    _poison(db, poisoned)
    time.sleep(0.01)  # the good job is the younger: the pass starts the poisoned one first
    good = _submit_as(db, settings, 2)
    coord = Coordinator(db, executor, settings)
    t0 = time.monotonic()
    for _ in range(20000):  # every pass completes: none raises
        coord.run_once()
        if _job(db, good).status not in (JobStatus.QUEUED, JobStatus.RUNNING):
            break
        executor.wait(settings.poll_s)
    bad = _job(db, poisoned)
    assert bad.status == JobStatus.FAILED
    assert bad.error_message.startswith("coordinator: ValidationError"), bad.error_message
    assert "vehicle" in bad.error_message and "(at " in bad.error_message
    job = _job(db, good)
    assert job.status == JobStatus.COMPLETED, job.error_message
    _assert_same_result(job.result, library_run(SPEC))
    assert time.monotonic() - t0 < 300


def test_an_advance_that_raises_fails_that_job_only(service, executor):
    """Mid-run: the stored objective of one job loses its targets; its next tell raises
    (KeyError) and fails it, while the other job of the same pass goes on."""
    db, settings = service
    a, b = _submit(db, settings), _submit(db, settings)
    coord = Coordinator(db, executor, settings)
    while True:  # until both have generation 0 told
        coord.run_once()
        with db.transaction() as s:
            told = s.scalars(select(Generation.job_id).where(Generation.status == "EVALUATED"))
            if {a, b} <= set(told):
                break
        executor.wait(settings.poll_s)
    with db.transaction() as s:
        job = s.get(Job, a)
        job.objective = {k: v for k, v in job.objective.items() if k != "targets"}
        append_event(s, a, "note", {"why": "test: objective broken"})
    status = coord.run_until_finished(b, timeout_s=300)
    assert status == JobStatus.COMPLETED
    broken = _job(db, a)
    assert broken.status == JobStatus.FAILED
    assert broken.error_message.startswith("coordinator: KeyError: 'targets'"), broken.error_message
