"""``POST /v1/simulations``: a few tires on one vehicle through maneuvers → OMC (synchronous).

The request is validated here (tires, vehicle, maneuvers, OMC, and its cost: tires ×
integration steps ≤ ``max_simulation_steps``), then simulated in a process of the app's
:class:`services.simulation_pool.SimulationPool` (off the event loop and out of the API
process, stopped at ``simulation_timeout_s``: 504). A user may have
``max_concurrent_simulations_per_user`` simulations running (429 beyond).
"""

from __future__ import annotations

import asyncio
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
from services.simulations import simulation_input
from services.spec import parse_tire_text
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
    return simulation_input(params, body.vehicle, body.maneuvers, body.omc,
                            settings.max_simulation_steps)  # fmt: skip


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

    inp = await asyncio.to_thread(_inputs, body, user, db, settings)
    with _slot(user.id, settings.max_concurrent_simulations_per_user):
        try:
            out = await request.app.state.simulations.run(inp)
        except SimulationTimeoutError as exc:
            raise HTTPException(504, str(exc)) from None
        except (SimulationBusyError, SimulationFailedError) as exc:
            raise HTTPException(503, str(exc)) from None
    return SimulationOut(**out)
