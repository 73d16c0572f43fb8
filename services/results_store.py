"""Storing and leasing individuals: the writes both the coordinator and remote workers make.

* :func:`store_batch_results` writes a batch's results **first-writer-wins**: a row is written
  only while it is not final (DONE/INVALID/ABANDONED/MODELED) and still needs the batch's
  ``scope`` (a surrogate job re-opens partially evaluated rows for a full evaluation), so a
  batch delivered twice, or a late result after a re-dispatch, never duplicates or overwrites
  anything. Fitness events are
  appended in the same transaction once the job's error ranges are known.
* :func:`claim_rows` is a worker's start of a batch: it takes over the rows that are still
  leased to the queue (or whose lease expired), counts the attempt, and abandons rows whose
  attempts are used up (the poison-message cap kept in the database, not in the broker).
* :func:`renew_lease` extends a running batch's lease (the worker's heartbeat).
"""

from __future__ import annotations

from datetime import timedelta

import numpy as np
from sqlalchemy import or_, select, update

from services.db.engine import Database
from services.db.events import append_events
from services.db.models import Individual, Job, utcnow
from services.evaluation import BatchResult
from services.objective import objective_of, omc_matrix
from services.states import ACTIVE_JOB, FINAL_INDIVIDUAL, IndividualStatus, JobStatus

#: Lease owner of rows dispatched to a broker queue and not yet started by a worker.
QUEUE_OWNER = "queue"


def individual_payload(r: Individual) -> dict:
    """The ``individual`` event's payload."""
    return {
        "generation": r.generation, "index": r.index, "id": r.id, "status": r.status,
        "error": r.error, "reason": r.reason,
    }  # fmt: skip


def penalty_error(objective: dict | None) -> float | None:
    """Err of an individual with every OMC missing (None while the ranges are unknown)."""
    if objective is None or objective.get("ranges") is None:
        return None
    k = len(objective["names"])
    return float(objective_of(objective).error(np.full((1, k), np.nan))[0])


def store_batch_results(db: Database, res: BatchResult) -> int:
    """Write a batch's results first-writer-wins; return how many rows it wrote.

    Nothing is written for a job that is no longer running (cancelled or finished).
    """
    if res.error is not None:
        return 0
    now = utcnow()
    with db.transaction() as s:
        job = s.get(Job, res.job_id, with_for_update=True)
        if job is None or job.status not in ACTIVE_JOB or job.status == JobStatus.CANCELLING:
            return 0
        objective = job.objective
        errors = None
        full = res.scope is None  # a partial evaluation has no error of its own
        if full and objective is not None and objective.get("ranges") is not None:
            errors = objective_of(objective).error(omc_matrix(res.omc, len(objective["names"])))
        rows = {
            r.id: r
            for r in s.scalars(
                select(Individual).where(Individual.id.in_(res.ids)).with_for_update()
            )
        }
        events = []
        written = 0
        per = res.eval_s / max(1, len(res.ids))
        for j, iid in enumerate(res.ids):
            r = rows.get(iid)
            if r is None or r.status in FINAL_INDIVIDUAL or r.scope != res.scope:
                continue  # the first writer won, or the row now needs another evaluation
            r.omc = res.omc[j]
            r.status = res.statuses[j]
            r.reason = res.reasons[j]
            r.error = None if errors is None else float(errors[j])
            r.lease_owner = None
            r.lease_expires_at = None
            r.finished_at = now
            r.eval_s = per
            written += 1
            if errors is not None:
                events.append(("individual", individual_payload(r)))
        job.evaluations += written
        append_events(s, res.job_id, events)
        if written and not events:
            job.version += 1
    return written


def claim_rows(
    db: Database, job_id: str, ids: list[int], owner: str, lease_s: float, max_attempts: int
) -> list[Individual]:
    """Take over the batch's rows for ``owner``; return the rows to evaluate.

    A row is taken if it is LEASED to the queue, to ``owner`` itself, or its lease expired;
    rows another live worker holds, or that are final, are left alone (a duplicate
    delivery). Each taken row counts one attempt; a row past ``max_attempts`` is ABANDONED
    with the missing-OMC penalty instead. Returns [] when the job is not running.
    """
    now = utcnow()
    with db.transaction() as s:
        job = s.get(Job, job_id, with_for_update=True)
        if job is None or job.status != JobStatus.RUNNING:
            return []
        rows = list(
            s.scalars(
                select(Individual)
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
            )
        )
        take, events = [], []
        pen = penalty_error(job.objective)
        for r in rows:
            if r.attempt >= max_attempts:  # used up: abandon without counting another one
                r.status = IndividualStatus.ABANDONED
                r.reason = f"abandoned after {r.attempt} attempts"
                r.lease_owner = None
                r.lease_expires_at = None
                r.finished_at = now
                r.error = pen
                if pen is not None:
                    events.append(("individual", individual_payload(r)))
                continue
            r.attempt += 1
            r.lease_owner = owner
            r.lease_expires_at = now + timedelta(seconds=lease_s)
            r.started_at = now
            take.append(r)
        append_events(s, job_id, events)
        s.flush()
        for r in take:
            s.expunge(r)
        return take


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
