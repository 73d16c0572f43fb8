"""Fault injection with Celery + PostgreSQL: real ``redis-server``, real worker and
coordinator subprocesses, SIGKILL at the worst moment.

Each test ends with :func:`assert_completed_exactly_once`: the job COMPLETED, no individual is
lost or duplicated (one row per (generation, index), as many as evaluations counted), no row
used more than ``max_attempts`` attempts, the event log is gap-free with every fitness once,
and the result is the library run's for the same seed.

``TIREOPT_TEST_BATCH_DELAY_S`` makes each batch sleep after claiming its rows, so "mid-batch"
is a window of seconds: the tests wait until the database shows rows LEASED to a pool process
(``celery-<host>-<pid>``), then strike.
"""

from __future__ import annotations

import re
import uuid
from datetime import timedelta

import redis
from sqlalchemy import update

from services.coordinator import Coordinator
from services.db.models import Individual, utcnow
from services.evaluation import BatchRequest
from services.executors.celery import task_id
from services.results_store import QUEUE_OWNER
from services.states import IndividualStatus, JobStatus
from tests.distributed.conftest import MAX_ATTEMPTS, assert_completed_exactly_once
from tests.distributed.procs import alive, owner_pid, publish_batch, wait_until

#: Seconds to wait for a batch to be claimed by a worker.
CLAIM_TIMEOUT_S = 30.0


def claimed(r) -> bool:
    """The row is LEASED to a worker's pool process (claimed, being evaluated)."""
    return r.status == IndividualStatus.LEASED and (r.lease_owner or "").startswith("celery-")


def queued(r) -> bool:
    """The row is LEASED to the broker queue (published, not yet claimed)."""
    return r.status == IndividualStatus.LEASED and r.lease_owner == QUEUE_OWNER


def test_sigkill_of_a_pool_child_mid_batch(pg_service, procs, reference):
    """SIGKILL of the pool process running a batch: the worker's main process forks a
    replacement, and the batch is evaluated again (the redelivered message finds the dead
    child's live lease and does nothing; the lease expires and the coordinator re-dispatches
    it), so its rows end DONE after a second attempt and the job completes unchanged."""
    worker = procs.worker(TIREOPT_TEST_BATCH_DELAY_S="2")
    procs.coordinator()
    job_id = pg_service.submit()
    rows = pg_service.wait_rows(job_id, claimed, CLAIM_TIMEOUT_S, "a batch claimed")
    victim = owner_pid(rows[0].lease_owner)
    batch = {r.id for r in rows if r.lease_owner == rows[0].lease_owner}
    assert victim in worker.pool_children()
    worker.kill_child(victim)
    replaced = wait_until(
        lambda: (kids := worker.pool_children()) and victim not in kids and kids, 20.0,
        "a replacement pool process",
    )  # fmt: skip
    assert not alive(victim) and worker.running
    assert pg_service.wait_terminal(job_id) == JobStatus.COMPLETED
    done = assert_completed_exactly_once(pg_service, job_id, reference)
    assert all(r.attempt >= 2 for r in done if r.id in batch), "the killed batch was not redone"
    assert worker.running and replaced
    assert re.search(rf"pid:{victim} exited with 'signal 9", worker.log())


def test_sigkill_of_a_whole_worker_mid_batch(pg_service, procs, reference):
    """SIGKILL of a whole worker (main process and pool) while it runs a batch and a second
    worker is alive: the survivor evaluates the dead worker's batch once its lease expires
    (re-dispatch, or the broker's redelivery of the unacknowledged message), and all results
    stored come from exactly one of the two workers' batches."""
    workers = procs.workers(2, TIREOPT_TEST_BATCH_DELAY_S="2")
    procs.coordinator()
    job_id = pg_service.submit()
    rows = pg_service.wait_rows(job_id, claimed, CLAIM_TIMEOUT_S, "a batch claimed")
    child = owner_pid(rows[0].lease_owner)
    victim = next(w for w in workers if child in w.pool_children())
    survivor = next(w for w in workers if w is not victim)
    batch = {r.id for r in rows if r.lease_owner == rows[0].lease_owner}
    victim.kill_group()
    assert not victim.running and not alive(child)
    assert pg_service.wait_terminal(job_id) == JobStatus.COMPLETED
    done = assert_completed_exactly_once(pg_service, job_id, reference)
    assert all(r.attempt >= 2 for r in done if r.id in batch), "the killed batch was not redone"
    assert survivor.running
    assert sum(victim.stored()) + sum(survivor.stored()) == len(done)
    assert sum(survivor.stored()) >= len(batch)


