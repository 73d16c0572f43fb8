"""The FastAPI application: routers, error handlers, body limit, embedded coordinator.

``create_app()`` builds the app from :class:`services.config.Settings`; with
``run_coordinator`` (the ``tireopt serve`` default) the lifespan also runs the coordinator
loop in a background thread with the configured executor, so one process serves the API and
runs the jobs on the embedded default (SQLite + local process pool).
"""

from __future__ import annotations

import gc
import logging
import re
import threading
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.routing import APIRoute
from sqlalchemy import exc as sa_exc
from starlette.exceptions import HTTPException as StarletteHTTPException

from api.limits import BodySizeLimit, ServerTiming
from api.routes import catalog, health, jobs, metrics, reports, simulations, tires, ui
from services.config import Settings, get_settings
from services.coordinator import Coordinator
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.executors import make_executor
from services.simulation_pool import SimulationPool
from services.spec import SpecError

log = logging.getLogger("tireopt.api")


def _operation_id(route: APIRoute) -> str:
    """Stable operationIds: the route function's name without the ``_route`` suffix."""
    return route.name.removesuffix("_route")


def _validation_body(errors: list[dict]) -> dict:
    """FastAPI's 422 shape, with the location made precise.

    A check across fields (a pydantic model validator) has only its model's location; its
    message starts with the field it concerns (``"optimizer.settings.pop0: …"``,
    ``"vehicle.mass: …"``), which is appended to the location (a first segment equal to the
    location's last is not repeated).
    """
    out = []
    for e in errors:
        loc = [str(x) for x in e.get("loc", ())]
        msg = str(e.get("msg", "invalid")).removeprefix("Value error, ")
        m = _FIELD_PREFIX.match(msg)
        if m:
            path = [s for s in re.split(r"[.\[\]]+", m.group(1)) if s]
            if loc and path and loc[-1] == path[0]:
                path = path[1:]
            loc = [*loc, *path]
        out.append({"loc": loc, "msg": msg, "type": str(e.get("type", "value_error"))})
    return {"detail": out}


#: A message that starts with the dotted field it concerns, e.g. ``design_variables[0].cv: ``.
_FIELD_PREFIX = re.compile(r"^([A-Za-z_]\w*(?:\[\d+\])?(?:\.[A-Za-z_]\w*(?:\[\d+\])?)*): ")


def create_app(settings: Settings | None = None, *, run_coordinator: bool | None = None) -> FastAPI:
    """The application for ``settings`` (default: from the environment)."""
    settings = settings or get_settings()
    run = settings.run_coordinator if run_coordinator is None else run_coordinator

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        ensure_schema(settings.database_url)
        app.state.db = Database(settings.database_url)
        app.state.settings = settings
        app.state.simulations = SimulationPool(
            settings.simulation_workers, settings.simulation_timeout_s
        )
        coordinator = thread = None
        if run:
            executor = make_executor(settings.executor, settings.workers)
            coordinator = Coordinator(app.state.db, executor, settings)
            thread = threading.Thread(target=coordinator.run_forever, name="coordinator",
                                      daemon=True)  # fmt: skip
            thread.start()
        # Everything imported and built so far (numba, SciPy, the ORM, the app) lives as long
        # as the process: keep it out of the garbage collector's full passes (fewer objects
        # to traverse while every thread waits)
        gc.collect()
        gc.freeze()
        try:
            yield
        finally:
            if coordinator is not None:
                coordinator.stop()
                thread.join(timeout=10)
                coordinator.executor.close()
            app.state.simulations.close()
            app.state.db.dispose()

    app = FastAPI(
        title="tireopt",
        version="0.1.0",
        description=(
            "Virtual tire design: submit target objective maneuver criteria (OMC) and CV "
            "bounds; a GA finds tire characteristic values whose simulated driving behaviour "
            "hits them. Units SI; tire axes ISO-W, vehicle ISO 8855. Every endpoint but "
            "/healthz and /readyz needs `Authorization: Bearer <api key>`. The web dashboard "
            "at /ui is built on these endpoints only."
        ),
        lifespan=lifespan,
        generate_unique_id_function=_operation_id,
    )
    app.state.settings = settings  # also for requests served without the lifespan
    for module in (jobs, reports, tires, simulations, catalog, health):
        for route in module.router.routes:
            if isinstance(route, APIRoute) and route.summary is None:
                # "Create job" rather than FastAPI's "Create Job Route" (docs, generated client).
                route.summary = _operation_id(route).replace("_", " ").capitalize()
        app.include_router(module.router)
    app.include_router(metrics.router)  # GET /metrics (Prometheus, not in the schema)
    app.include_router(ui.router)  # GET / -> /ui, the dashboard (not in the schema)

    @app.exception_handler(SpecError)
    async def _spec_error(_request: Request, exc: SpecError):
        loc = ["body", *exc.field.split(".")]
        return JSONResponse(
            {"detail": [{"loc": loc, "msg": exc.message, "type": "value_error"}]}, 422
        )

    @app.exception_handler(RequestValidationError)
    async def _validation_error(_request: Request, exc: RequestValidationError):
        return JSONResponse(_validation_body(list(exc.errors())), 422)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        # FastAPI answers 400 "There was an error parsing the body" when the body is not
        # UTF-8 (its JSON decode errors are 422 ``json_invalid``): make both the same 422.
        # A body nested too deeply for the JSON parser (RecursionError) is the same 422.
        cause = exc.__cause__
        msg = None
        if exc.status_code == 400 and isinstance(cause, UnicodeDecodeError):
            msg = f"JSON decode error: body is not UTF-8 ({cause.reason})"
        elif exc.status_code == 400 and isinstance(cause, RecursionError):
            msg = "JSON decode error: the body is nested too deeply"
        if msg is not None:
            return JSONResponse(
                {"detail": [{"loc": ["body"], "msg": msg, "type": "json_invalid"}]}, 422
            )
        return await http_exception_handler(request, exc)

    @app.exception_handler(sa_exc.OperationalError)
    async def _storage_error(_request: Request, exc: sa_exc.OperationalError):
        # a write that could not be made durable (full disk, I/O error, lost or busy
        # server): nothing was acknowledged, the client may retry (issue 21)
        text = str(exc.orig if exc.orig is not None else exc).splitlines()[0][:300]
        full = any(w in text.lower() for w in ("full", "no space", "disk i/o", "quota"))
        status = 507 if full else 503
        log.error("storage error (%d): %s", status, text)
        detail = [
            {
                "loc": ["storage"],
                "msg": f"the database could not store or read this "
                f"request: {text}; nothing was changed, retry later",
                "type": "storage_error",
            }
        ]
        return JSONResponse({"detail": detail}, status, headers={"Retry-After": "5"})

    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.add_middleware(ServerTiming)  # outermost: times everything the app does
    return app
