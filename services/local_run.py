"""Run one job to its end without a server (``tireopt optimize``, ``validate``, ``compensate``).

The job goes through the same service parts as over HTTP — :func:`services.jobs.create_job`
(spec resolution, cost check), the :class:`services.coordinator.Coordinator` loop and the
configured executor (``TIREOPT_EXECUTOR``: the local process pool by default, Celery workers
otherwise) — against a database that defaults to a SQLite file in the output directory (the
embedded default). What it returns is read back from the database, so a run here and a job
of the service give the same result for the same spec and seed.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.config import Settings
from services.coordinator import Coordinator
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.db.models import Generation, Job, User
from services.executors import make_executor
from services.jobs import create_job
from services.security import create_key
from services.spec import JobSpec


@dataclass
class LocalRun:
    """A finished job as the database holds it."""

    job_id: str
    status: str
    result: dict
    context: dict
    spec: dict
    generations: list[dict] = field(default_factory=list)
    message: str | None = None


def generation_rows(session: Session, job_id: str) -> list[dict]:
    """Per evaluated generation: ``{number, best_error, median_error, size, mutation_rate,
    phase, lsq_start}`` (the last two: composite strategies, else None).

    ``best_error``/``median_error`` are the method's Err [%] of that generation's individuals;
    ``mutation_rate`` is the GA's rate that produced the generation (None for other strategies).
    """

    rows = session.scalars(
        select(Generation)
        .where(Generation.job_id == job_id, Generation.status == "EVALUATED")
        .order_by(Generation.number)
    )
    return [
        {"number": g.number, "best_error": g.best_error, "median_error": g.median_error,
         "size": g.size, "mutation_rate": g.mutation_rate, "phase": g.phase,
         "lsq_start": g.lsq_start}
        for g in rows
    ]  # fmt: skip


def _cli_user_id(session: Session) -> int:
    user = session.scalars(select(User).where(User.name == "cli")).first()
    if user is None:
        create_key(session, "cli")
        user = session.scalars(select(User).where(User.name == "cli")).one()
    return user.id


def create_local_job(spec: JobSpec, settings: Settings):
    """Insert the job for ``spec`` (schema created if needed); ``(database, job_id)``.

    Raises :class:`services.spec.SpecError` for a spec the service would reject (422);
    nothing is written then. The running-jobs quota does not apply (one local user).
    """

    ensure_schema(settings.database_url)
    db = Database(settings.database_url)
    quota_free = settings.model_copy(update={"max_running_jobs_per_user": 10**6})
    try:
        with db.transaction() as s:
            job_id = create_job(s, _cli_user_id(s), spec, quota_free).id
    except Exception:
        db.dispose()
        raise
    return db, job_id


def run_local_job(
    db,
    job_id: str,
    settings: Settings,
    on_generation: Callable[[str, dict], None] | None = None,
    on_failure: Callable[[str, dict], None] | None = None,
) -> LocalRun:
    """Run a created job to its end with the configured executor; the finished job's data.

    ``settings.executor``/``workers`` choose the executor; ``on_generation(job_id, info)`` is
    called after each generation, ``on_failure(job_id, {generation, error, retry})`` at once
    when a batch raised. The database is disposed of afterwards.
    """

    executor = make_executor(settings.executor, settings.workers)
    t0 = time.perf_counter()
    try:
        coordinator = Coordinator(
            db, executor, settings, job_ids=[job_id], on_generation=on_generation,
            on_failure=on_failure,
        )  # fmt: skip
        status = coordinator.run_until_finished(job_id)
    finally:
        executor.close()
    with db.transaction() as s:
        job = s.get(Job, job_id)
        result = dict(job.result or {})
        run = LocalRun(
            job_id, status, result, dict(job.context), dict(job.spec),
            generation_rows(s, job_id), job.error_message,
        )  # fmt: skip
    result.setdefault("status", status)
    result.setdefault("wall_s", time.perf_counter() - t0)
    result["job_id"] = job_id
    db.dispose()
    return run
