"""A direct simulation request (``POST /v1/simulations``) validated into the
:class:`~services.simulation_pool.SimulationInput` a simulation process runs: vehicle,
maneuvers, criteria and the server's cap on integration steps, each error naming its field."""

from __future__ import annotations

from collections.abc import Sequence

from services.simulation_pool import SimulationInput
from services.spec import ManeuverRef, SpecError
from sim.maneuvers.catalogue import steps_per_design
from sim.omc import get_omc, omc_names
from sim.vehicle.parameters import vehicle_parameters


def simulation_input(
    tires: list[dict], vehicle: dict | str | None, maneuvers: Sequence[ManeuverRef],
    omc: Sequence[str] | None, max_steps: float,
) -> SimulationInput:  # fmt: skip
    """The inputs of simulating ``tires`` (MF parameter dicts) on ``vehicle`` (``"default"``
    or inline fields) through ``maneuvers``, extracting ``omc`` (default: every criterion
    of the maneuvers); :class:`~services.spec.SpecError` naming the field (422) for a bad
    vehicle field, a maneuver listed twice, an unknown criterion or one whose maneuver is
    not listed, or more than ``max_steps`` tires × integration steps."""
    try:
        car = vehicle_parameters(vehicle)
    except ValueError as exc:  # "vehicle.<field>: …"
        field, _, msg = str(exc).partition(": ")
        raise SpecError(field, msg) from None
    names = [m.name for m in maneuvers]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SpecError("maneuvers", f"listed more than once: {', '.join(dup)}")
    try:  # an unknown name is UnknownOMCError (a ValueError): 422, not 500
        wanted = [get_omc(n).name for n in omc] if omc else omc_names(names)
    except ValueError as exc:
        raise SpecError("omc", str(exc)) from None
    for n in wanted:
        if get_omc(n).maneuver not in names:
            raise SpecError("omc", f"'{n}' needs maneuver '{get_omc(n).maneuver}' in 'maneuvers'")
    steps = len(tires) * steps_per_design([m.validated() for m in maneuvers])
    if steps > max_steps:
        raise SpecError(
            "maneuvers", f"tires × integration steps = {steps:.4g} exceeds the server's cap of "
            f"{max_steps:.4g} (steps = simulated time / dt_s)",
        )  # fmt: skip
    return SimulationInput(
        tires=tires,
        vehicle=None if vehicle in (None, "default") else car.model_dump(mode="json"),
        maneuvers=[(m.name, dict(m.settings)) for m in maneuvers],
        omc=wanted,
    )
