"""``POST /v1/simulations``: a few tires on one vehicle through maneuvers → OMC (synchronous)."""

from __future__ import annotations

import math

from fastapi import APIRouter, HTTPException

from api.deps import CurrentUser, SessionDep, SettingsDep
from api.responses import TOO_LARGE, UNAUTHORIZED, not_found
from api.schemas import SimulationOut, SimulationRequest
from services.spec import SpecError, parse_tire_text, vehicle_parameters
from services.tires import get_tire

router = APIRouter(prefix="/v1/simulations", tags=["simulations"], responses=UNAUTHORIZED)


@router.post(
    "",
    response_model=SimulationOut,
    responses={
        **not_found("tire"),
        413: {**TOO_LARGE[413], "description": "Body too large or too many tires"},
    },
)
def simulate_route(
    body: SimulationRequest, user: CurrentUser, s: SessionDep, settings: SettingsDep
):
    """Simulate up to ``TIREOPT_MAX_SIMULATION_TIRES`` tires and return their OMC (SI)."""
    from sim.evaluation import STATUS_LABELS, evaluate
    from sim.maneuvers.runner import resolve
    from sim.omc import get_omc, omc_names
    from sim.tire.parameters import MFParameterBatch

    if len(body.tires) > settings.max_simulation_tires:
        raise HTTPException(
            413, f"tires: at most {settings.max_simulation_tires} tires per simulation"
        )
    params = []
    for i, ref in enumerate(body.tires):
        if ref.tire_id is not None:
            t = get_tire(s, user.id, ref.tire_id)
            if t is None:
                raise HTTPException(404, f"tires[{i}].tire_id: unknown tire '{ref.tire_id}'")
            params.append(t.parameters)
        else:
            params.append(parse_tire_text(f"tires[{i}].tir", ref.tir)["parameters"])
    try:
        vehicle = vehicle_parameters(body.vehicle)
        batch = MFParameterBatch.from_dicts(params)
    except ValueError as exc:
        raise SpecError("tires", str(exc)) from None
    names = [m.name for m in body.maneuvers]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SpecError("maneuvers", f"listed more than once: {', '.join(dup)}")
    try:  # an unknown name is UnknownOMCError (a ValueError): 422, not 500
        omc = [get_omc(n).name for n in body.omc] if body.omc else omc_names(names)
    except ValueError as exc:
        raise SpecError("omc", str(exc)) from None
    for n in omc:
        if get_omc(n).maneuver not in names:
            raise SpecError("omc", f"'{n}' needs maneuver '{get_omc(n).maneuver}' in 'maneuvers'")
    ev = evaluate(
        batch, None, vehicle, resolve([(m.name, m.settings) for m in body.maneuvers]), omc
    )
    return SimulationOut(
        omc=list(ev.names),
        values=[[v if math.isfinite(v) else None for v in map(float, row)] for row in ev.omc],
        status=[STATUS_LABELS[int(x)] for x in ev.status],
        reasons=list(ev.reasons),
    )
