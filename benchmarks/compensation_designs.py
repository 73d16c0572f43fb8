"""How much of a vehicle change a tire design can undo (a diagnosis script, not a test).

The compensation (issue 7, ADR 0015) optimises tire CVs so that the modified car reaches the
baseline car's OMC. This script runs that search in-process over ``sim.evaluate`` for one
design (one tire on all four wheels, or a front and a rear tire), one box and one optimizer,
and prints the error reduction ``1 − Err(found)/Err(unchanged)`` with the per-criterion
terms. The ranges come from one 64-point Sobol' design of the *one-tire* box, so that
variants are compared on the same scale (the job itself measures its ranges on generation 0).

Results (MF 6.1 sample, +150 kg at the rear, 2026-12-14; ADR 0015's table)::

    --design one  --strategy cmaes --box 0.4 --generations 200    3,200 evaluations  46.7 %
    --design axle --strategy cmaes --box 0.4 --generations 200    3,200 evaluations  83.0 %
    --design axle --strategy cmaes --box 0.4 --generations 400    6,400 evaluations  84.5 %
    --design axle --strategy lsq   --box 0.4 --generations 200      432 evaluations  68.4 %

Run: ``.venv/bin/python benchmarks/compensation_designs.py [--design one|axle]
[--strategy cmaes|lsq] [--box 0.4] [--generations 200] [--cvs a,b,...]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
EXAMPLES = REPO / "examples" / "compensation"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tire", type=Path, default=TIRE)
    ap.add_argument("--baseline", type=Path, default=EXAMPLES / "baseline_vehicle.json")
    ap.add_argument("--modified", type=Path, default=EXAMPLES / "rear_mass_150kg.json")
    ap.add_argument("--design", choices=("one", "axle"), default="axle")
    ap.add_argument("--strategy", choices=("cmaes", "lsq"), default="cmaes")
    ap.add_argument("--box", type=float, default=None, help="Box half-width (default width)")
    ap.add_argument("--generations", type=int, default=200)
    ap.add_argument("--cvs", default=None, help="Comma-separated CVs (default: the job's six)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    import analysis.validation.compensation as comp
    from analysis.studies import sample
    from analysis.validation.case import reference_criteria
    from ga.base import DesignSpace, Objective
    from ga.factory import make_optimizer
    from sim.evaluation import evaluate
    from sim.tire.tir_io import read_tir
    from sim.vehicle.parameters import vehicle_parameters

    if args.box is not None:
        comp.BOX_FRACTION = args.box
    text = args.tire.read_text()
    tire = read_tir(args.tire).to_batch()
    base_car = vehicle_parameters(json.loads(args.baseline.read_text()))
    mod_car = vehicle_parameters(json.loads(args.modified.read_text()))
    maneuvers = list(comp.COMPENSATION_MANEUVERS)
    crit = reference_criteria(tire, base_car, comp.COMPENSATION_MANEUVERS)
    names = list(crit.names)
    cvs = tuple(args.cvs.split(",")) if args.cvs else comp.COMPENSATION_CVS
    axles = ("front", "rear") if args.design == "axle" else ("both",)
    box = comp.design_box(text, cvs, axles)
    labels = [d["cv"] if d["axle"] == "both" else f"{d['cv']}@{d['axle']}" for d in box]
    lb, ub = np.array([d["lb"] for d in box]), np.array([d["ub"] for d in box])

    one = comp.design_box(text, comp.COMPENSATION_CVS)
    lo1, hi1 = np.array([d["lb"] for d in one]), np.array([d["ub"] for d in one])
    y0 = evaluate(sample("metamodel", lo1, hi1, 64, 0), tire, mod_car, maneuvers, names,
                  cv_names=[d["cv"] for d in one]).omc  # fmt: skip
    weights = [crit.weights[n] for n in names]
    objective = Objective.create(crit.values, weights, None, names).with_ranges_from(y0)
    unchanged = evaluate(tire, None, mod_car, maneuvers, names).omc
    before = float(objective.error(unchanged)[0])

    settings = {"max_generations": args.generations, "target_error": 0.01}
    if args.strategy == "cmaes":
        settings.update(popsize=16, derivative_tol=0.0)
    opt = make_optimizer(args.strategy, DesignSpace.from_bounds(labels, lb, ub), objective,
                         settings, args.seed)  # fmt: skip
    t0 = time.perf_counter()
    while not opt.done:
        x = opt.ask()
        opt.tell(omc=evaluate(x, tire, mod_car, maneuvers, names, cv_names=labels).omc)
    r = opt.result()
    print(f"{args.design} {args.strategy} {len(labels)} variables, box ±{comp.BOX_FRACTION:g}: "
          f"Err unchanged {before:.3f} %, found {r.best_error:.3f} %, reduction "
          f"{1 - r.best_error / before:.1%}, {r.evaluations} evaluations ({r.stop_reason}), "
          f"{time.perf_counter() - t0:.0f} s")  # fmt: skip
    found = evaluate(r.best_x[None], tire, mod_car, maneuvers, names, cv_names=labels).omc

    def terms(o: np.ndarray) -> np.ndarray:
        return np.abs((o[0] - objective.targets) / objective.ranges) * objective.weights * 100

    t_u, t_f = terms(unchanged), terms(found)
    for i in np.argsort(-t_u):
        print(f"  {names[i]:<26} unchanged {t_u[i]:6.2f}  found {t_f[i]:6.2f}")
    for label, v, a, b in zip(labels, r.best_x, lb, ub, strict=True):
        flag = " (at a bound)" if min(v - a, b - v) < 1e-3 * (b - a) else ""
        print(f"  {label:<30} {v:.6g} in [{a:.6g}, {b:.6g}]{flag}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
