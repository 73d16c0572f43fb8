"""Meta-model-assisted least squares vs the plain optimizers on the quick validation case
(a script, not a test).

The case is ``tireopt validate --quick``'s: the MF 6.1 sample tire simulated once through the
five validation maneuvers gives the targets (32 OMC, weights 1/n_g per maneuver), the design
starts from the generic base and varies :data:`analysis.validation.case.QUICK_CVS` (21 CVs
when measured; 29 since ADR 0020; default bounds). One GP per OMC is trained on a Sobol'
DoE (``--n-doe``, 5-fold cross-validated, default gate), and every run uses the DoE's
ranges for ``Err``, so the figures are comparable with each other (not with ``validate
--quick``'s own, whose ranges come from its 24-design first generation).

Runs (same targets, ranges, bounds, seed):

1. **surrogate lsq** -- :func:`analysis.surrogate_least_squares.surrogate_least_squares`: the
   DoE starts the run, the model supplies the Jacobian rows of the maneuvers the gate accepted
   in whole, the steps are simulated;
2. **lsq from the DoE** -- the same with no OMC for the model (``use_omc=[]``): what the DoE
   start alone gives;
3. **plain lsq** -- ``ga.least_squares`` from its own 24-design Sobol' start;
4. **plain GA** and **plain CMA-ES** -- the population strategies on the simulator alone,
   ``--generations`` generations at most (GA: 48 then 24 designs, CMA-ES: λ = 24), stopping at
   ``Err < 1 %``.

Printed per run: designs simulated in full, partially (the Jacobian designs for the real OMC
only), the DoE, maneuver runs, the final actual ``Err`` (re-simulated) and whether it is below
1 %; then the ratios of real simulations plain GA / surrogate lsq (the issue's comparison) and
the others.

Run: ``.venv/bin/python benchmarks/bench_surrogate_lsq.py [--n-doe 128] [--generations 150]
[--seed 0] [--json FILE]`` (about 8 minutes here, mostly the population runs).

Results (2026-12-14, this machine, seed 0, DoE 128; the gate accepts 10 of 32 OMC, the whole
frequency response among them)::

    run                  full  partial   DoE   real  man.runs    Err %  < 1 %  wall s
    surrogate lsq          13       63   128    204       957    0.776    yes       2
    lsq from the DoE       51        0   128    179       895    0.955    yes       2
    plain lsq             100        0     0    100       500    0.952    yes       4
    plain GA             5313        0     0   5313     26565    1.971     no     194
    plain CMA-ES         3601        0     0   3601     18005    1.999     no     131
    real simulations plain GA / surrogate lsq: 26.04 (and it ended at 1.97 %)
    real simulations plain CMA-ES / surrogate lsq: 17.65 (and it ended at 2.00 %)
    real simulations plain lsq / surrogate lsq: 0.49
    real simulations lsq from the DoE / surrogate lsq: 0.88

(GP training 55 s.) The surrogate run needs a 26th of the plain GA's simulations, and the GA
does not reach 1 % within its 150 generations. Least squares is what makes the difference:
plain lsq from its own 24-design start needs half the surrogate run's simulations, because
the DoE (128 of its 204) costs more than the 63 Jacobian designs' frequency-response runs the
model saves. On this 50-ms simulator the meta-model pays only where its DoE is there anyway.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DEFAULT_TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tire", type=Path, default=DEFAULT_TIRE)
    ap.add_argument("--n-doe", type=int, default=128)
    ap.add_argument("--generations", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)

    from analysis.metamodel import train
    from analysis.surrogate_least_squares import surrogate_least_squares
    from analysis.surrogate_optimization import SimulatorEvaluator, doe_omc, plain_optimize
    from analysis.validation.case import (
        QUICK_CVS,
        VALIDATION_MANEUVERS,
        neutral_base_text,
        reference_criteria,
    )
    from ga import DesignSpace, Objective
    from sim.tire.tir_io import parse_tir, read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE

    real = read_tir(args.tire)
    base = parse_tir(neutral_base_text(real)).to_batch()
    crit = reference_criteria(real.to_batch(), DEFAULT_VEHICLE, VALIDATION_MANEUVERS)
    names = list(crit.names)
    maneuvers = list(VALIDATION_MANEUVERS)
    t0 = time.perf_counter()
    model = train(base, QUICK_CVS, names, maneuvers, n=args.n_doe, seed=args.seed, kind="gp")
    train_s = time.perf_counter() - t0
    objective = Objective.create(crit.values, [crit.weights[n] for n in names], None, names)
    objective = objective.with_ranges_from(doe_omc(model, names))
    space = DesignSpace.from_bounds(model.cv_names, model.lb, model.ub)
    print(f"quick case: {args.tire.name}, {len(QUICK_CVS)} CVs, {len(names)} OMC; GP on a "
          f"DoE of {args.n_doe} in {train_s:.0f} s, gate accepts "
          f"{len(model.gated)}/{len(names)}")  # fmt: skip

    runs: dict[str, dict[str, Any]] = {}

    def record(label: str, res, ev, doe: int) -> None:
        runs[label] = {
            "full": res.real_evaluations, "partial": res.partial_evaluations, "doe": doe,
            "maneuver_runs": ev.maneuver_runs + doe * len(maneuvers),
            "actual_error": res.actual_error, "wall_s": res.wall_s,
            "stop": res.stop_reason, "surrogate_omc": list(res.surrogate_omc),
        }  # fmt: skip

    lsq = {"max_generations": 200, "target_error": 1.0}
    pop = {"max_generations": args.generations, "target_error": 1.0, "derivative_tol": 0.0}
    plans = {
        "surrogate lsq": (args.n_doe, lambda ev: surrogate_least_squares(
            objective, space, model, ev, lsq, args.seed)),
        "lsq from the DoE": (args.n_doe, lambda ev: surrogate_least_squares(
            objective, space, model, ev, lsq, args.seed, use_omc=[])),
        "plain lsq": (0, lambda ev: plain_optimize(objective, space, ev, "lsq", lsq, args.seed)),
        "plain GA": (0, lambda ev: plain_optimize(
            objective, space, ev, "ga", {**pop, "pop0": 48, "pop_min": 24}, args.seed)),
        "plain CMA-ES": (0, lambda ev: plain_optimize(
            objective, space, ev, "cmaes", {**pop, "popsize": 24}, args.seed)),
    }  # fmt: skip
    for label, (doe, run) in plans.items():
        ev = SimulatorEvaluator(base, model.cv_names, maneuvers)
        record(label, run(ev), ev, doe)

    print(f"\n{'run':<18}{'full':>7}{'partial':>9}{'DoE':>6}{'real':>7}{'man.runs':>10}"
          f"{'Err %':>9}{'< 1 %':>7}{'wall s':>8}")  # fmt: skip
    for label, r in runs.items():
        r["real"] = r["full"] + r["partial"] + r["doe"]
        print(f"{label:<18}{r['full']:>7}{r['partial']:>9}{r['doe']:>6}{r['real']:>7}"
              f"{r['maneuver_runs']:>10}{r['actual_error']:>9.3f}"
              f"{'yes' if r['actual_error'] < 1.0 else 'no':>7}{r['wall_s']:>8.0f}")  # fmt: skip
    s = runs["surrogate lsq"]["real"]
    for label in ("plain GA", "plain CMA-ES", "plain lsq", "lsq from the DoE"):
        r = runs[label]
        note = "" if r["actual_error"] < 1.0 else f" (and it ended at {r['actual_error']:.2f} %)"
        print(f"real simulations {label} / surrogate lsq: {r['real'] / s:.2f}{note}")
    if args.json is not None:
        args.json.write_text(json.dumps({"train_s": train_s, "gated": list(model.gated),
                                         "runs": runs}, indent=2) + "\n")  # fmt: skip
        print(f"wrote {args.json}")
    return 0 if math.isfinite(runs["surrogate lsq"]["actual_error"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
