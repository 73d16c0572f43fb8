"""Surrogate-assisted vs plain optimization of the quick validation case (a script, not a test).

What runs
---------
The quick validation case of :mod:`analysis.validation.case`: the MF 6.1 sample tire
(``--tire``) simulated once through :data:`VALIDATION_MANEUVERS` gives the targets
(:func:`reference_criteria`: 32 OMC, weights 1/n_g per maneuver); the design starts from its
generic base (:func:`neutral_base_text`) and varies :data:`REDUCED_CVS` (8 CVs, default bounds).

1. **Meta-model**: :func:`analysis.metamodel.train` -- a Sobol' DoE of ``--n-doe`` designs
   simulated through the five maneuvers, one model per OMC (``--kind``, default GP), 5-fold
   cross-validation, :class:`~analysis.metamodel.QualityGate` defaults.
2. **Plain**: :func:`analysis.surrogate_optimization.plain_optimize` -- CMA-ES with the quick
   case's settings (λ = ``--popsize`` 24, derivative stop off, ``--generations``) on the
   simulator alone.
3. **Surrogate**: :func:`~analysis.surrogate_optimization.surrogate_optimize` -- the same
   optimizer, settings and seed; gated OMC from the meta-model, the best ``k`` per generation
   re-simulated, Kendall-τ fallback, final design re-simulated.
4. **Meta-model only** (the method's Table IX situation): the same CMA-ES on the meta-model's
   predictions for every OMC, no check at all; only its final design is simulated.

Both optimizations use the same ``Err`` normalisation: the ranges ``max - min`` of the DoE
(the quick case itself measures them on its first generation -- also a Sobol'-like sample
over the same bounds, so the figures are comparable but not identical to ``tireopt validate
--quick``).

Printed per run: real simulations (designs simulated through all five maneuvers; partial ones
and maneuver runs separately; the DoE counted for the surrogate runs), wall seconds, the
best design's actual ``Err`` (re-simulated) and the ``Err`` the meta-model claims for it,
fallbacks; then the ratio of real simulations plain / surrogate.

``--service`` also runs the plain and the surrogate-assisted optimization as service jobs
(``optimizer.surrogate``, ADR 0013) on the embedded default with ``--workers`` local processes:
the surrogate job first, then the plain one with its ranges, so that both report the same
``Err``; the simulation counts come from the jobs' results.

Run: ``.venv/bin/python benchmarks/bench_surrogate.py [--n-doe 128] [--kind gp|mlp]
[--generations 50] [--popsize 24] [--seed 0] [--top-k-frac 0.25] [--min-top-k 6] [--refit]
[--service [--workers 2]] [--json FILE]``. Smoke run: ``--generations 6`` (about 2-3 min
here, mostly the GP training).

Results
-------
Measured once on the 2-core machine (seed 0, GP, DoE 128, λ = 24; training 44-47 s):

* ``--generations 6`` (55 s): plain 145 real simulations, Err 16.75 %; surrogate 37 (+128
  DoE), Err 17.47 % (claimed 18.00 %), 0/6 fallbacks; meta-model only 13.09 % (claimed
  13.75 %).
* ``--generations 50`` (the quick case's budget, 136 s): plain 1201, Err 8.51 %; surrogate
  625 (+128 DoE; ratio 1.92 without, 1.59 with the DoE), Err 8.55 % (claimed 9.43 %),
  18/50 fallbacks -- the checks pass in generations 0-15, from generation 35 on every one
  fails (τ falls to -0.6 once the population is closer than the model resolves); meta-model
  only 8.59 % (claimed 9.30 %). The gate accepted 31 of 32 OMC (``braking_lateral_drift``:
  R 0.988, R² 0.977), so straight braking ran for every design.

* ``--service`` (2026-12-13, the same case as service jobs, 2 local workers, SQLite): the
  surrogate job takes exactly the library's decisions -- Err 8.55 % (claimed 9.43 %), 18/50
  fallbacks, 752 full simulations with the DoE (624 in the loop) plus 1,200 partial ones
  (straight braking, whose ``braking_lateral_drift`` the gate rejects, for every design),
  576 designs only modelled; the plain job 1,200 full simulations, Err 8.51 %. Ratio 1.92
  (loop only), 1.60 (DoE included). Wall 114 s vs 70 s: here a simulation costs ~50 ms, so
  the DoE, the 49 s cross-validated GP fit in the coordinator and three dispatch rounds per
  generation cost more than the simulations they save; the loop pays off when a simulation is
  expensive (the method's 13 h runs), not on this simulator.

None reaches the issue's ``Err < 1 %``: the floor of this case is structural (ADR 0009).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DEFAULT_TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"


def _meta_only(objective, space, model, settings: dict, seed: int, ev) -> dict[str, Any]:
    """CMA-ES on the meta-model alone (every OMC predicted, nothing checked), final simulated."""
    from ga import make_optimizer

    t0 = time.perf_counter()
    names = list(objective.names)
    opt = make_optimizer("cmaes", space, objective, settings, seed)
    while not opt.done:
        X = opt.ask()
        opt.tell(fitness=objective.error(model.predict(X, names)))
    best = opt.result()
    actual = float(objective.error(ev(best.best_x[None, :], names))[0])
    wall = time.perf_counter() - t0
    return {"claimed_error": best.best_error, "actual_error": actual, "real_simulations": 1,
            "evaluations_on_model": best.evaluations, "wall_s": wall}  # fmt: skip


def _service_runs(args, real_text: str, workers: int) -> dict[str, Any]:
    """The same comparison as service jobs on the embedded default (SQLite, ``workers`` local
    processes): the surrogate job (``optimizer.surrogate``, ADR 0013) first, then the plain
    job with the surrogate job's ranges (its DoE's, as the library runs use), so that both
    report the same ``Err``."""
    import tempfile

    from analysis.validation.case import REDUCED_OPTIMIZER, validation_spec
    from services.config import Settings
    from services.local_run import create_local_job, run_local_job
    from services.spec import JobSpec

    spec, crit = validation_spec(real_text, quick=True, seed=args.seed)
    settings = {**REDUCED_OPTIMIZER["settings"], "popsize": args.popsize,
                "max_generations": args.generations}  # fmt: skip
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Settings(database_url=f"sqlite:///{tmp}/bench.db", workers=workers, poll_s=0.02)
        sur_spec = {**spec, "optimizer": {**spec["optimizer"], "settings": settings,
                    "surrogate": {"model": args.kind, "doe_size": args.n_doe,
                                  "top_k_frac": args.top_k_frac,
                                  "min_top_k": args.min_top_k}}}  # fmt: skip
        for label, data in (("surrogate", sur_spec), ("plain", None)):
            if data is None:  # the plain job: explicit targets with the surrogate job's ranges
                ranges = {r["omc"]: r["range"] for r in out["surrogate"]["omc_table"]}
                data = {**spec, "optimizer": {**spec["optimizer"], "settings": settings}}
                data.pop("targets_from_tire")
                data["targets"] = [
                    {"omc": n, "value": v, "weight": crit.weights[n], "range": ranges[n]}
                    for n, v in zip(crit.names, crit.values, strict=True)
                ]
            t0 = time.perf_counter()
            db, job_id = create_local_job(JobSpec.model_validate(data), cfg)
            run = run_local_job(db, job_id, cfg)
            out[label] = {**run.result, "bench_wall_s": time.perf_counter() - t0}
    return out


def _print_service(res: dict[str, Any], workers: int) -> None:
    sur, plain = res["surrogate"], res["plain"]
    s = sur["surrogate"]
    doe = s["settings"]["doe_size"]
    print(f"\nas service jobs (tireopt optimize, SQLite, {workers} local workers):")
    print(f"{'job':<22}{'full sims':>10}{'partial':>9}{'modelled':>9}{'wall s':>8}{'Err %':>9}"
          f"{'claim %':>9}{'fallback':>10}")  # fmt: skip
    print(
        f"{'plain CMA-ES':<22}{plain['evaluations']:>10}{0:>9}{0:>9}"
        f"{plain['bench_wall_s']:>8.0f}{plain['best_error']:>9.2f}{'—':>9}{'—':>10}"
    )
    claim = s["metamodel_error"]
    print(f"{'surrogate-assisted':<22}{s['real_evaluations']:>10}{s['partial_evaluations']:>9}"
          f"{s['modeled']:>9}{sur['bench_wall_s']:>8.0f}{sur['best_error']:>9.2f}"
          f"{'—' if claim is None else f'{claim:.2f}':>9}"
          f"{s['fallbacks']:>6}/{sur['generations'] - 1:<3}")  # fmt: skip
    loop = s["real_evaluations"] - doe
    print(
        f"full simulations plain / surrogate: {plain['evaluations'] / loop:.2f} (loop only), "
        f"{plain['evaluations'] / s['real_evaluations']:.2f} (DoE of {doe} included)"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tire", type=Path, default=DEFAULT_TIRE)
    ap.add_argument("--n-doe", type=int, default=128)
    ap.add_argument("--kind", choices=("gp", "mlp"), default="gp")
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--popsize", type=int, default=24)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--top-k-frac", type=float, default=0.25)
    ap.add_argument("--min-top-k", type=int, default=6)
    ap.add_argument("--refit", action="store_true", help="Refit the model after a fallback.")
    ap.add_argument("--json", type=Path, default=None, help="Also write the figures here.")
    ap.add_argument(
        "--service",
        action="store_true",
        help="Also run both as service jobs (optimizer.surrogate, ADR 0013).",
    )
    ap.add_argument("--workers", type=int, default=2, help="Local workers of --service.")
    args = ap.parse_args(argv)

    from analysis.metamodel import train
    from analysis.surrogate_optimization import (
        SimulatorEvaluator,
        plain_optimize,
        surrogate_optimize,
    )
    from analysis.validation.case import (
        REDUCED_CVS,
        REDUCED_OPTIMIZER,
        VALIDATION_MANEUVERS,
        neutral_base_text,
        reference_criteria,
    )
    from ga import DesignSpace, Objective
    from sim.tire.tir_io import parse_tir, read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE

    t_all = time.perf_counter()
    real = read_tir(args.tire)
    base = parse_tir(neutral_base_text(real)).to_batch()
    crit = reference_criteria(real.to_batch(), DEFAULT_VEHICLE, VALIDATION_MANEUVERS)
    names = list(crit.names)
    maneuvers = list(VALIDATION_MANEUVERS)
    print(f"quick validation case: {args.tire.name}, generic base, {len(REDUCED_CVS)} CVs, "
          f"{len(names)} OMC, {len(maneuvers)} maneuvers")  # fmt: skip

    t0 = time.perf_counter()
    model = train(base, REDUCED_CVS, names, maneuvers, n=args.n_doe, seed=args.seed,
                  kind=args.kind)  # fmt: skip
    train_s = time.perf_counter() - t0
    rejected = {o: model.verdicts[o].reasons for o in names if not model.verdicts[o].accepted}
    print(f"meta-model: {args.kind}, DoE {args.n_doe} simulations, {train_s:.0f} s; gate "
          f"accepts {len(model.gated)}/{len(names)} OMC")  # fmt: skip
    for o, why in rejected.items():
        print(f"  rejected {o}: {'; '.join(why)}")
    r2 = [model.quality[o].r2 for o in names]
    print(f"  k-fold R² min {min(r2):.4f}, median {float(np.median(r2)):.4f}")

    ranges = model.omc_ranges
    objective = Objective.create(crit.values, [crit.weights[n] for n in names], ranges, names)
    space = DesignSpace.from_bounds(model.cv_names, model.lb, model.ub)
    settings = {**REDUCED_OPTIMIZER["settings"], "popsize": args.popsize,
                "max_generations": args.generations}  # fmt: skip
    strategy = REDUCED_OPTIMIZER["strategy"]

    ev_plain = SimulatorEvaluator(base, model.cv_names, maneuvers)
    plain = plain_optimize(objective, space, ev_plain, strategy, settings, args.seed)
    ev_sur = SimulatorEvaluator(base, model.cv_names, maneuvers)
    sur = surrogate_optimize(objective, space, model, ev_sur, strategy, settings, args.seed,
                             top_k_frac=args.top_k_frac, min_top_k=args.min_top_k,
                             refit=args.refit)  # fmt: skip
    ev_meta = SimulatorEvaluator(base, model.cv_names, maneuvers)
    meta = _meta_only(objective, space, model, settings, args.seed, ev_meta)

    def row(label: str, real_sims: int, doe: int, partial: int, runs: int, wall: float,
            actual: float, claimed: float, fallbacks: str) -> str:  # fmt: skip
        c = "—" if not math.isfinite(claimed) else f"{claimed:.2f}"
        return (f"{label:<22}{real_sims:>7}{doe:>6}{real_sims + doe:>7}{partial:>8}{runs:>9}"
                f"{wall:>8.0f}{actual:>9.2f}{c:>9}{fallbacks:>10}")  # fmt: skip

    print()
    print(f"{'run':<22}{'real':>7}{'DoE':>6}{'total':>7}{'partial':>8}{'man.runs':>9}"
          f"{'wall s':>8}{'Err %':>9}{'claim %':>9}{'fallback':>10}")  # fmt: skip
    print(row("plain CMA-ES", plain.real_evaluations, 0, 0, ev_plain.maneuver_runs,
              plain.wall_s, plain.actual_error, math.nan, "—"))  # fmt: skip
    print(row("surrogate-assisted", sur.real_evaluations, args.n_doe, sur.partial_evaluations,
              ev_sur.maneuver_runs, sur.wall_s, sur.actual_error, sur.metamodel_error,
              f"{sur.fallbacks}/{sur.generations}"))  # fmt: skip
    print(row("meta-model only", 1, args.n_doe, 0, ev_meta.maneuver_runs, meta["wall_s"],
              meta["actual_error"], meta["claimed_error"], "unchecked"))  # fmt: skip
    ratio = plain.real_evaluations / sur.real_evaluations
    ratio_doe = plain.real_evaluations / (sur.real_evaluations + args.n_doe)
    print(f"\nreal simulations plain / surrogate: {ratio:.2f} (loop only), {ratio_doe:.2f} "
          f"(DoE included); generations {plain.generations} vs {sur.generations}, "
          f"stop {plain.stop_reason} / {sur.stop_reason}")  # fmt: skip
    taus = [h.tau for h in sur.history if math.isfinite(h.tau)]
    if taus:
        print(f"Kendall τ of the checks: min {min(taus):.2f}, median "
              f"{float(np.median(taus)):.2f}; model time {sur.model_s:.1f} s")  # fmt: skip
    print(f"total wall {time.perf_counter() - t_all:.0f} s (training {train_s:.0f} s)")

    service = None
    if args.service:
        service = _service_runs(args, args.tire.read_text(), args.workers)
        _print_service(service, args.workers)

    if args.json is not None:
        data = {
            "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
            "train_s": train_s, "gated": list(model.gated),
            "rejected": {o: list(w) for o, w in rejected.items()},
            "plain": plain.to_dict(), "surrogate": sur.to_dict(), "meta_only": meta,
            "maneuver_runs": {"plain": ev_plain.maneuver_runs, "surrogate": ev_sur.maneuver_runs},
            "service": service,
        }  # fmt: skip
        args.json.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
