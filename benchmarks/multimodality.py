"""Is the tire-identification problem multimodal? Many single least-squares starts (a script).

The paper chose a GA because of "many local optima". This measures it: from ``--starts``
scrambled Sobol' designs over the default bounds (seed 1, not the optimizers' seed-0 start
samples), one plain ``lsq`` run each (no restarts, :meth:`ga.least_squares.
LeastSquaresOptimizer.start_from`), run until it converges or stalls (``lsq:*``) or reaches
``--target`` — all starts in lockstep, one simulation batch per round. The end points are
then grouped: two ends above the target are the same local minimum when they lie within
``--radius`` of each other in every variable (u, the share of the box). Also one start from
the *base tire's own CVs* (what a user would start from).

Problems
--------
``race``
    :class:`analysis.curve_fit_problem.CurveFitProblem` (12 CVs, 20 curve criteria, known
    zero), ranges over 120 Sobol' designs (the race's), ``fd_step`` 1e-2 (lsq's default).
``validation``
    ``tireopt validate --quick``'s case for ``--tire`` on the default car: its CVs (21 when
    measured below; 29 since ADR 0020) in the corpus-fitted default bounds scaled to the
    tire, the generic base, the real tire's OMC as targets (weights 1/n_g per maneuver), ranges
    over a 24-design Sobol' sample (seed 0, as ``validate --quick`` measures them), ``fd_step``
    3e-3 (``auto``'s default).

Printed: per start the end error, generations and simulations; the share of starts below
the target; the distinct local minima above it (their errors and how many starts end in
each); the base-tire start's outcome. ``--json`` writes it all.

Run: ``.venv/bin/python benchmarks/multimodality.py --problem race --starts 64`` (about
1 min) or ``--problem validation --starts 16`` (about 10 min on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.stats import qmc

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ga.base import DesignSpace, Objective  # noqa: E402
from ga.least_squares import LeastSquaresOptimizer  # noqa: E402

DEFAULT_TIRE = ROOT.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"


def race_problem():
    """(space, objective with ranges, evaluate(x) -> omc, base-tire CVs, lsq settings)."""
    from analysis.curve_fit_problem import CurveFitProblem
    from sim.tire.cv_translate import mf_to_cv

    prob = CurveFitProblem()
    s = prob.space
    u = qmc.Sobol(s.dim, scramble=True, seed=0).random(128)[:120]
    obj = prob.objective().with_ranges_from(prob.evaluate(s.from_unit(u)))
    x_base = np.clip(mf_to_cv(prob.base, list(s.names))[0], s.lb, s.ub)
    return s, obj, prob.evaluate, x_base, {}


def validation_problem(tire: Path):
    """The quick validation case of ``tire`` (module docstring)."""
    from analysis.surrogate_optimization import SimulatorEvaluator
    from analysis.validation.case import (
        QUICK_CVS,
        VALIDATION_MANEUVERS,
        neutral_base_text,
        reference_criteria,
    )
    from sim.tire.cv_catalogue import default_bounds
    from sim.tire.cv_translate import mf_to_cv
    from sim.tire.tir_io import parse_tir, read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE

    real = read_tir(tire)
    base_tir = parse_tir(neutral_base_text(real))
    base = base_tir.to_batch()
    crit = reference_criteria(real.to_batch(), DEFAULT_VEHICLE, VALIDATION_MANEUVERS)
    names = list(crit.names)
    lb, ub = default_bounds(QUICK_CVS, base_tir.params)
    space = DesignSpace.from_bounds(QUICK_CVS, lb, ub)
    ev = SimulatorEvaluator(base, QUICK_CVS, list(VALIDATION_MANEUVERS))

    def evaluate(x):
        return ev(x, names)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        u0 = qmc.Sobol(space.dim, scramble=True, seed=0).random(24)
    from sim.omc.resolution import resolutions_at

    obj = Objective.create(crit.values, [crit.weights[n] for n in names], None, names,
                           resolutions=resolutions_at(names, crit.values),
                           groups=[ev.group(n) for n in names])  # fmt: skip
    obj = obj.with_ranges_from(evaluate(space.from_unit(u0)))
    x_base = np.clip(np.nan_to_num(mf_to_cv(base, list(QUICK_CVS))[0], nan=0.0), lb, ub)
    return space, obj, evaluate, x_base, {"fd_step": 3e-3}


def lockstep(space, obj, evaluate, x0: np.ndarray, settings: dict, target: float,
             max_generations: int) -> list[dict]:  # fmt: skip
    """One lsq run per row of ``x0``, all asks of a round simulated in one batch."""
    omc0 = evaluate(x0)
    runs = []
    for i in range(x0.shape[0]):
        s = {**settings, "target_error": target, "max_generations": max_generations}
        opt = LeastSquaresOptimizer(space, obj, s, 0)
        opt.start_from(x0[i : i + 1], omc0[i : i + 1])
        runs.append(opt)
    while live := [o for o in runs if not o.done]:
        xs = [o.ask() for o in live]
        omc = evaluate(np.concatenate(xs))
        k = 0
        for o, x in zip(live, xs, strict=True):
            o.tell(omc=omc[k : k + x.shape[0]])
            k += x.shape[0]
    out = []
    for o in runs:
        r = o.result()
        out.append({"error": r.best_error, "u": space.to_unit(r.best_x[None])[0].tolist(),
                    "generations": r.generations, "simulations": r.evaluations + 1,
                    "stop": r.stop_reason})  # fmt: skip
    return out


#: An end with a missing criterion (the missing-criterion penalty, ga.base.MISSING_PENALTY):
#: an unrealisable start that least squares cannot leave, not a local minimum.
INFEASIBLE = 1e5


def local_minima(ends: list[dict], target: float, radius: float) -> list[dict]:
    """Ends above ``target`` (and feasible) grouped by distance (greedy, best first)."""
    above = sorted((e for e in ends if target <= e["error"] < INFEASIBLE),
                   key=lambda e: e["error"])  # fmt: skip
    groups: list[dict] = []
    for e in above:
        u = np.array(e["u"])
        for g in groups:
            if np.max(np.abs(u - np.array(g["u"]))) < radius:
                g["starts"] += 1
                break
        else:
            groups.append({"error": e["error"], "u": e["u"], "starts": 1})
    return groups


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=("race", "validation"), default="race")
    ap.add_argument("--tire", type=Path, default=DEFAULT_TIRE)
    ap.add_argument("--starts", type=int, default=64)
    ap.add_argument("--target", type=float, default=1.0, help="Err [%%] that counts as solved")
    ap.add_argument("--radius", type=float, default=0.05)
    ap.add_argument("--max-generations", type=int, default=150)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.problem == "race":
        space, obj, evaluate, x_base, settings = race_problem()
    else:
        space, obj, evaluate, x_base, settings = validation_problem(args.tire)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        u = qmc.Sobol(space.dim, scramble=True, seed=1).random(args.starts)
    x0 = np.vstack([x_base[None, :], space.from_unit(u)])
    ends = lockstep(space, obj, evaluate, x0, settings, args.target, args.max_generations)
    base_end, sobol_ends = ends[0], ends[1:]
    solved = [e for e in sobol_ends if e["error"] < args.target]
    minima = local_minima(sobol_ends, args.target, args.radius)
    print(f"{args.problem}: {space.dim} CVs, {obj.targets.size} criteria, {args.starts} starts "
          f"+ the base tire's CVs; {time.perf_counter() - t0:.0f} s")  # fmt: skip
    for i, e in enumerate(sobol_ends):
        print(f"  start {i:3d}: Err {e['error']:8.3f} %  {e['generations']:4d} gen. "
              f"{e['simulations']:5d} sims  {e['stop']}")  # fmt: skip
    print(f"solved (Err < {args.target} %): {len(solved)}/{len(sobol_ends)}; median simulations "
          f"of a start {np.median([e['simulations'] for e in sobol_ends]):.0f}")  # fmt: skip
    infeasible = sum(e["error"] >= INFEASIBLE for e in sobol_ends)
    print(f"unrealisable starts (a criterion missing, least squares cannot move): {infeasible}")
    print(f"distinct local minima above {args.target} % (radius {args.radius} in u): "
          f"{len(minima)}")  # fmt: skip
    for g in minima:
        print(f"  Err {g['error']:.3f} %: {g['starts']} start(s)")
    print(f"from the base tire's CVs: Err {base_end['error']:.3f} % after "
          f"{base_end['simulations']} sims ({base_end['stop']})")  # fmt: skip
    if args.json:
        args.json.write_text(json.dumps({"problem": args.problem, "starts": sobol_ends,
                                         "base": base_end, "minima": minima,
                                         "infeasible": infeasible,
                                         "target": args.target}, indent=1))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
