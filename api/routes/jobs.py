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
from api.deps import CurrentUser, DatabaseDep, ReadSessionDep, SessionDep, SettingsDep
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
from services.db.events import events_after
from services.db.models import Generation, Individual, Job
from services.jobs import QuotaError, cancel_job, create_job, get_job
from services.live import best_individual, job_curves, live_omc_table
from services.results import result_tir_text
from services.spec import JobSpec, default_max_generations
from services.states import TERMINAL_JOB, JobStatus

router = APIRouter(prefix="/v1/jobs", tags=["jobs"], responses=UNAUTHORIZED)

NOT_FOUND = not_found("job")


#: The job row's columns a job's summary needs, and small parts of its JSON columns read in
#: the database (the spec and the context hold the tires' ``.tir`` texts: tens of kB that a
#: poll should not read, parse or send; issue 21).
_LIGHT = (
    Job.id, Job.owner_id, Job.name, Job.status, Job.seed, Job.version, Job.evaluations,
    Job.error_message, Job.created_at, Job.started_at, Job.finished_at,
    Job.spec["kind"].as_string().label("kind"),
    Job.spec[("optimizer", "settings", "max_generations")].as_integer().label("max_gen"),
    Job.spec[("optimizer", "strategy")].as_string().label("strategy"),
    Job.objective["names"].label("objective_omc"),
    Job.context["omc"].label("context_omc"),
    Job.context["cv_names"].label("cv_names"),
)  # fmt: skip


def _max_generations(row) -> int:
    """The job's generation cap: its optimizer's ``max_generations`` (else its strategy's
    default); 1 for a study (one generation of sample designs)."""
    if (row.kind or "optimize") != "optimize":
        return 1
    if row.max_gen is not None:
        return int(row.max_gen)
    return default_max_generations(row.strategy)


def _summary_fields(s, row) -> dict:
    gens, best = s.execute(
        select(func.count(Generation.id), func.min(Generation.best_error)).where(
            Generation.job_id == row.id, Generation.status == "EVALUATED"
        )
    ).one()
    return {
        "id": row.id, "name": row.name, "status": row.status, "seed": row.seed,
        "version": row.version, "evaluations": row.evaluations, "generations": int(gens or 0),
        "max_generations": _max_generations(row),
        "best_error": best, "created_at": row.created_at, "started_at": row.started_at,
        "finished_at": row.finished_at,
    }  # fmt: skip


def _light(s, user, job_id: str):
    """The caller's job as a row of :data:`_LIGHT` columns; 404 if unknown or another's."""
    row = s.execute(select(*_LIGHT).where(Job.id == job_id[:64])).one_or_none()
    if row is None or row.owner_id != user.id:
        raise HTTPException(404, f"job '{job_id}' not found")
    return row


def _job_out(s, row, with_spec: bool = False) -> JobOut:
    spec = None
    if with_spec:
        spec = s.execute(select(Job.spec).where(Job.id == row.id)).scalar_one()
    omc = row.objective_omc or row.context_omc or []
    return JobOut(
        **_summary_fields(s, row), spec=spec, error_message=row.error_message,
        omc=list(omc), design_variables=list(row.cv_names or []),
    )  # fmt: skip


def _etag(row) -> str:
    return f'W/"{row.id}-{row.version}"'


def _check_owned(s, user, job_id: str) -> None:
    """404 unless ``job_id`` is the caller's (one indexed column read)."""
    owner = s.execute(select(Job.owner_id).where(Job.id == job_id[:64])).scalar_one_or_none()
    if owner is None or owner != user.id:
        raise HTTPException(404, f"job '{job_id}' not found")


def _owned(s, user, job_id: str) -> Job:
    """The caller's whole job row (for the routes that need its spec, context or result)."""
    job = get_job(s, user.id, job_id)
    if job is None:
        raise HTTPException(404, f"job '{job_id}' not found")
    return job


#: ``?include=spec``: the job's spec in its representation (left out by default: it holds the
#: tires' ``.tir`` texts).
IncludeQuery = Annotated[
    list[Literal["spec"]],
    Query(description="Parts to include: 'spec' (the submitted spec, with the tires' .tir "
          "texts; left out by default)"),
]  # fmt: skip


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
    return _job_out(s, _light(s, user, job.id), with_spec=True)


