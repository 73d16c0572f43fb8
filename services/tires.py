"""Uploaded tires: parse, store, look up (owner-scoped)."""

from __future__ import annotations

import uuid

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.db.models import Tire
from services.spec import parse_tire_text


def create_tire(session: Session, owner_id: int, name: str, text: str) -> Tire:
    """Parse and store a ``.tir`` text; SpecError naming the line if it does not parse."""
    parsed = parse_tire_text("tir", text)
    tire = Tire(
        id=str(uuid.uuid4()), owner_id=owner_id, name=name[:200] or "tire",
        mf_version=parsed["version"], raw_text=text, parameters=parsed["parameters"],
    )  # fmt: skip
    session.add(tire)
    session.flush()
    return tire


def get_tire(session: Session, owner_id: int, tire_id: str) -> Tire | None:
    tire = session.get(Tire, tire_id) if len(tire_id) <= 36 else None
    return tire if tire is not None and tire.owner_id == owner_id else None


def list_tires(session: Session, owner_id: int) -> list[Tire]:
    return list(
        session.scalars(select(Tire).where(Tire.owner_id == owner_id).order_by(Tire.created_at))
    )


def tire_lookup(session: Session, owner_id: int):
    """A :data:`services.spec.TireLookup` over the owner's tires."""

    def lookup(tire_id: str) -> dict | None:
        t = get_tire(session, owner_id, tire_id)
        if t is None:
            return None
        return {"parameters": t.parameters, "version": t.mf_version, "tir": t.raw_text,
                "name": t.name}  # fmt: skip

    return lookup
