"""A job's generations and individual rows as the coordinator writes them: a driver's plan
stored as rows, a told plan's outcome stored on them, leases taken and reclaimed.

A plan's ``step`` becomes the rows' evaluation ``scope`` when it asks for a subset of the
criteria; the job's context maps each scope to its criteria (``context["scopes"]``), which is
all an executor reads (:func:`services.evaluation.scope_omc`). What the steps mean is the
driver's (:mod:`analysis.drivers`)."""

from __future__ import annotations

import math

import numpy as np
from sqlalchemy import func, insert, select, update
from sqlalchemy.orm import Session

from analysis.drivers import Plan, Told
from services.context import JobContext
from services.db.models import Generation, Individual, Job, utcnow
from services.objective import complete_ranges, objective_of, omc_matrix
from services.results_store import fail_lost_rows, individual_payload
from services.states import GenerationStatus, IndividualStatus, move, moving

#: Rows still to be evaluated.
OPEN = (IndividualStatus.PENDING, IndividualStatus.LEASED)


def _plain(values) -> list[float | None]:
    return [None if not math.isfinite(v) else float(v) for v in np.asarray(values, dtype=float)]


def _scope(job: Job, plan: Plan) -> str | None:
    """The rows' scope of ``plan`` (None: every criterion), its criteria put in the context."""
    if plan.criteria is None:
        return None
    ctx = JobContext.from_stored(job.context)
    if ctx.scopes.get(plan.step) != list(plan.criteria):
        job.context = ctx.changed(scopes={**ctx.scopes, plan.step: list(plan.criteria)}).stored()
    return plan.step


def latest_generation(s: Session, job_id: str) -> Generation:
    return s.scalars(select(Generation).where(Generation.job_id == job_id)
                     .order_by(Generation.number.desc()).limit(1)).one()  # fmt: skip


def open_rows(s: Session, job_id: str, number: int) -> int:
    """How many rows of generation ``number`` are still to be evaluated."""
    return s.scalar(select(func.count()).select_from(Individual).where(
        Individual.job_id == job_id, Individual.generation == number,
        Individual.status.in_(list(OPEN))))  # fmt: skip


def generation_rows(s: Session, job_id: str, number: int) -> list[Individual]:
    return list(s.scalars(select(Individual).where(
        Individual.job_id == job_id, Individual.generation == number
    ).order_by(Individual.index)))  # fmt: skip


def insert_generation(s: Session, job: Job, number: int, plan: Plan, state: str) -> None:
    """Generation ``number`` of ``plan`` with its rows (one executemany: the generation's
    serial path); ``state``: the driver's, after the plan. Rows of a plan that simulates
    nothing (``criteria == ()``) are MODELED at once."""
    s.add(Generation(job_id=job.id, number=number, status=GenerationStatus.EVALUATING,
                     size=len(plan.designs), optimizer_state=state, phase=plan.phase,
                     lsq_start=plan.start, surrogate=plan.record))  # fmt: skip
    scope = _scope(job, plan)
    names = JobContext.from_stored(job.context).cv_names
    status = IndividualStatus.MODELED if plan.criteria == () else IndividualStatus.PENDING
    s.execute(insert(Individual.__table__), [
        {"job_id": job.id, "generation": number, "index": i, "genome": [float(v) for v in x],
         "cvs": {n: float(v) for n, v in zip(names, x, strict=True)}, "status": status,
         "attempt": 0, "scope": scope}
        for i, x in enumerate(plan.designs)])  # fmt: skip


def reopen(job: Job, gen: Generation, rows: list[Individual], plan: Plan) -> None:
    """A further plan of ``gen``: its rows PENDING again in the plan's scope, attempts from 0
    (an ABANDONED row stays: its job has failed)."""
    scope = _scope(job, plan)
    for i in plan.selected():
        r = rows[int(i)]
        if r.status == IndividualStatus.ABANDONED:
            continue
        move(r, IndividualStatus.PENDING)
        r.scope, r.attempt, r.error = scope, 0, None
        r.lease_owner = r.lease_expires_at = None
    gen.surrogate = plan.record


def complete_objective(job: Job, number: int, rows: list[Individual], events: list) -> None:
    """Generation 0 complete: the objective's ranges measured on it (the method's
    normalisation, :func:`services.objective.complete_ranges`) and every row simulated in full
    given its error and event at once — before a driver's step that may wait (a model fit)."""
    obj = job.objective
    if number != 0 or obj.get("ranges") is not None or obj.get("study"):
        return
    omc = omc_matrix([r.omc for r in rows], len(obj["names"]))
    job.objective = complete_ranges(obj, omc)
    for r, e in zip(rows, objective_of(job.objective).error(omc), strict=True):
        if r.error is None and r.scope is None and r.status != IndividualStatus.ABANDONED:
            r.error = float(e)
            events.append(("individual", individual_payload(r)))


