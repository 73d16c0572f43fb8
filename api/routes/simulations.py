"""``POST /v1/simulations``: a few tires on one vehicle through maneuvers → OMC (synchronous).

The request is validated here (tires, vehicle, maneuvers, OMC, and its cost: tires ×
integration steps ≤ ``max_simulation_steps``), then simulated in a process of the app's
:class:`services.simulation_pool.SimulationPool` (off the event loop and out of the API
process, stopped at ``simulation_timeout_s``: 504). A user may have
``max_concurrent_simulations_per_user`` simulations running (429 beyond).
"""

from __future__ import annotations

import threading
from collections import Counter
from contextlib import contextmanager

from fastapi import APIRouter, HTTPException, Request

from api.deps import CurrentUser, DatabaseDep, SettingsDep
from api.responses import SIMULATION_LIMITS, TOO_LARGE, UNAUTHORIZED, not_found
from api.schemas import SimulationOut, SimulationRequest
from services.simulation_pool import (
    SimulationBusyError,
    SimulationFailedError,
    SimulationInput,
    SimulationTimeoutError,
)
from services.spec import SpecError, parse_tire_text, vehicle_parameters
from services.tires import get_tire

router = APIRouter(prefix="/v1/simulations", tags=["simulations"], responses=UNAUTHORIZED)

_RUNNING: Counter[int] = Counter()  #: simulations running per user id (this process)
_RUNNING_LOCK = threading.Lock()


@contextmanager
def _slot(user_id: int, limit: int):
    """One of the user's ``limit`` concurrent simulations, or 429."""
    with _RUNNING_LOCK:
        if _RUNNING[user_id] >= limit:
            raise HTTPException(429, f"you already have {_RUNNING[user_id]} simulations "
                                     f"running (limit {limit})")  # fmt: skip
        _RUNNING[user_id] += 1
    try:
        yield
    finally:
        with _RUNNING_LOCK:
            _RUNNING[user_id] -= 1


def _inputs(body: SimulationRequest, user, db, settings) -> SimulationInput:
    """The validated simulation inputs; 404/413/422 naming the field."""
    from sim.maneuvers.catalogue import steps_per_design
    from sim.omc import get_omc, omc_names

    if len(body.tires) > settings.max_simulation_tires:
        raise HTTPException(
            413, f"tires: at most {settings.max_simulation_tires} tires per simulation"
        )
    params = []
    with db.read() as s:
        for i, ref in enumerate(body.tires):
            if ref.tire_id is not None:
                t = get_tire(s, user.id, ref.tire_id)
                if t is None:
                    raise HTTPException(404, f"tires[{i}].tire_id: unknown tire '{ref.tire_id}'")
                params.append(dict(t.parameters))
            else:
                params.append(parse_tire_text(f"tires[{i}].tir", ref.tir)["parameters"])
    try:
        vehicle = vehicle_parameters(body.vehicle)
    except ValueError as exc:  # "vehicle.<field>: …"
        field, _, msg = str(exc).partition(": ")
        raise SpecError(field, msg) from None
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
    steps = len(params) * steps_per_design([m.validated() for m in body.maneuvers])
    if steps > settings.max_simulation_steps:
        raise SpecError(
            "maneuvers", f"tires × integration steps = {steps:.4g} exceeds the server's cap of "
            f"{settings.max_simulation_steps:.4g} (steps = simulated time / dt_s)",
        )  # fmt: skip
    return SimulationInput(
        tires=params,
        vehicle=None if body.vehicle in (None, "default") else vehicle.model_dump(mode="json"),
        maneuvers=[(m.name, dict(m.settings)) for m in body.maneuvers],
        omc=omc,
    )


@router.post(
    "",
    response_model=SimulationOut,
    responses={
        **not_found("tire"),
        413: {**TOO_LARGE[413], "description": "Body too large or too many tires"},
        **SIMULATION_LIMITS,
    },
)
async def simulate_route(
    body: SimulationRequest, user: CurrentUser, db: DatabaseDep, settings: SettingsDep,
    request: Request,
):  # fmt: skip
    """Simulate up to ``TIREOPT_MAX_SIMULATION_TIRES`` tires and return their OMC (SI)."""
    import asyncio

    inp = await asyncio.to_thread(_inputs, body, user, db, settings)
    with _slot(user.id, settings.max_concurrent_simulations_per_user):
        try:
            out = await request.app.state.simulations.run(inp)
        except SimulationTimeoutError as exc:
            raise HTTPException(504, str(exc)) from None
        except (SimulationBusyError, SimulationFailedError) as exc:
            raise HTTPException(503, str(exc)) from None
    return SimulationOut(**out)
