"""``/v1/jobs/{id}/report`` (self-contained HTML) and ``/report.json`` (the data behind it).

The report of any finished job with a best individual: convergence, OMC table, maneuver
errors, the found tire beside its reference (the job's target tire, else its base tire)
through the job's maneuvers, tire curves and CV identification (:mod:`services.reports`).
Building one simulates two tires and draws the plots (a few seconds), so the last few are
kept in memory, keyed by job id and version (a finished job does not change).
"""

from __future__ import annotations

from fastapi import APIRouter, HTTPException
from fastapi.responses import HTMLResponse, JSONResponse

from api.cache import LruCache
from api.deps import CurrentUser, DatabaseDep
from api.responses import UNAUTHORIZED, conflict, json_content, not_found
from api.routes.jobs import _finished
from services.local_run import generation_rows
from services.reports import JobReport, build_job_report, json_safe

router = APIRouter(prefix="/v1/jobs", tags=["jobs"], responses=UNAUTHORIZED)

_CACHE: LruCache[JobReport] = LruCache(8)
_ERRORS = {**not_found("job"), **conflict("Not finished or no best individual")}


def _report(db, user, job_id: str) -> JobReport:
    """The (cached) report; the job is read in a short transaction and the report built
    after it (building simulates for seconds: no database lock is held meanwhile)."""
    with db.read() as s:
        job = _finished(s, user, job_id)
        if not job.result.get("cvs"):
            raise HTTPException(409, f"job '{job_id}' has no best individual")
        key = (job.id, int(job.version))
        hit = _CACHE.get(key)
        if hit is not None:
            return hit
        inputs = {
            "spec": dict(job.spec), "context": dict(job.context), "result": dict(job.result),
            "generations": generation_rows(s, job.id), "title": job.name or f"job {job.id}",
        }  # fmt: skip
    return _CACHE.put(key, build_job_report(**inputs))


@router.get(
    "/{job_id}/report",
    response_class=HTMLResponse,
    responses=json_content({**UNAUTHORIZED, **_ERRORS}),
)
def get_report_route(job_id: str, user: CurrentUser, db: DatabaseDep):
    """The job's report as one self-contained HTML page (images embedded)."""
    return HTMLResponse(_report(db, user, job_id).html)


@router.get("/{job_id}/report.json", responses=_ERRORS)
def get_report_data_route(job_id: str, user: CurrentUser, db: DatabaseDep) -> JSONResponse:
    """The data behind the report (SI values; the same numbers as the HTML tables)."""
    return JSONResponse(json_safe(_report(db, user, job_id).data))
