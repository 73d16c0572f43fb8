"""Compensating a vehicle change with the tire: the method's second application.

Given a baseline vehicle with its tire and a modified vehicle (more mass on the rear axle, a
longer wheelbase …), find tire CVs that give the *modified* vehicle the *baseline* vehicle's
objective maneuver criteria (OMC):

1. targets = the OMC of the baseline vehicle on the tire (:data:`COMPENSATION_MANEUVERS`,
   every criterion the baseline has, weights ``1/n_g`` per maneuver as in
   :mod:`analysis.validation.case`);
2. the job runs on the modified vehicle with the tire as base tire; the design CVs
   :data:`COMPENSATION_CVS` vary *per axle* (a front and a rear tire, :mod:`sim.axle_designs`)
   in a box around the tire's own values (± :data:`BOX_FRACTION` of the catalogue's default
   bound width, inside the physical range): a tire *change*, not a new tire. Per axle,
   because a change that moves the axle loads moves the balance of the two axles: a tire on
   all four wheels can answer it only through its load dependence (about 45 % of the error
   undone, against about 80 % per axle; ADR 0015);
3. success is measured as the reduction of the modified vehicle's error against the
   baseline: ``1 − Err(found tire) / Err(unchanged tire)`` (both with the job's ranges and
   weights).
"""

from __future__ import annotations

import numpy as np

import sim
from analysis.validation.case import reference_criteria
from ga.base import Objective
from sim.tire.cv_catalogue import default_bounds, get_cv
from sim.tire.cv_translate import mf_to_cv
from sim.tire.tir_io import parse_tir
from sim.vehicle.parameters import vehicle_parameters

#: Steady state (ramp steer), transient (step steer) and the single sine.
COMPENSATION_MANEUVERS: tuple[str, ...] = ("ramp_steer", "step_steer", "single_sine")

#: The lateral CVs that shape handling; braking and offsets are left as they are.
COMPENSATION_CVS: tuple[str, ...] = (
    "ky_nom", "ky_load_ratio", "mu_y_nom", "alpha_peak_norm", "sigma_y_nom",
    "camber_stiffness_nom",
)  # fmt: skip

#: Each axle gets its own tire (ADR 0015).
COMPENSATION_AXLES: tuple[str, ...] = ("front", "rear")

#: Half-width of the design box around the tire's own CV, as a fraction of the default width.
BOX_FRACTION = 0.4

#: CMA-ES from the box centre (the unchanged tire), not ``auto``: measured on the issue-7
#: example (ADR 0019), CMA-ES reaches Err 3.01 % (error cut 80.6 %) in 3,200 simulations,
#: ``auto`` stalls at 3.18 % (79.3 %) with 1,620 or 3,220 (a local minimum of least
#: squares: the target is unreachable), and ``auto`` with 150 CMA-ES generations first 3.57 %.
COMPENSATION_OPTIMIZER: dict = {
    "strategy": "cmaes",
    "settings": {"popsize": 16, "max_generations": 200, "derivative_tol": 0.0,
                 "target_error": 0.5},
}  # fmt: skip


def design_box(
    tire_text: str, names: tuple[str, ...], axles: tuple[str, ...] = ("both",)
) -> list[dict]:
    """``design_variables`` around the tire's CVs: ``[{cv, lb, ub, axle}]`` (catalogue SI
    units), the same box for each of ``axles`` ("both", or "front" and "rear")."""
    tire = parse_tir(tire_text).to_batch()
    own = mf_to_cv(tire, list(names))[0]
    lo, hi = default_bounds(names, tire.values)
    out = []
    for n, v, a, b in zip(names, own, lo, hi, strict=True):
        cv = get_cv(n)
        half = BOX_FRACTION * (b - a)
        centre = float(v) if np.isfinite(v) else 0.5 * (a + b)
        lb = max(centre - half, cv.physical_lb)
        ub = min(centre + half, cv.physical_ub)
        out.append({"cv": n, "lb": lb, "ub": ub})
    return [{**d, "axle": a} for a in axles for d in out]


def compensation_spec(
    tire_text: str,
    baseline: dict | str,
    modified: dict,
    *,
    seed: int = 0,
    name: str | None = None,
) -> tuple[dict, dict]:
    """The job spec for the modified vehicle, and ``{'names', 'values', 'weights', 'dropped'}``
    of the baseline's criteria (the targets)."""

    base_car = vehicle_parameters(baseline)
    crit = reference_criteria(parse_tir(tire_text).to_batch(), base_car, COMPENSATION_MANEUVERS)
    spec = {
        "name": name or "compensation of a vehicle change",
        "base_tire": {"tir": tire_text},
        "vehicle": modified,
        "maneuvers": [{"name": m} for m in COMPENSATION_MANEUVERS],
        "targets": [{"omc": n, "value": v, "weight": crit.weights[n]}
                    for n, v in zip(crit.names, crit.values, strict=True)],
        "design_variables": design_box(tire_text, COMPENSATION_CVS, COMPENSATION_AXLES),
        "optimizer": {"strategy": COMPENSATION_OPTIMIZER["strategy"],
                      "settings": dict(COMPENSATION_OPTIMIZER["settings"])},
        "seed": seed,
    }  # fmt: skip
    info = {"names": crit.names, "values": crit.values, "weights": crit.weights,
            "dropped": crit.dropped}  # fmt: skip
    return spec, info


def unchanged_error(tire_text: str, modified: dict, omc_table: list[dict]) -> tuple[float, dict]:
    """Err [%] of the unchanged tire on the modified vehicle against the baseline targets,
    with the job's ranges and weights (from the result's ``omc_table``), and its OMC."""

    names = [r["omc"] for r in omc_table]
    ev = sim.evaluate(parse_tir(tire_text).to_batch(), vehicle=vehicle_parameters(modified),
                      maneuvers=list(COMPENSATION_MANEUVERS), omc=names)  # fmt: skip
    col = {k: [r[k] for r in omc_table] for k in ("target", "weight", "range")}
    err = float(Objective.create(col["target"], col["weight"], col["range"]).error(ev.omc)[0])
    return err, dict(zip(names, (float(v) for v in ev.omc[0]), strict=True))
