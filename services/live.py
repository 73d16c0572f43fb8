"""The live view of a job while it runs: its best individual so far, that individual's OMC
table, and the curves the dashboard overlays (tire curves and the ramp steer).

Everything here is read from what the database holds (the job's context, objective and
individual rows) and is what the public endpoints ``GET /v1/jobs/{id}/best``,
``/v1/jobs/{id}/curves`` and ``GET /v1/tires/{id}/curves`` return.

Units are SI as everywhere in the API (N, N m, rad, m/s²); the slip angle of the tire curves
is also given in degrees (``alpha_deg``), as it is plotted. Sign conventions: tire forces and
slips ISO-W (as the Magic Formula evaluates them), vehicle signals ISO 8855 (a_y, β and δ_H
positive in a left turn).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from sqlalchemy import select
from sqlalchemy.orm import Session

from analysis.tire_curves import pure_curves
from analysis.validation.compare import curve_loads, rising_branch
from services.context import JobContext
from services.db.models import Individual, Job
from services.results import best_axle_parameters, omc_table
from services.states import IndividualStatus
from sim.axle_designs import TireSet
from sim.maneuvers.runner import run_maneuvers
from sim.tire.parameters import MFParameterBatch

#: Slip angles [deg] of the tire curves (pure slip).
CURVE_ALPHA_DEG = np.linspace(-15.0, 15.0, 61)
#: Slip ratios [-] of the F_x(κ) curve (pure slip).
CURVE_KAPPA = np.linspace(-0.3, 0.3, 61)
#: Points of the ramp-steer overlay per tire (the rising branch, resampled in a_y).
RAMP_POINTS = 60


def best_individual(s: Session, job: Job) -> Individual | None:
    """The job's evaluated individual with the lowest Err so far (lowest id on ties)."""
    return s.scalars(
        select(Individual)
        .where(
            Individual.job_id == job.id,
            Individual.status == IndividualStatus.DONE,
            Individual.error.is_not(None),
        )
        .order_by(Individual.error, Individual.id)
        .limit(1)
    ).first()


def live_omc_table(job: Job, ind: Individual | None) -> list[dict]:
    """The OMC table (target, value, error term [%]) of ``ind``; ``[]`` before the objective
    knows its ranges (they are fixed by the first generation) or for a study."""
    objective = job.objective or {}
    if not objective.get("names") or objective.get("ranges") is None or ind is None:
        return []
    return omc_table(objective, ind.omc)


def _finite(values: np.ndarray) -> list[float | None]:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, dtype=float)]


def tire_curves(tire: MFParameterBatch, loads: tuple[float, ...] | None = None) -> dict:
    """Pure-slip F_y(α), F_x(κ), M_z(α) of one tire (γ = 0, ISO-W) at ``loads`` [N], default
    F_z0 and 0.5 F_z0 of the tire (:func:`analysis.validation.compare.curve_loads`).

    Returns ``{loads [N], alpha [rad], alpha_deg [deg], kappa [-], fy [N], fx [N],
    mz [N m]}``; ``fy``/``fx``/``mz`` hold one list per load.
    """

    c = pure_curves(tire, loads or curve_loads(tire), CURVE_ALPHA_DEG, CURVE_KAPPA)
    return {
        "loads": [float(x) for x in c.loads],
        "alpha": _finite(c.alpha),
        "alpha_deg": _finite(CURVE_ALPHA_DEG),
        "kappa": _finite(c.kappa),
        "fy": [_finite(row) for row in c.Fy],
        "fx": [_finite(row) for row in c.Fx],
        "mz": [_finite(row) for row in c.Mz],
    }


def ramp_steer_curves(
    tires: Mapping[str, TireSet], vehicle, settings: Mapping | None = None
) -> dict[str, dict]:
    """β(a_y) and δ_H(a_y) of the ramp steer (rising branch up to a_y,max), ISO 8855.

    Tires of one MF version with the same parameter names run as one batch; a
    ``(front, rear)`` pair (a per-axle design) runs alone. Per tire
    ``{ay [m/s²], beta [rad], delta_h [rad]}`` on :data:`RAMP_POINTS` a_y values; empty lists
    when the run failed before a rising branch of two points.
    """

    groups: dict[tuple, list[str]] = {}
    for label, t in tires.items():
        key = ("pair", label) if isinstance(t, tuple) else (t.version, tuple(sorted(t.values)))
        groups.setdefault(key, []).append(label)
    out: dict[str, dict] = {}
    for labels in groups.values():
        first = tires[labels[0]]
        batch = first if isinstance(first, tuple) else MFParameterBatch.concat(
            [tires[k] for k in labels])  # fmt: skip
        run = run_maneuvers(batch, vehicle, [("ramp_steer", dict(settings or {}))],
                            signals="core")["ramp_steer"]  # fmt: skip
        s = run.signals
        after = run.t >= float(run.meta.get("t_event", 0.0)) - 1e-9
        for b, label in enumerate(labels):
            ay, beta = rising_branch(s["ay"][b], s["beta"][b], after)
            _, dh = rising_branch(s["ay"][b], s["delta_h"][b], after)
            curve: dict[str, list] = {"ay": [], "beta": [], "delta_h": []}
            if ay.size >= 2:
                grid = np.linspace(float(ay[0]), float(ay[-1]), RAMP_POINTS)
                curve.update(ay=_finite(grid), beta=_finite(np.interp(grid, ay, beta)),
                             delta_h=_finite(np.interp(grid, ay, dh)))  # fmt: skip
            out[label] = curve
    return {k: out[k] for k in tires}


def job_tires(context: JobContext | dict,
              best_cvs: Mapping[str, float] | None) -> dict[str, TireSet]:  # fmt: skip
    """``{'base', 'target'?, 'best'?}``: the tires the job page compares (``best`` of a
    per-axle design is its ``(front, rear)`` pair)."""
    ctx = JobContext.of(context)
    tires: dict[str, TireSet] = {"base": ctx.base_tire.batch()}
    if ctx.target_tire is not None:
        tires["target"] = ctx.target_tire.batch()
    if best_cvs is not None:
        genome = [float(best_cvs[n]) for n in ctx.cv_names]
        by_axle = {a: MFParameterBatch.from_dict(p)
                   for a, p in best_axle_parameters(ctx, genome).items()}  # fmt: skip
        tires["best"] = by_axle["both"] if "both" in by_axle else (by_axle["front"],
                                                                    by_axle["rear"])  # fmt: skip
    return tires


def _single_tires(tires: Mapping[str, TireSet]) -> dict[str, MFParameterBatch]:
    """Each tire by label; a pair ``best`` becomes ``best front`` and ``best rear``."""
    out: dict[str, MFParameterBatch] = {}
    for label, t in tires.items():
        if isinstance(t, tuple):
            out[f"{label} front"], out[f"{label} rear"] = t
        else:
            out[label] = t
    return out


def job_curves(context: JobContext | dict, best_cvs: Mapping[str, float] | None) -> dict:
    """Tire curves and ramp-steer overlay of the base, target (if any) and best tire.

    Takes plain data (the job's context and the best individual's CVs), so the caller can
    close its database transaction before these simulations run.
    """

    ctx = JobContext.of(context)
    vehicle = ctx.vehicle_model()
    ramp = ctx.maneuver_settings("ramp_steer") or {}

    tires = job_tires(ctx, best_cvs)
    loads = curve_loads(tires.get("target", tires["base"]))  # the same loads for every tire
    return {
        "tires": {label: tire_curves(t, loads) for label, t in _single_tires(tires).items()},
        "ramp_steer": ramp_steer_curves(tires, vehicle, ramp),
    }