@router.get("", response_model=list[JobSummary])
def list_jobs_route(
    user: CurrentUser,
    s: ReadSessionDep,
    status: JobStatus | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 100,
    offset: Annotated[int, Query(ge=0, le=1_000_000)] = 0,
):
    """Your jobs, newest first."""
    q = select(*_LIGHT).where(Job.owner_id == user.id)
    if status is not None:
        q = q.where(Job.status == status)
    rows = s.execute(q.order_by(Job.created_at.desc()).limit(limit).offset(offset)).all()
    return [JobSummary(**_summary_fields(s, r)) for r in rows]


@router.get(
    "/{job_id}",
    response_model=JobOut,
    responses={**NOT_FOUND, **NOT_MODIFIED},
)
def get_job_route(
    job_id: str,
    user: CurrentUser,
    s: ReadSessionDep,
    response: Response,
    include: IncludeQuery = [],  # noqa: B006 - FastAPI copies query defaults
    if_none_match: Annotated[str | None, Header()] = None,
):
    """One job (without its spec unless ``?include=spec``); ``ETag: W/"<id>-<version>"`` and
    ``If-None-Match`` → 304."""
    row = _light(s, user, job_id)
    with_spec = "spec" in include
    tag = _etag(row) if not with_spec else _etag(row)[:-1] + '-spec"'
    if if_none_match is not None and tag in [t.strip() for t in if_none_match.split(",")]:
        return Response(status_code=304, headers={"ETag": tag})
    response.headers["ETag"] = tag
    return _job_out(s, row, with_spec)


@router.post(
    "/{job_id}/cancel",
    response_model=JobOut,
    responses={**NOT_FOUND, **conflict("The job has already ended")},
)
def cancel_job_route(job_id: str, user: CurrentUser, s: SessionDep):
    """Request cancellation: QUEUED/RUNNING → CANCELLING → CANCELLED (by the coordinator)."""
    row = _light(s, user, job_id)
    if row.status == JobStatus.CANCELLING:
        return _job_out(s, row)
    if not cancel_job(s, row):
        raise HTTPException(409, f"job '{job_id}' is {row.status}: nothing to cancel")
    return _job_out(s, _light(s, user, job_id))


@router.get("/{job_id}/generations", response_model=list[GenerationOut], responses=NOT_FOUND)
def list_generations_route(
    job_id: str,
    user: CurrentUser,
    s: ReadSessionDep,
    after: Annotated[int, Query(ge=-1, le=1_000_000)] = -1,
):
    """Generations with ``number > after`` (cursor polling)."""
    _check_owned(s, user, job_id)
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
    s: ReadSessionDep,
    limit: Annotated[int, Query(ge=1, le=1000)] = 200,
    offset: Annotated[int, Query(ge=0, le=1_000_000)] = 0,
):
    """Individuals of generation ``number`` by index (paged)."""
    _check_owned(s, user, job_id)
    rows = s.scalars(
        select(Individual).where(Individual.job_id == job_id, Individual.generation == number)
        .order_by(Individual.index).limit(limit).offset(offset)
    )  # fmt: skip
    return [IndividualOut.model_validate(r, from_attributes=True) for r in rows]


@router.get("/{job_id}/events", response_model=list[EventOut], responses=NOT_FOUND)
def list_events_route(
    job_id: str,
    user: CurrentUser,
    s: ReadSessionDep,
    after: Annotated[int, Query(ge=0, le=2**31 - 1)] = 0,
    limit: Annotated[int, Query(ge=1, le=5000)] = 1000,
):
    """Events with ``seq > after`` in order (cursor polling)."""
    _check_owned(s, user, job_id)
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
    with db.read() as s:
        _check_owned(s, user, job_id)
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
        with db.read() as s:
            rows = events_after(s, job_id, after, 500)
            status = s.execute(select(Job.status).where(Job.id == job_id)).scalar_one()
            return [(e.seq, e.kind, e.payload) for e in rows], status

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
def get_best_route(job_id: str, user: CurrentUser, s: ReadSessionDep):
    """The evaluated individual with the lowest Err so far and its OMC table (target, value,
    error term [%]); ``individual`` is null before the first result (and for studies)."""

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

    with db.read() as s:  # read, then simulate outside the transaction (SQLite lock)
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
def get_result_route(job_id: str, user: CurrentUser, s: ReadSessionDep):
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
    s: ReadSessionDep,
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