def idle_until(s: Session, job_id: str, recheck_s: float) -> float:
    """Seconds an idle job can wait for its next full pass: until its earliest lease expiry,
    at most ``recheck_s`` (a worker's claim shortens a queue lease without a version bump)."""
    expiry = s.scalar(select(func.min(Individual.lease_expires_at)).where(
        Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED))  # fmt: skip
    if expiry is None:
        return recheck_s
    return min(recheck_s, max(0.0, (expiry - utcnow()).total_seconds()))


def store_told(rows: list[Individual], told: Told, events: list) -> None:
    """A told plan's outcome on its generation's rows: the model's figures, the assembled
    criteria and real errors of the rows simulated in full (their ``individual`` events), and
    the rows the model stood in for MODELED."""
    for i, r in enumerate(rows):
        if told.meta_error is not None:
            r.meta_error = None if not math.isfinite(told.meta_error[i]) else float(
                told.meta_error[i])  # fmt: skip
            r.meta_omc = _plain(told.meta_omc[i])
        if told.simulated is not None and told.simulated[i]:
            if told.omc is not None:
                r.omc = _plain(told.omc[i])
            if r.error is None and r.status != IndividualStatus.ABANDONED:
                r.error = float(told.errors[i])
                events.append(("individual", individual_payload(r)))
        if told.modeled is not None and told.modeled[i] and r.status in (
                IndividualStatus.DONE, IndividualStatus.MODELED):  # fmt: skip
            move(r, IndividualStatus.MODELED)


def close_generation(job: Job, gen: Generation, told: Told) -> dict:
    """Mark ``gen`` EVALUATED with the told figures; its ``generation`` event payload."""
    move(gen, GenerationStatus.EVALUATED)
    gen.evaluated_at = utcnow()
    gen.best_error = told.best_error
    gen.median_error = float(np.median(told.fitness))
    gen.mutation_rate = told.mutation_rate
    if told.record is not None:
        gen.surrogate = told.record
    return {"generation": gen.number, "size": gen.size, "best_error": gen.best_error,
            "median_error": gen.median_error, "mutation_rate": gen.mutation_rate,
            "best_so_far": told.best_so_far, "evaluations": job.evaluations}  # fmt: skip


def reclaim_expired(s: Session, job_id: str, max_attempts: int) -> tuple[bool, str | None]:
    """Expired leases → PENDING; rows whose attempts are used up fail the job (its message).
    ``(anything reclaimed or failed, the failure message)``; the job row is locked first."""
    now = utcnow()
    cond = (Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED,
            Individual.lease_expires_at < now)  # fmt: skip
    if not s.scalar(select(func.count()).select_from(Individual).where(*cond)):
        return False, None
    s.get(Job, job_id, with_for_update=True)
    rows = s.execute(select(Individual.id, Individual.generation, Individual.index,
                            Individual.attempt).where(*cond).with_for_update(skip_locked=True)
                     ).all()  # fmt: skip
    used_up = [r for r in rows if r.attempt >= max_attempts]
    if used_up:
        return True, fail_lost_rows(s, job_id, used_up, now)
    if rows:
        s.execute(update(Individual).where(
            Individual.id.in_([r.id for r in rows]),
            moving(Individual.status, [IndividualStatus.LEASED], IndividualStatus.PENDING),
        ).values(status=IndividualStatus.PENDING, lease_owner=None, lease_expires_at=None)
         .execution_options(synchronize_session=False))  # fmt: skip
    return True, None


def lease_pending(s: Session, job: Job, lease: dict, batches: int) -> list[tuple[int, str | None,
                                                                               list]]:  # fmt: skip
    """The job's PENDING rows LEASED (``lease``: the executor's columns) and cut into about
    ``batches`` batches of one generation and one scope each: ``[(generation, scope, rows)]``."""
    pending = s.execute(
        select(Individual.id, Individual.generation, Individual.genome, Individual.scope)
        .where(Individual.job_id == job.id, Individual.status == IndividualStatus.PENDING)
        .order_by(Individual.generation, Individual.index).with_for_update(skip_locked=True)
    ).all()  # fmt: skip
    if not pending:
        return []
    per_batch = max(1, math.ceil(len(pending) / batches))
    s.execute(update(Individual).where(
        Individual.id.in_([r.id for r in pending]),
        moving(Individual.status, [IndividualStatus.PENDING], IndividualStatus.LEASED),
    ).values(status=IndividualStatus.LEASED, **lease)
     .execution_options(synchronize_session=False))  # fmt: skip
    groups: dict[tuple[int, str | None], list] = {}
    for r in pending:
        groups.setdefault((r.generation, r.scope), []).append(r)
    return [(g, scope, rows[i : i + per_batch]) for (g, scope), rows in groups.items()
            for i in range(0, len(rows), per_batch)]  # fmt: skip
