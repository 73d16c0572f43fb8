"""Dependencies: the database session and the current user (``Authorization: Bearer <key>``)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session

from services.config import Settings
from services.db.engine import Database
from services.db.models import User
from services.security import user_for_key

_bearer = HTTPBearer(auto_error=False, description="API key from `tireopt keys create`")


def get_database(request: Request) -> Database:
    return request.app.state.db


def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


def get_session(db: Annotated[Database, Depends(get_database)]) -> Iterator[Session]:
    """One transaction per request, committed when the handler returns without error.

    Used with ``scope="function"`` (:data:`SessionDep`): the commit runs when the route
    function returns, *before* the response is sent, so a 2xx is sent only after the write is
    durable; a commit that fails (a full disk, a lost connection) becomes the error response
    (503/507, ``api.main``) instead of a 201 for a row that was never stored (issue 21).
    """
    with db.transaction() as session:
        yield session


def get_read_session(db: Annotated[Database, Depends(get_database)]) -> Iterator[Session]:
    """A read-only transaction per request (:meth:`services.db.engine.Database.read`: on
    SQLite no write lock, so a poll never waits for a writing coordinator)."""
    with db.read() as session:
        yield session


def get_current_user(
    db: Annotated[Database, Depends(get_database)],
    creds: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> User:
    if creds is None or creds.scheme.lower() != "bearer":
        raise HTTPException(
            401, "missing API key: send 'Authorization: Bearer <key>'",
            headers={"WWW-Authenticate": "Bearer"},
        )  # fmt: skip
    with db.read() as s:
        user = user_for_key(s, creds.credentials)
    if user is None:
        raise HTTPException(401, "invalid API key", headers={"WWW-Authenticate": "Bearer"})
    return user


SessionDep = Annotated[Session, Depends(get_session, scope="function")]
ReadSessionDep = Annotated[Session, Depends(get_read_session, scope="function")]
DatabaseDep = Annotated[Database, Depends(get_database)]
SettingsDep = Annotated[Settings, Depends(get_settings_dep)]
CurrentUser = Annotated[User, Depends(get_current_user)]
