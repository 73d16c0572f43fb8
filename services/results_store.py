"""Storing and leasing individuals: the writes both the coordinator and remote workers make.

* :func:`store_batch_results` writes a batch's results **first-writer-wins**: a row is written
  only while it is not final (DONE/INVALID/ABANDONED/MODELED) and still needs the batch's
  ``scope`` (a further plan of a generation re-opens rows for more criteria), so a
  batch delivered twice, or a late result after a re-dispatch, never duplicates or overwrites
  anything. Fitness events are
  appended in the same transaction once the job's error ranges are known.
* :func:`claim_rows` is a worker's start of a batch: it takes over the rows that are still
  leased to the queue (or whose lease expired) and counts the attempt.
* :func:`renew_lease` extends a running batch's lease (the worker's heartbeat).
* :func:`record_batch_failure` and :func:`fail_lost_rows`: **an exception is never a result**
  (issue 20). A batch that raised, or whose rows got no result within their lease, is retried
  up to ``max_attempts``; after that the job ends FAILED with the cause, its rows ABANDONED
  without an error value, and no generation is told on them. A design that cannot be
  simulated is something else: it comes back INVALID with its reason (a result).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import timedelta

from sqlalchemy import bindparam, or_, select, update

from services.db.engine import Database
from services.db.events import append_events
from services.db.models import Individual, Job, utcnow
from services.evaluation import BatchResult
from services.objective import objective_of, omc_matrix
from services.states import (
    ACTIVE_JOB,
    FINAL_INDIVIDUAL,
    IndividualStatus,
    JobStatus,
    check_move,
    moving,
)

#: Event kind of a batch that raised (payload: generation, size, attempt, max_attempts, error,
#: worker, retry): written at once, so a client sees the first failure with its text.
BATCH_FAILED = "batch_failed"

#: Lease owner of rows dispatched to a broker queue and not yet started by a worker.
QUEUE_OWNER = "queue"


#: The fields of an ``individual`` event.
_PAYLOAD_FIELDS = ("generation", "index", "id", "status", "error", "reason")


def individual_payload(r, **changes) -> dict:
    """The ``individual`` event's payload of row ``r`` (an :class:`Individual` or a selected
    row with those columns), the fields in ``changes`` taking their new values."""
    return {k: changes[k] if k in changes else getattr(r, k) for k in _PAYLOAD_FIELDS}


def store_batch_results(db: Database, res: BatchResult) -> int:
    """Write a batch's results first-writer-wins; return how many rows it wrote.

    Nothing is written for a job that is no longer running (cancelled or finished). Four
    statements whatever the batch size: the job row locked (its status and objective only,
    not the large context), the batch's rows locked, one executemany UPDATE of the rows still
    open, one executemany INSERT of their events.
    """
    if res.error is not None:
        return 0
    now = utcnow()
    with db.transaction() as s:
        job = s.execute(
            select(Job.status, Job.objective).where(Job.id == res.job_id).with_for_update()
        ).one_or_none()  # fmt: skip
        if job is None or job.status not in ACTIVE_JOB or job.status == JobStatus.CANCELLING:
            return 0
        objective = job.objective
        errors = None
        full = res.scope is None  # a subset of the criteria has no error of its own
        if full and objective is not None and objective.get("ranges") is not None:
            errors = objective_of(objective).error(omc_matrix(res.omc, len(objective["names"])))
        current = {
            r.id: r
            for r in s.execute(
                select(Individual.id, Individual.generation, Individual.index,
                       Individual.status, Individual.scope)
                .where(Individual.id.in_(res.ids))
                .with_for_update()
            )
        }  # fmt: skip
        per = res.eval_s / max(1, len(res.ids))
        values, events = [], []
        for j, iid in enumerate(res.ids):
            r = current.get(iid)
            if r is None or r.status in FINAL_INDIVIDUAL or r.scope != res.scope:
                continue  # the first writer won, or the row now needs another evaluation
            check_move(r.status, IndividualStatus(res.statuses[j]))
            error = None if errors is None else float(errors[j])
            values.append({"row_id": iid, "omc": res.omc[j], "status": res.statuses[j],
                           "reason": res.reasons[j], "error": error})  # fmt: skip
            if errors is not None:
                events.append(("individual", individual_payload(
                    r, status=res.statuses[j], error=error, reason=res.reasons[j])))  # fmt: skip
        if not values:
            return 0
        table = Individual.__table__
        s.execute(
            table.update()
            .where(table.c.id == bindparam("row_id"))
            .values(omc=bindparam("omc"), status=bindparam("status"),
                    reason=bindparam("reason"), error=bindparam("error"), lease_owner=None,
                    lease_expires_at=None, finished_at=now, eval_s=per),
            values,
        )  # fmt: skip
        bump = {"evaluations": Job.evaluations + len(values)}
        if not events:  # append_events bumps the version itself
            bump["version"] = Job.version + 1
        s.execute(update(Job).where(Job.id == res.job_id).values(**bump))
        append_events(s, res.job_id, events)
    return len(values)


@dataclass(frozen=True)
class ClaimedRow:
    """A row a worker took over: what it needs to evaluate it."""

    id: int
    index: int
    genome: list[float]
    scope: str | None
    attempt: int  #: this attempt's number (1 for the first)


def claim_rows(
    db: Database, job_id: str, ids: list[int], owner: str, lease_s: float, max_attempts: int
) -> list[ClaimedRow]:
    """Take over the batch's rows for ``owner``; return the rows to evaluate.

    A row is taken if it is LEASED to the queue, to ``owner`` itself, or its lease expired;
    rows another live worker holds, or that are final, are left alone (a duplicate
    delivery). Each taken row counts one attempt; rows past ``max_attempts`` (their last
    holders died or hung) fail the job instead (:func:`fail_lost_rows`) and nothing is
    taken. Returns [] when the job is not running. One statement each for the job's lock,
    the rows' lock and the lease (whatever the batch size).
    """
    now = utcnow()
    with db.transaction() as s:
        status = s.execute(
            select(Job.status).where(Job.id == job_id).with_for_update()
        ).scalar_one_or_none()  # fmt: skip
        if status != JobStatus.RUNNING:
            return []
        rows = s.execute(
            select(Individual.id, Individual.generation, Individual.index, Individual.genome,
                   Individual.scope, Individual.attempt)
            .where(
                Individual.id.in_(ids),
                Individual.job_id == job_id,
                Individual.status == IndividualStatus.LEASED,
                or_(
                    Individual.lease_owner.in_([QUEUE_OWNER, owner]),
                    Individual.lease_expires_at < now,
                ),
            )
            .order_by(Individual.index)
            .with_for_update(skip_locked=True)
        ).all()  # fmt: skip
        used_up = [r for r in rows if r.attempt >= max_attempts]
        if used_up:
            fail_lost_rows(s, job_id, used_up, now)
            return []
        take = rows
        if take:
            s.execute(
                update(Individual)
                .where(Individual.id.in_([r.id for r in take]))
                .values(attempt=Individual.attempt + 1, lease_owner=owner,
                        lease_expires_at=now + timedelta(seconds=lease_s), started_at=now)
                .execution_options(synchronize_session=False)
            )  # fmt: skip
        return [ClaimedRow(r.id, r.index, list(r.genome), r.scope, r.attempt + 1) for r in take]


def _abandon(s, reason: str, now, *where) -> None:
    """Mark the open (PENDING, LEASED) rows matching ``where`` ABANDONED with ``reason`` and
    no error value (a failed job's rows)."""
    s.execute(
        update(Individual)
        .where(*where, moving(Individual.status, [IndividualStatus.PENDING,
                                                  IndividualStatus.LEASED],
                              IndividualStatus.ABANDONED))
        .values(status=IndividualStatus.ABANDONED, reason=reason[:2000], lease_owner=None,
                lease_expires_at=None, finished_at=now, error=None)
        .execution_options(synchronize_session=False)
    )  # fmt: skip


def fail_job(s, job_id: str, message: str, now, events: list | None = None) -> None:
    """End the (locked, active) job FAILED with ``message``; its status event after ``events``.

    Its rows still open (PENDING, LEASED) are ABANDONED: nothing of a failed job stays leased.
    """
    _abandon(s, "the job failed", now, Individual.job_id == job_id)
    s.execute(
        update(Job).where(Job.id == job_id, moving(Job.status, [JobStatus.QUEUED,
                                                               JobStatus.RUNNING,
                                                               JobStatus.CANCELLING],
                                                   JobStatus.FAILED))
        .values(status=JobStatus.FAILED, error_message=message, finished_at=now,
                lease_owner=None, lease_expires_at=None)
    )  # fmt: skip
    payload = {"status": JobStatus.FAILED, "error": message}
    append_events(s, job_id, [*(events or []), ("status", payload)])


def fail_lost_rows(s, job_id: str, rows: list, now) -> str:
    """Rows (id, generation, index, attempt) that got no result in their ``attempt`` leases:
    the job ends FAILED naming them; they are ABANDONED. Returns the message."""
    first = min(rows, key=lambda r: (r.generation, r.index))
    attempts = max(r.attempt for r in rows)
    message = (
        f"generation {first.generation}: {len(rows)} individual(s) (index {first.index} "
        f"first) got no result in {attempts} attempts: their leases expired (the worker "
        f"died, was killed or hung)"
    )
    _abandon(
        s,
        f"no result after {attempts} attempts (lease expired)",
        now,
        Individual.id.in_([r.id for r in rows]),
    )
    fail_job(s, job_id, message, now)
    return message


def record_batch_failure(db: Database, res: BatchResult, max_attempts: int,
                         owner: str | None = None) -> str:  # fmt: skip
    """A batch raised (``res.error``): retry its rows, or fail the job at the attempt cap.

    The rows still leased (to ``owner`` when given) go back to PENDING at once when their
    attempts are below ``max_attempts`` (the coordinator dispatches them again), with the
    error as their reason; otherwise the job ends FAILED with a message naming the error,
    where it happened and the attempts, and the rows are ABANDONED without an error value.
    Either way a :data:`BATCH_FAILED` event is written. Returns ``"retry"``, ``"failed"``
    or ``"ignored"`` (the job is not running, or no row is still leased).
    """
    now = utcnow()
    with db.transaction() as s:
        job = s.execute(
            select(Job.status).where(Job.id == res.job_id).with_for_update()
        ).one_or_none()  # fmt: skip
        if job is None or job.status != JobStatus.RUNNING:
            return "ignored"
        cond = [Individual.id.in_(res.ids), Individual.status == IndividualStatus.LEASED]
        if owner is not None:
            cond.append(Individual.lease_owner == owner)
        rows = s.execute(
            select(Individual.id, Individual.generation, Individual.index, Individual.attempt)
            .where(*cond).with_for_update()
        ).all()  # fmt: skip
        if not rows:
            return "ignored"
        attempt = max(r.attempt for r in rows)
        retry = attempt < max_attempts
        event = (BATCH_FAILED, {
            "generation": res.generation, "size": len(rows), "attempt": attempt,
            "max_attempts": max_attempts, "error": res.error, "worker": res.worker,
            "retry": retry,
        })  # fmt: skip
        if retry:
            s.execute(
                update(Individual)
                .where(Individual.id.in_([r.id for r in rows]),
                       moving(Individual.status, [IndividualStatus.LEASED],
                              IndividualStatus.PENDING))
                .values(status=IndividualStatus.PENDING, lease_owner=None, lease_expires_at=None,
                        reason=f"attempt {attempt} failed: {res.error}"[:2000])
                .execution_options(synchronize_session=False)
            )  # fmt: skip
            append_events(s, res.job_id, [event])
            return "retry"
        where = f" on {res.worker}" if res.worker else ""
        message = (
            f"generation {res.generation}: a batch of {len(rows)} individual(s) failed "
            f"{attempt} of {max_attempts} attempts{where}: {res.error}"
        )
        _abandon(s, res.error, now, Individual.id.in_([r.id for r in rows]))
        fail_job(s, res.job_id, message, now, [event])
        return "failed"


def renew_lease(db: Database, ids: list[int], owner: str, lease_s: float) -> int:
    """Extend ``owner``'s lease on ``ids`` by ``lease_s`` from now; return rows renewed."""
    with db.transaction() as s:
        return s.execute(
            update(Individual)
            .where(
                Individual.id.in_(ids),
                Individual.lease_owner == owner,
                Individual.status == IndividualStatus.LEASED,
            )
            .values(lease_expires_at=utcnow() + timedelta(seconds=lease_s))
        ).rowcount
