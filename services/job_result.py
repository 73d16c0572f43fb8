"""A job's stored result at its end: the best simulated individual with its tire
(:func:`services.results.build_result`) and what its driver adds."""

from __future__ import annotations

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from analysis.drivers import JobDriver, StudyDriver
from services.db.models import Generation, Individual, Job, utcnow
from services.results import build_result
from services.states import GenerationStatus, JobStatus


def job_result(s: Session, job: Job, status: str, stop_reason: str | None,
               driver: JobDriver | None) -> dict:  # fmt: skip
    """The result of ``job`` ending ``status``. A study that completed reports its analysis
    instead of a best design."""
    best = s.scalars(
        select(Individual).where(Individual.job_id == job.id, Individual.error.is_not(None))
        .order_by(Individual.error, Individual.generation, Individual.index).limit(1)
    ).first()  # fmt: skip
    gens = s.scalar(select(func.count()).select_from(Generation).where(
        Generation.job_id == job.id, Generation.status == GenerationStatus.EVALUATED))  # fmt: skip
    wall = (utcnow() - (job.started_at or job.created_at)).total_seconds()
    best_d = None
    if best is not None and job.objective and job.objective.get("ranges") is not None:
        best_d = {"generation": best.generation, "index": best.index, "genome": best.genome,
                  "omc": best.omc, "error": best.error}  # fmt: skip
    result = build_result(status=status, context=job.context, objective=job.objective,
                          best=best_d, stop_reason=stop_reason, generations=int(gens or 0),
                          evaluations=job.evaluations, wall_s=wall)  # fmt: skip
    if isinstance(driver, StudyDriver) and status == JobStatus.COMPLETED:
        result.update(kind=driver.study, best_error=None, cvs={}, omc_table=[],
                      best_individual=None, mf_parameters={}, analysis=driver.analysis,
                      stop_reason=f"{driver.study} study complete")  # fmt: skip
    if driver is not None:
        result.update(driver.report())
    return result