def test_the_same_batch_delivered_three_times(pg_service, procs, broker, reference):
    """A batch published three times (the coordinator's message, a duplicate with the same
    deterministic task id, one with another id) while no worker runs, then consumed by two
    workers at once: one delivery claims and stores the rows, the others store nothing
    (rows held by a live worker or already final), so every individual has one row and one
    fitness event and the evaluations are counted once."""
    url, queue = broker
    procs.coordinator()  # no worker yet: the inspected slots fall back to 1, one batch
    job_id = pg_service.submit()
    rows = pg_service.wait_rows(job_id, queued, CLAIM_TIMEOUT_S, "generation 0 dispatched")
    gen0 = pg_service.rows(job_id, 0)
    assert [r.id for r in rows] == [r.id for r in gen0], "generation 0 is not one batch"
    ids = [r.id for r in gen0]
    original = task_id(BatchRequest(job_id, 0, ids))
    other = f"duplicate-{uuid.uuid4().hex[:8]}"
    publish_batch(url, queue, job_id, 0, ids, original)
    publish_batch(url, queue, job_id, 0, ids, other)
    workers = procs.workers(2, TIREOPT_TEST_BATCH_DELAY_S="1")
    assert pg_service.wait_terminal(job_id) == JobStatus.COMPLETED
    done = assert_completed_exactly_once(pg_service, job_id, reference)
    assert all(r.attempt == 1 for r in done), "a duplicate counted an attempt"
    log = "".join(w.log() for w in workers)
    returns = {
        tid: [int(n) for n in re.findall(rf"\[{re.escape(tid)}\] succeeded in \S+: (\d+)", log)]
        for tid in (original, other)
    }
    assert sorted(returns[original] + returns[other]) == [0, 0, len(ids)], returns
    assert sum(sum(w.stored()) for w in workers) == len(done)


def test_redis_restart_mid_job(pg_service, procs, broker, redis_server, reference):
    """A Redis restart (no persistence: the queued message and the unacknowledged one are
    gone) while one batch runs and another waits in the queue: the queue lease and the
    running lease expire, the coordinator re-dispatches both batches, the worker and the
    coordinator reconnect by themselves, and the job completes with the same result."""
    url, queue = broker
    worker = procs.worker(TIREOPT_TEST_BATCH_DELAY_S="1.5")
    procs.coordinator(TIREOPT_BATCHES_PER_WORKER="2")  # 2 batches: one runs, one is queued
    job_id = pg_service.submit()
    client = redis.Redis.from_url(url, socket_timeout=5, socket_connect_timeout=5)
    try:
        wait_until(
            lambda: (rows := pg_service.rows(job_id))
            and any(map(claimed, rows)) and any(map(queued, rows)) and client.llen(queue),
            CLAIM_TIMEOUT_S, "one batch running and one queued", interval_s=0.02,
        )  # fmt: skip
        redis_server.restart()
        assert client.llen(queue) == 0  # the queued message is lost
    finally:
        client.close()
        if not redis_server.ping():
            redis_server.restart()
    assert pg_service.wait_terminal(job_id) == JobStatus.COMPLETED
    assert_completed_exactly_once(pg_service, job_id, reference)
    assert worker.running and all(p.running for p in procs.procs)


def test_sigkill_of_the_coordinator_mid_job(pg_service, procs, reference):
    """SIGKILL of the coordinator process while generation 1 is being evaluated: the worker
    still stores that batch (it writes to the database itself); a new coordinator takes the
    job over once the dead one's job lease expires and finishes with the same result."""
    procs.worker(TIREOPT_TEST_BATCH_DELAY_S="1")
    first = procs.coordinator()
    job_id = pg_service.submit()
    pg_service.wait_rows(
        job_id, lambda r: r.generation == 1 and claimed(r), CLAIM_TIMEOUT_S,
        "generation 1 claimed",
    )  # fmt: skip
    first.kill_group()
    assert pg_service.status(job_id) == JobStatus.RUNNING
    wait_until(
        lambda: all(r.status == IndividualStatus.DONE or r.status == IndividualStatus.INVALID
                    for r in pg_service.rows(job_id, 1)),
        CLAIM_TIMEOUT_S, "generation 1 stored without a coordinator",
    )  # fmt: skip
    assert pg_service.generations(job_id) == 2  # nothing advances without a coordinator
    procs.coordinator()
    assert pg_service.wait_terminal(job_id) == JobStatus.COMPLETED
    assert_completed_exactly_once(pg_service, job_id, reference)


