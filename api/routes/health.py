"""``/healthz`` (process alive) and ``/readyz`` (database reachable, schema current)."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from sqlalchemy import text

from api.deps import DatabaseDep
from api.schemas import HealthStatus

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=HealthStatus)
def healthz_route() -> HealthStatus:
    """Liveness: the process answers (no authentication)."""
    return HealthStatus(status="ok")


@router.get(
    "/readyz",
    response_model=HealthStatus,
    responses={503: {"model": HealthStatus, "description": "Database not ready"}},
)
def readyz_route(db: DatabaseDep):
    """Readiness: the database answers and is migrated (no authentication)."""
    try:
        with db.read() as s:
            s.execute(text("SELECT 1 FROM jobs LIMIT 1"))
    except Exception as exc:
        body = HealthStatus(status="unavailable", detail=type(exc).__name__)
        return JSONResponse(body.model_dump(exclude_none=True), 503)
    return HealthStatus(status="ready")
