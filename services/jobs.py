"""Jobs: create (validated, quota-checked, in one transaction), read, cancel (owner-scoped)."""

from __future__ import annotations

import uuid

from sqlalchemy import func, select, update
from sqlalchemy.orm import Session

from services.config import Settings
from services.db.events import append_event
from services.db.models import Job, utcnow
from services.db.owner_lock import lock_owner
from services.spec import JobSpec, resolve_spec
from services.states import JobStatus, moving
from services.tires import tire_lookup


class QuotaError(Exception):
    """The user already runs the maximum number of jobs (HTTP 429)."""


def create_job(session: Session, owner_id: int, spec: JobSpec, settings: Settings) -> Job:
    """Resolve the spec (tires, versions) and insert a QUEUED job with its first event.

    The running-jobs quota is checked in the same transaction that inserts the job, after
    locking the owner's row (:func:`lock_owner`), so two concurrent submissions of one user
    cannot both pass the count (PostgreSQL; SQLite's ``BEGIN IMMEDIATE`` already serialises
    writers). Raises :class:`services.spec.SpecError` or :class:`QuotaError`; nothing is
    written then.
    """
    context = resolve_spec(spec, tire_lookup(session, owner_id))
    lock_owner(session, owner_id)
    running = session.scalar(
        select(func.count())
        .select_from(Job)
        .where(
            Job.owner_id == owner_id,
            Job.status.in_([JobStatus.QUEUED, JobStatus.RUNNING, JobStatus.CANCELLING]),
        )
    )
    if running >= settings.max_running_jobs_per_user:
        raise QuotaError(
            f"you already have {running} active jobs (limit {settings.max_running_jobs_per_user})"
        )
    job = Job(
        id=str(uuid.uuid4()), owner_id=owner_id, name=spec.name, status=JobStatus.QUEUED,
        spec=spec.model_dump(mode="json"), seed=spec.seed, version=0, event_seq=0,
        context=context, evaluations=0,
    )  # fmt: skip
    session.add(job)
    session.flush()
    append_event(session, job.id, "status", {"status": JobStatus.QUEUED})
    return job


def get_job(session: Session, owner_id: int, job_id: str) -> Job | None:
    job = session.get(Job, job_id) if len(job_id) <= 36 else None
    return job if job is not None and job.owner_id == owner_id else None


def cancel_job(session: Session, job: Job) -> bool:
    """Compare-and-set QUEUED/RUNNING → CANCELLING; False if the job had already ended."""
    n = session.execute(
        update(Job)
        .where(
            Job.id == job.id,
            moving(Job.status, [JobStatus.QUEUED, JobStatus.RUNNING], JobStatus.CANCELLING),
        )
        .values(status=JobStatus.CANCELLING, updated_at=utcnow())
    ).rowcount
    if n:
        append_event(session, job.id, "status", {"status": JobStatus.CANCELLING})
    return bool(n)