def test_a_batch_redelivered_after_its_last_attempt_fails_the_job(pg_service, procs, broker):
    """The attempt cap in the database: a batch whose rows used all ``max_attempts`` (the
    last holder died, its lease expired) and whose message is delivered once more before the
    coordinator reclaims it fails the job in the worker, without counting an attempt beyond
    the cap and without evaluating anything: a lost batch is never a result."""
    url, queue = broker
    job_id = pg_service.submit()
    Coordinator(pg_service.db, None, pg_service.settings)._begin(job_id)  # generation 0 only
    ids = [r.id for r in pg_service.rows(job_id, 0)]
    with pg_service.db.transaction() as s:
        s.execute(
            update(Individual).where(Individual.id.in_(ids)).values(
                status=IndividualStatus.LEASED, lease_owner="celery-gone-1",
                lease_expires_at=utcnow() - timedelta(seconds=1), attempt=MAX_ATTEMPTS,
            )
        )  # fmt: skip
    worker = procs.worker()
    publish_batch(url, queue, job_id, 0, ids, "redelivered")
    worker.wait_for_log(r"\[redelivered\] succeeded in \S+: 0", timeout_s=30.0)
    rows = pg_service.rows(job_id, 0)
    assert {r.status for r in rows} == {IndividualStatus.ABANDONED}
    assert [r.attempt for r in rows] == [MAX_ATTEMPTS] * len(rows)
    assert {r.reason for r in rows} == {f"no result after {MAX_ATTEMPTS} attempts (lease expired)"}
    assert all(r.lease_owner is None and r.omc is None and r.error is None for r in rows)
    job = pg_service.job(job_id)
    assert job.status == JobStatus.FAILED and job.evaluations == 0
    assert job.error_message.startswith(
        f"generation 0: {len(ids)} individual(s) (index 0 first) got no result in "
        f"{MAX_ATTEMPTS} attempts"
    ), job.error_message


def test_a_batch_that_raises_fails_the_job_within_the_attempt_cap(pg_service, procs):
    """An exception in the worker (here: the job's stored context names a vehicle mass that
    is not a number, so every evaluation raises) is retried at once, up to ``max_attempts``,
    then the job ends FAILED with the exception and where it was raised. Nothing is told to
    the optimizer: no generation closes, no individual gets an error value."""
    from sqlalchemy import select

    from services.db.models import Job
    from services.results_store import BATCH_FAILED

    job_id = pg_service.submit()
    Coordinator(pg_service.db, None, pg_service.settings)._begin(job_id)  # targets, generation 0
    with pg_service.db.transaction() as s:
        job = s.scalars(select(Job).where(Job.id == job_id)).one()
        job.context = {**job.context, "vehicle": {**job.context["vehicle"], "mass": "heavy"}}
    procs.worker()
    procs.coordinator()
    assert pg_service.wait_terminal(job_id, timeout_s=60) == JobStatus.FAILED
    job = pg_service.job(job_id)
    msg = job.error_message
    assert f"failed {MAX_ATTEMPTS} of {MAX_ATTEMPTS} attempts on " in msg, msg
    assert "ValidationError" in msg and "mass" in msg
    assert "(at services/context.py:" in msg and "in vehicle_model" in msg  # the stored context
    rows = pg_service.rows(job_id)
    assert {r.generation for r in rows} == {0}
    assert all(1 <= r.attempt <= MAX_ATTEMPTS for r in rows)
    assert all(r.error is None and r.omc is None for r in rows)
    assert {r.status for r in rows} == {IndividualStatus.ABANDONED}
    assert pg_service.generations(job_id, "EVALUATED") == 0 and job.evaluations == 0
    events = pg_service.events(job_id)
    failed = [e.payload for e in events if e.kind == BATCH_FAILED]
    assert {f["attempt"] for f in failed} == set(range(1, MAX_ATTEMPTS + 1))
    assert all(f["worker"].startswith(("celery", "")) for f in failed)
    assert [e.payload["status"] for e in events if e.kind == "status"][-1] == "FAILED"
