"""``/v1/jobs``: create, list, read (ETag), cancel, generations, individuals, events, stream,
best so far, its curves, result and result ``.tir``. Every query is filtered by the caller
(another user's job is 404)."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Header, HTTPException, Path, Query, Request, Response
from fastapi.responses import PlainTextResponse
from fastapi.sse import EventSourceResponse, ServerSentEvent
from sqlalchemy import func, select

from api.cache import LruCache
from api.deps import CurrentUser, DatabaseDep, SessionDep, SettingsDep
from api.responses import (
    NOT_MODIFIED,
    TOO_LARGE,
    TOO_MANY_JOBS,
    UNAUTHORIZED,
    conflict,
    json_content,
    not_found,
)
from api.schemas import (
    BestOut,
    EventOut,
    GenerationOut,
    IndividualOut,
    JobCurvesOut,
    JobOut,
    JobSummary,
    ResultOut,
)
from ga.stopping import StopSettings
from services.db.events import events_after
from services.db.models import Generation, Individual, Job
from services.jobs import QuotaError, cancel_job, create_job, get_job, list_jobs
from services.results import result_tir_text
from services.spec import JobSpec
from services.states import TERMINAL_JOB, JobStatus

router = APIRouter(prefix="/v1/jobs", tags=["jobs"], responses=UNAUTHORIZED)

NOT_FOUND = not_found("job")


def _max_generations(spec: dict) -> int:
    """The job's generation cap: its optimizer's ``max_generations`` (default 100); 1 for a
    study (one generation of sample designs)."""
    if spec.get("kind", "optimize") != "optimize":
        return 1
    settings = (spec.get("optimizer") or {}).get("settings") or {}
    default = StopSettings.model_fields["max_generations"].default
    return int(settings.get("max_generations", default))


def _summary_fields(s, job: Job) -> dict:
    gens, best = s.execute(
        select(func.count(Generation.id), func.min(Generation.best_error)).where(
            Generation.job_id == job.id, Generation.status == "EVALUATED"
        )
    ).one()
    return {
        "id": job.id, "name": job.name, "status": job.status, "seed": job.seed,
        "version": job.version, "evaluations": job.evaluations, "generations": int(gens or 0),
        "max_generations": _max_generations(job.spec or {}),
        "best_error": best, "created_at": job.created_at, "started_at": job.started_at,
        "finished_at": job.finished_at,
    }  # fmt: skip


def _job_out(s, job: Job) -> JobOut:
    ctx = job.context or {}
    omc = (job.objective or {}).get("names") or ctx.get("omc") or []
    return JobOut(
        **_summary_fields(s, job), spec=job.spec, error_message=job.error_message,
        omc=list(omc), design_variables=list(ctx.get("cv_names", [])),
    )  # fmt: skip


def _etag(job: Job) -> str:
    return f'W/"{job.id}-{job.version}"'


def _owned(s, user, job_id: str) -> Job:
    job = get_job(s, user.id, job_id)
    if job is None:
        raise HTTPException(404, f"job '{job_id}' not found")
    return job


@router.post(
    "",
    status_code=201,
    response_model=JobOut,
    responses={**TOO_LARGE, **TOO_MANY_JOBS},
)
def create_job_route(spec: JobSpec, user: CurrentUser, s: SessionDep, settings: SettingsDep):
    """Submit a job (validated against the catalogues; QUEUED until a coordinator starts it)."""
    try:
        job = create_job(s, user.id, spec, settings)
    except QuotaError as exc:
        raise HTTPException(429, str(exc)) from None
    return _job_out(s, job)


@router.get("", response_model=list[JobSummary])
def list_jobs_route(
    user: CurrentUser,
    s: SessionDep,
    status: JobStatus | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 100,
    offset: Annotated[int, Query(ge=0, le=1_000_000)] = 0,
):
    """Your jobs, newest first."""
    return [
        JobSummary(**_summary_fields(s, j)) for j in list_jobs(s, user.id, status, limit, offset)
    ]


@router.get(
    "/{job_id}",
    response_model=JobOut,
    responses={**NOT_FOUND, **NOT_MODIFIED},
)
def get_job_route(
    job_id: str,
    user: CurrentUser,
    s: SessionDep,
    response: Response,
    if_none_match: Annotated[str | None, Header()] = None,
):
    """One job; ``ETag: W/"<id>-<version>"`` and ``If-None-Match`` → 304."""
    job = _owned(s, user, job_id)
    tag = _etag(job)
    if if_none_match is not None and tag in [t.strip() for t in if_none_match.split(",")]:
        return Response(status_code=304, headers={"ETag": tag})
    response.headers["ETag"] = tag
    return _job_out(s, job)


@router.post(
    "/{job_id}/cancel",
    response_model=JobOut,
    responses={**NOT_FOUND, **conflict("The job has already ended")},
)
def cancel_job_route(job_id: str, user: CurrentUser, s: SessionDep):
    """Request cancellation: QUEUED/RUNNING → CANCELLING → CANCELLED (by the coordinator)."""
    job = _owned(s, user, job_id)
    if job.status == JobStatus.CANCELLING:
        return _job_out(s, job)
    if not cancel_job(s, job):
        raise HTTPException(409, f"job '{job_id}' is {job.status}: nothing to cancel")
    s.refresh(job)
    return _job_out(s, job)


@router.get("/{job_id}/generations", response_model=list[GenerationOut], responses=NOT_FOUND)
def list_generations_route(
    job_id: str,
    user: CurrentUser,
    s: SessionDep,
    after: Annotated[int, Query(ge=-1, le=1_000_000)] = -1,
):
    """Generations with ``number > after`` (cursor polling)."""
    _owned(s, user, job_id)
    rows = s.scalars(
        select(Generation).where(Generation.job_id == job_id, Generation.number > after)
        .order_by(Generation.number)
    )  # fmt: skip
    return [GenerationOut.model_validate(g, from_attributes=True) for g in rows]


@router.get(
    "/{job_id}/generations/{number}/individuals",
    response_model=list[IndividualOut],
    responses=NOT_FOUND,
)
def list_individuals_route(
    job_id: str,
    number: Annotated[int, Path(ge=0, le=1_000_000)],
    user: CurrentUser,
    s: SessionDep,
    limit: Annotated[int, Query(ge=1, le=1000)] = 200,
    offset: Annotated[int, Query(ge=0, le=1_000_000)] = 0,
):
    """Individuals of generation ``number`` by index (paged)."""
    _owned(s, user, job_id)
    rows = s.scalars(
        select(Individual).where(Individual.job_id == job_id, Individual.generation == number)
        .order_by(Individual.index).limit(limit).offset(offset)
    )  # fmt: skip
    return [IndividualOut.model_validate(r, from_attributes=True) for r in rows]


@router.get("/{job_id}/events", response_model=list[EventOut], responses=NOT_FOUND)
def list_events_route(
    job_id: str,
    user: CurrentUser,
    s: SessionDep,
    after: Annotated[int, Query(ge=0, le=2**31 - 1)] = 0,
    limit: Annotated[int, Query(ge=1, le=5000)] = 1000,
):
    """Events with ``seq > after`` in order (cursor polling)."""
    _owned(s, user, job_id)
    return [
        EventOut.model_validate(e, from_attributes=True)
        for e in events_after(s, job_id, after, limit)
    ]


#: Largest event cursor accepted (``Last-Event-ID`` / ``?after=``): events.seq is a 32-bit int.
MAX_CURSOR = 2**31 - 1


def _stream_cursor(
    job_id: str,
    user: CurrentUser,
    db: DatabaseDep,
    last_event_id: Annotated[str | None, Header()] = None,
    after: Annotated[int | None, Query(ge=0, le=MAX_CURSOR)] = None,
) -> int:
    """The stream's start cursor, checked before the response starts (unknown job → 404).

    The stream body runs after the 200 has been sent, so the ownership check cannot live
    there. ``Last-Event-ID`` wins over ``?after=`` when it is a decimal number in range; any
    other value (a client's opaque id) is ignored.
    """
    with db.transaction() as s:
        _owned(s, user, job_id)
    cursor = after or 0
    if last_event_id is not None:
        raw = last_event_id.strip()
        if raw.isascii() and raw.isdigit() and int(raw) <= MAX_CURSOR:
            cursor = int(raw)
    return cursor


@router.get(
    "/{job_id}/stream",
    response_class=EventSourceResponse,
    responses=json_content({**UNAUTHORIZED, **NOT_FOUND}),
)
async def stream_job_route(
    job_id: str,
    request: Request,
    db: DatabaseDep,
    cursor: Annotated[int, Depends(_stream_cursor)],
) -> AsyncIterator[ServerSentEvent]:
    """Server-Sent Events of the job's event log: ``id`` = seq, ``event`` = kind, ``data`` =
    payload (JSON). Resumes after ``Last-Event-ID`` (or ``?after=``); ends when the job ends."""

    def read(after: int) -> tuple[list, str]:
        with db.transaction() as s:
            rows = events_after(s, job_id, after, 500)
            return [(e.seq, e.kind, e.payload) for e in rows], s.get(Job, job_id).status

    while True:
        # in a worker thread: a blocking SQLite wait (busy timeout) on the event loop would
        # stall every request, including the one holding the lock
        events, status = await asyncio.to_thread(read, cursor)
        for seq, kind, payload in events:
            cursor = seq
            yield ServerSentEvent(id=str(seq), event=kind, data=payload)
        if not events:
            if status in TERMINAL_JOB:
                return
            if await request.is_disconnected():
                return
            await asyncio.sleep(0.25)


@router.get("/{job_id}/best", response_model=BestOut, responses=NOT_FOUND)
def get_best_route(job_id: str, user: CurrentUser, s: SessionDep):
    """The evaluated individual with the lowest Err so far and its OMC table (target, value,
    error term [%]); ``individual`` is null before the first result (and for studies)."""
    from services.live import best_individual, live_omc_table

    job = _owned(s, user, job_id)
    ind = best_individual(s, job)
    return BestOut(
        individual=None if ind is None else IndividualOut.model_validate(ind, from_attributes=True),
        omc_table=live_omc_table(job, ind),
    )


_CURVES: LruCache[JobCurvesOut] = LruCache(32)


@router.get("/{job_id}/curves", response_model=JobCurvesOut, responses=NOT_FOUND)
def get_curves_route(job_id: str, user: CurrentUser, db: DatabaseDep):
    """Tire curves F_y(α), F_x(κ), M_z(α) (pure slip, γ = 0, ISO-W) and the ramp-steer β(a_y),
    δ_H(a_y) (ISO 8855) of the base tire, the target tire (if the job has one) and the best
    tire so far, on the job's vehicle. Computed once per best individual (a few tenths of a
    second) and kept in memory."""
    from services.live import best_individual, job_curves

    with db.transaction() as s:  # read, then simulate outside the transaction (SQLite lock)
        job = _owned(s, user, job_id)
        ind = best_individual(s, job)
        key = (job.id, None if ind is None else ind.id)
        context = dict(job.context or {})
        best_cvs = None if ind is None else dict(ind.cvs)
    hit = _CURVES.get(key)
    if hit is not None:
        return hit
    return _CURVES.put(key, JobCurvesOut(individual_id=key[1], **job_curves(context, best_cvs)))


def _finished(s, user, job_id: str) -> Job:
    job = _owned(s, user, job_id)
    if job.status not in TERMINAL_JOB or job.result is None:
        raise HTTPException(409, f"job '{job_id}' is {job.status}: no result yet")
    return job


@router.get(
    "/{job_id}/result",
    response_model=ResultOut,
    responses={**NOT_FOUND, **conflict("The job has not finished (or has no result)")},
)
def get_result_route(job_id: str, user: CurrentUser, s: SessionDep):
    """Best CVs, MF parameters, OMC vs target table, stop reason, generations, wall time."""
    return _finished(s, user, job_id).result


@router.get(
    "/{job_id}/result.tir",
    response_class=PlainTextResponse,
    responses=json_content(
        {**UNAUTHORIZED, **NOT_FOUND, **conflict("Not finished or no best individual")}
    ),
)
def get_result_tir_route(
    job_id: str,
    user: CurrentUser,
    s: SessionDep,
    axle: Annotated[
        Literal["both", "front", "rear"],
        Query(description="A per-axle design's 'front' or 'rear' tire ('both': the tire of "
              "all four wheels, or the front tire of a per-axle design)"),
    ] = "both",
):  # fmt: skip
    """The best tire as a ``.tir`` file built on the base tire's file."""
    job = _finished(s, user, job_id)
    if not job.result.get("cvs"):
        raise HTTPException(409, f"job '{job_id}' has no best individual")
    try:
        text = result_tir_text(job.context, job.result, axle)
    except ValueError as exc:
        raise HTTPException(422, str(exc)) from exc
    name = job_id if axle == "both" else f"{job_id}_{axle}"
    return PlainTextResponse(
        text, headers={"Content-Disposition": f'attachment; filename="{name}.tir"'}
    )
