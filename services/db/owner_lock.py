"""The per-user lock that serialises a user's quota checks and inserts (jobs, tires)."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.db.models import User


def lock_owner(session: Session, owner_id: int) -> None:
    """``SELECT … FOR UPDATE`` on the user's row: the user's quota checks and inserts in
    concurrent transactions run one after the other (a no-op lock on SQLite)."""
    session.execute(select(User.id).where(User.id == owner_id).with_for_update()).one()
