"""``sim.evaluate``: the one function the optimizer's workers call.

designs (CV vectors or MF parameter batches) → MF tires on the vehicle → the
maneuvers → the objective maneuver criteria (OMC), all ``B`` individuals at
once. Units: OMC values in SI (see :mod:`sim.omc`); a missing criterion is NaN
with a reason.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from sim.axle_designs import TireSet, design_tires, take, tire_count
from sim.maneuvers.catalogue import DEFAULT_MANEUVERS
from sim.maneuvers.runner import STATUS_NOT_CALIBRATED, ManeuverSpec, resolve, run_maneuvers
from sim.omc import extract, get_omc, omc_names
from sim.tire.parameters import MFParameterBatch
from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters

#: Individual status codes of :class:`Evaluation`.
STATUS_OK, STATUS_INFEASIBLE, STATUS_FAILED, STATUS_INCOMPLETE = 0, 1, 2, 3
STATUS_LABELS = {STATUS_OK: "ok", STATUS_INFEASIBLE: "infeasible", STATUS_FAILED: "failed",
                 STATUS_INCOMPLETE: "incomplete"}  # fmt: skip


@dataclass(frozen=True)
class Evaluation:
    """OMC of ``B`` individuals; unpacks as ``omc, status = evaluate(...)``.

    Attributes
    ----------
    omc:
        ``(B, k)`` values in SI units, NaN where missing.
    status:
        ``(B,)`` :data:`STATUS_OK` (every OMC present), :data:`STATUS_INFEASIBLE`
        (CVs not realisable; not simulated), :data:`STATUS_FAILED` (a maneuver
        diverged: spin-out, NaN, stall, lock-up) or :data:`STATUS_INCOMPLETE` (some
        criteria could not be measured, or a maneuver could not be run because its
        amplitude target was out of reach).
    reasons:
        ``B`` strings, ``''`` for OK.
    missing:
        ``(B, k)`` reason strings, ``''`` where the value is present.
    names:
        The OMC names (columns).
    maneuvers:
        The maneuver names that were run.
    """

    omc: np.ndarray
    status: np.ndarray
    reasons: list[str]
    missing: np.ndarray
    names: tuple[str, ...]
    maneuvers: tuple[str, ...]

    def __iter__(self) -> Iterator[np.ndarray]:
        yield self.omc
        yield self.status

    def row(self, b: int) -> dict[str, float | None]:
        """Individual ``b`` as ``{name: value or None}``."""
        values = self.omc[b]
        return {
            n: (None if np.isnan(v) else float(v)) for n, v in zip(self.names, values, strict=True)
        }


def _tires(designs, base_tire, cv_names) -> tuple[TireSet, np.ndarray, list[str]]:
    if isinstance(designs, MFParameterBatch):
        return designs, np.ones(designs.size, dtype=bool), [""] * designs.size
    if base_tire is None:
        raise ValueError("base_tire: required when designs are CV vectors")
    return design_tires(designs, base_tire, cv_names)


def evaluate(
    designs: np.ndarray | MFParameterBatch,
    base_tire: MFParameterBatch | None = None,
    vehicle: VehicleParameters = DEFAULT_VEHICLE,
    maneuvers: Sequence[ManeuverSpec] | None = None,
    omc: Sequence[str] | None = None,
    *,
    cv_names: Sequence[str] | None = None,
    dt_scale: float = 1.0,
) -> Evaluation:
    """Simulate ``B`` designs through the maneuvers and extract their OMC.

    Parameters
    ----------
    designs:
        ``(B, n_cv)`` CV vectors (catalogue SI units, columns ``cv_names``;
        translated on top of ``base_tire`` by :func:`sim.tire.cv_translate.cv_to_mf`),
        or an :class:`MFParameterBatch` of ``B`` tires used as they are.
    base_tire:
        Base tire (batch of 1) for CV designs.
    vehicle:
        Vehicle parameters (every individual gets its own copy of this car).
    maneuvers:
        Names, ``(name, settings)`` pairs or settings objects; default: the
        maneuvers the requested OMC need, or :data:`DEFAULT_MANEUVERS`.
    omc:
        OMC names; default every OMC of the maneuvers.
    cv_names:
        Column labels of CV designs (default: every CV of the base's version): CV names,
        or ``"<cv>@front"`` / ``"<cv>@rear"`` for a per-axle design (a front and a rear
        tire per vehicle, :mod:`sim.axle_designs`).
    dt_scale:
        Factor on every maneuver's integration step (1: the converged defaults).

    Raises
    ------
    ValueError
        Unknown maneuver or OMC names (the message lists the known ones), an
        OMC whose maneuver is not in the set, or invalid settings.
    """
    if omc is not None:
        omc = [get_omc(n).name for n in omc]
    if maneuvers is None:
        if omc is None:
            maneuvers = list(DEFAULT_MANEUVERS)
        else:
            maneuvers = list(dict.fromkeys(get_omc(n).maneuver for n in omc))
    specs = resolve(maneuvers)
    run_names = tuple(m.name for m in specs)
    names = tuple(omc) if omc is not None else tuple(omc_names(run_names))
    for n in names:
        if get_omc(n).maneuver not in run_names:
            raise ValueError(
                f"omc '{n}' needs maneuver '{get_omc(n).maneuver}', which is not in the set "
                f"({', '.join(run_names)})"
            )
    tires, feasible, why = _tires(designs, base_tire, cv_names)
    b = tire_count(tires)
    values = np.full((b, len(names)), np.nan)
    missing = np.full((b, len(names)), "", dtype=object)
    status = np.where(feasible, STATUS_OK, STATUS_INFEASIBLE)
    reasons = [w if not f else "" for f, w in zip(feasible, why, strict=True)]
    missing[~feasible, :] = "infeasible CVs"
    idx = np.flatnonzero(feasible)
    if idx.size:
        runs = run_maneuvers(take(tires, idx), vehicle, specs, dt_scale=dt_scale, signals="omc")
        failed = np.zeros(b, dtype=bool)
        for name, run in runs.items():  # loops over maneuvers; arrays over individuals
            cols = [j for j, n in enumerate(names) if get_omc(n).maneuver == name]
            diverged = (run.status != 0) & (run.status != STATUS_NOT_CALIBRATED)
            first = idx[diverged & ~failed[idx]]
            failed[first] = True
            status[first] = STATUS_FAILED
            for i in first:  # reason strings of the failed ones only
                reasons[i] = f"{name}: {run.reasons[int(np.searchsorted(idx, i))]}"
            if not cols:
                continue
            res = extract(run, [names[j] for j in cols])
            values[np.ix_(idx, cols)] = res.values
            missing[np.ix_(idx, cols)] = res.reasons
        gaps = feasible & ~failed & np.isnan(values).any(axis=1)
        status[gaps] = STATUS_INCOMPLETE
        first_gap = np.argmax(np.isnan(values), axis=1)
        for i in np.flatnonzero(gaps):
            reasons[i] = f"{names[first_gap[i]]}: {missing[i, first_gap[i]]}"
    return Evaluation(values, status, reasons, missing, names, run_names)
