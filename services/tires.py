"""Uploaded tires: parse, store, look up (owner-scoped)."""

from __future__ import annotations

import math
import uuid

import numpy as np
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from services.db.models import Tire
from services.db.owner_lock import lock_owner
from services.live import tire_curves
from services.spec import parse_tire_text
from sim.tire.cv_catalogue import cv_names, get_cv
from sim.tire.cv_translate import mf_to_cv
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import parse_tir


class TireQuotaError(Exception):
    """The user already stores the maximum number of tires (HTTP 429)."""


def create_tire(
    session: Session, owner_id: int, name: str, text: str, max_tires: int | None = None
) -> Tire:
    """Parse and store a ``.tir`` text; SpecError naming the line if it does not parse,
    :class:`TireQuotaError` if the owner already stores ``max_tires`` (checked after locking
    the owner's row, so concurrent uploads cannot both pass)."""

    parsed = parse_tire_text("tir", text)
    if max_tires is not None:
        lock_owner(session, owner_id)
        stored = session.scalar(
            select(func.count()).select_from(Tire).where(Tire.owner_id == owner_id)
        )
        if stored >= max_tires:
            raise TireQuotaError(f"you already store {stored} tires (limit {max_tires})")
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


def tire_warnings(tire: Tire) -> list[str]:
    """The warnings of reading the stored text (:mod:`sim.tire.tir_dialect`: a file without
    ``FITTYP`` read by the rule its format line names, …)."""
    return parse_tir(tire.raw_text).warnings


def tire_cvs(tire: Tire) -> list[dict]:
    """The tire's characteristic values ``{name, value, unit}`` (catalogue SI units; value
    ``None`` where the CV is undefined for this tire)."""
    batch = MFParameterBatch.from_dict(tire.parameters)
    names = cv_names(batch.version)
    values = np.asarray(mf_to_cv(batch, names))[0]
    return [{"name": n, "value": float(v) if math.isfinite(v) else None, "unit": get_cv(n).unit}
            for n, v in zip(names, values, strict=True)]  # fmt: skip


def tire_curves_of(parameters: dict) -> dict:
    """Pure-slip curves of stored MF parameters (:func:`services.live.tire_curves`)."""
    return tire_curves(MFParameterBatch.from_dict(parameters))
