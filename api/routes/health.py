"""``/healthz`` (process alive) and ``/readyz`` (database reachable, schema current)."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from sqlalchemy import text

from api.deps import DatabaseDep

router = APIRouter(tags=["health"])


@router.get("/healthz")
def healthz_route() -> dict:
    """Liveness: the process answers (no authentication)."""
    return {"status": "ok"}


@router.get("/readyz", responses={503: {"description": "Database not ready"}})
def readyz_route(db: DatabaseDep):
    """Readiness: the database answers and is migrated (no authentication)."""
    try:
        with db.transaction() as s:
            s.execute(text("SELECT 1 FROM jobs LIMIT 1"))
    except Exception as exc:
        return JSONResponse({"status": "unavailable", "detail": type(exc).__name__}, 503)
    return {"status": "ready"}
