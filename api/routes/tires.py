"""``/v1/tires``: upload a ``.tir``, list, read, its characteristic values and its curves."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException

from api.deps import CurrentUser, DatabaseDep, ReadSessionDep, SessionDep, SettingsDep
from api.responses import TOO_LARGE, TOO_MANY_TIRES, UNAUTHORIZED, not_found
from api.schemas import CVValue, TireCurvesOut, TireOut, TireSummary, TireUpload
from services.tires import (
    TireQuotaError,
    create_tire,
    get_tire,
    list_tires,
    tire_curves_of,
    tire_cvs,
    tire_warnings,
)

router = APIRouter(prefix="/v1/tires", tags=["tires"], responses=UNAUTHORIZED)

NOT_FOUND = not_found("tire")


@router.post(
    "", status_code=201, response_model=TireOut,
    responses={**TOO_LARGE, **TOO_MANY_TIRES},
)  # fmt: skip
def upload_tire_route(body: TireUpload, user: CurrentUser, s: SessionDep, settings: SettingsDep):
    """Store a ``.tir`` file (parsed: a bad file is 422 naming the line; at most
    ``TIREOPT_MAX_TIRES_PER_USER`` tires per user, 429 beyond)."""
    try:
        tire = create_tire(s, user.id, body.name, body.tir, settings.max_tires_per_user)
    except TireQuotaError as exc:
        raise HTTPException(429, str(exc)) from None
    return _tire_out(tire)


def _tire_out(tire) -> TireOut:
    """The stored tire with the warnings of reading its text."""
    out = TireOut.model_validate(tire, from_attributes=True)
    return out.model_copy(update={"warnings": tire_warnings(tire)})


@router.get("", response_model=list[TireSummary])
def list_tires_route(user: CurrentUser, s: ReadSessionDep):
    """Your tires, oldest first."""
    return [TireSummary.model_validate(t, from_attributes=True) for t in list_tires(s, user.id)]


def _owned(s, user, tire_id: str):
    tire = get_tire(s, user.id, tire_id)
    if tire is None:
        raise HTTPException(404, f"tire '{tire_id}' not found")
    return tire


@router.get("/{tire_id}", response_model=TireOut, responses=NOT_FOUND)
def get_tire_route(tire_id: str, user: CurrentUser, s: ReadSessionDep):
    """One tire with its MF parameters (SI) and the warnings of reading it."""
    return _tire_out(_owned(s, user, tire_id))


@router.get("/{tire_id}/cvs", response_model=list[CVValue], responses=NOT_FOUND)
def get_tire_cvs_route(tire_id: str, user: CurrentUser, s: ReadSessionDep):
    """The tire's characteristic values (catalogue SI units; null where undefined)."""
    return [CVValue(**v) for v in tire_cvs(_owned(s, user, tire_id))]


@router.get("/{tire_id}/curves", response_model=TireCurvesOut, responses=NOT_FOUND)
def get_tire_curves_route(tire_id: str, user: CurrentUser, db: DatabaseDep):
    """Pure-slip F_y(α), F_x(κ), M_z(α) at F_z0 and 0.5 F_z0 (γ = 0, ISO-W, SI units)."""
    with db.read() as s:
        params = dict(_owned(s, user, tire_id).parameters)
    return TireCurvesOut.model_validate(tire_curves_of(params))
