"""Race of optimizers on the curve-fit problem (a script, not a test).

Problem: :class:`analysis.curve_fit_problem.CurveFitProblem` — 12 handling CVs of the MF 6.1
sample tire, 20 pure-slip curve criteria of a target tire with a known zero-error answer;
fitness = the method's ``Err`` (:class:`ga.base.Objective`, weights 1); success = Err < 1 %.

Strategies
----------
``ga``
    our binary GA (``ga.make_optimizer("ga")``, the method's defaults: Gray-coded 16-bit grid,
    Sobol start of 120, 4-point crossover p = 1, error-driven mutation rate and population).
``pymoo-ga``
    pymoo 0.6's ``GA`` with the same settings as ours where pymoo has them: 16 bits per CV in
    Gray code over its bounds (decoded in ``Problem._evaluate``, which receives the bit matrix),
    population 120, ``PointCrossover(n_points=4, prob=1.0)``, ``BitflipMutation(prob=1,
    prob_var=p_M0/16)`` (constant; the same expected number of flipped bits as our GA's initial
    rate of 0.1 per CV), initial population = the GA's scrambled Sobol points of the same seed
    encoded with :mod:`ga.encoding`; pymoo's binary tournament selection, elitist
    ``FitnessSurvival`` and duplicate elimination; terminations
    ``MinimumFunctionValueTermination(1.0)`` or ``MaximumGenerationTermination(100)``.
``cmaes``, ``de``
    ``ga.make_optimizer("cmaes" | "de")`` with their defaults (CMA-ES: λ = 4 + ⌊3 ln d⌋ = 11 from
    the box centre, σ0 = 0.25 of the box; DE: rand/1/bin, NP = 120 Sobol, F = 0.7, CR = 0.9).

Budget rule: GA-type strategies (``ga``, ``pymoo-ga``) and DE (NP = 120) run at most 100
generations including generation 0 (≤ 12,000 evaluations; our GA's population shrinks from 120
towards 70, so it spends fewer); CMA-ES gets the same number of *evaluations*, 12,000
(100 × 120, i.e. ⌈12000/λ⌉ generations). Every run stops at its first generation with best
Err < 1 %. The derivative stop criterion of our optimizers is switched off
(``derivative_tol = 0``) so that every run uses the whole budget unless it succeeds; pass
``--method-stops`` to keep the method's criterion (best Err improving < 0.05 over 4 generations).

Ranges of Err (``OMC_max − OMC_min``): ``--ranges sobol`` (default) measures them, per seed, on
the 120 Sobol designs of generation 0 of our GA for that seed and gives them to every strategy,
so "Err < 1 %" means the same for all of them; for ``ga``, ``pymoo-ga`` (same initial
population) and ``de`` (same Sobol points off the bit grid) this *is* the method's rule
"measured on the first told generation"; CMA-ES's first generation is only 11 designs near the
box centre, whose spread is smaller (ranges ≈ 0.6x the Sobol ones, median over the criteria,
seeds 0–2: an Err ≈ 1.7x stricter). These 120 evaluations are not charged to CMA-ES.
``--ranges own``: each strategy measures them on its own first told generation (the
:class:`~ga.base.Objective` default).

All seeds of a strategy run in lockstep: one :meth:`CurveFitProblem.evaluate` call per round
serves every live seed (the translation has ~0.1 s of fixed cost per call, which would
otherwise penalise CMA-ES's batches of 11). Wall time = the strategy's whole race (all seeds),
split into evaluation and optimizer time (ask/tell, pymoo's machinery). Times by
``time.perf_counter``. ``--jobs n`` cuts each batch into n chunks evaluated by n worker
processes (≈ 1.3x for batches of ~1800 on the 2-core VM, none for CMA-ES's ~165).

Run: ``.venv/bin/python benchmarks/race_optimizers.py [--quick] [--seeds 15]
[--strategies ga pymoo-ga cmaes de] [--ranges sobol|own] [--method-stops] [--jobs 1]
[--json out.json]``. The full race takes ~27 min on the 2-core VM, ``--quick`` ~5 min.

Result of the full race (15 seeds, ``--ranges sobol``, 2-core VM; "ERT" = all evaluations of
all seeds / successful seeds; wall = all 15 seeds, evaluation time in brackets)::

    strategy  success  median evals to <1%  ERT     median final Err [%]  wall [s]
    ga        0/15     –                    –       5.61                  326 (325)
    pymoo-ga  1/15     8760                 176760  5.16                  454 (438)
    cmaes     14/15    3042                 4434    0.933                 291 (283)
    de        0/15     –                    –       23.9                  525 (524)
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import sys
import time
import warnings
from abc import ABC, abstractmethod
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.stats import qmc

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.curve_fit_problem import CurveFitProblem
from ga import encoding as enc
from ga.base import Objective

#: Success threshold: best Err below this [%].
TARGET_ERROR = 1.0
#: Generations (including generation 0) of the population strategies.
MAX_GENERATIONS = 100
#: Population of the GA-type strategies (and DE's default NP for d = 12).
POP = 120
#: Evaluation budget of every strategy (= MAX_GENERATIONS x POP).
BUDGET = MAX_GENERATIONS * POP
#: Bits per design variable, initial per-CV mutation rate of our GA (pymoo's per-bit rate).
BITS, P_MUTATION0 = 16, 0.1
STRATEGIES = ("ga", "pymoo-ga", "cmaes", "de", "lsq", "ga+lsq", "auto")


# ============================================================================ bookkeeping
@dataclass
class RunRecord:
    """Outcome of one (strategy, seed) run; errors in %, evaluations = simulated designs."""

    strategy: str
    seed: int
    success: bool
    evals_to_target: int | None
    evaluations: int
    generations: int
    final_error: float
    stop: str


class Run(ABC):
    """One seed of one strategy, driven by ask/tell; tracks Err and the evaluation count.

    ``objective`` with ``ranges=None`` measures them on the first told generation (the method's
    rule), else uses the given ranges.
    """

    strategy = ""

    def __init__(self, seed: int, objective: Objective) -> None:
        self.seed = seed
        self.objective = objective
        self.evaluations = 0
        self.generations = 0
        self.best = math.inf
        self.evals_to_target: int | None = None
        self.stop: str | None = None

    @abstractmethod
    def ask(self) -> np.ndarray:
        """Designs (n, d) of the next generation."""

    @abstractmethod
    def _tell(self, omc: np.ndarray, err: np.ndarray) -> None:
        """Hand the criteria (n, k) and their errors (n,) to the optimizer."""

    @abstractmethod
    def _optimizer_stop(self) -> str | None:
        """The optimizer's own stop reason after a tell (``None``: go on)."""

    @abstractmethod
    def _max_evaluations(self) -> int:
        """Evaluation budget of this strategy."""

    @abstractmethod
    def _max_generations(self) -> int:
        """Generation budget of this strategy (generation 0 included)."""

    def tell(self, omc: np.ndarray) -> None:
        """Record a told generation, then stop on success, budget or the optimizer's reason."""
        if self.objective.ranges is None:
            self.objective = self.objective.with_ranges_from(omc)
        err = self.objective.error(omc)
        self._tell(omc, err)
        self.evaluations += omc.shape[0]
        self.generations += 1
        self.best = min(self.best, float(np.min(err))) if err.size else self.best
        if self.best < TARGET_ERROR:
            self.evals_to_target = self.evaluations
            self.stop = "Err < 1 %"
        elif self.evaluations >= self._max_evaluations():
            self.stop = "evaluation budget"
        elif self.generations >= self._max_generations():
            self.stop = "generation budget"
        else:
            self.stop = self._optimizer_stop()

    @property
    def done(self) -> bool:
        return self.stop is not None

    def record(self) -> RunRecord:
        return RunRecord(self.strategy, self.seed, self.evals_to_target is not None,
                         self.evals_to_target, self.evaluations, self.generations, self.best,
                         self.stop or "")  # fmt: skip


# ============================================================================ our optimizers
class OptimizerRun(Run):
    """A :func:`ga.make_optimizer` strategy (``ga``, ``cmaes``, ``de``)."""

    def __init__(self, strategy, space, seed, objective, method_stops: bool,
                 extra: dict | None = None) -> None:  # fmt: skip
        from ga import make_optimizer

        super().__init__(seed, objective)
        self.strategy = strategy
        settings: dict = {} if method_stops else {"derivative_tol": 0.0}
        if strategy == "cmaes":
            from ga.cmaes import CMAESSettings

            lam = CMAESSettings().popsize or 4 + int(3 * math.log(space.dim))
            settings["max_generations"] = math.ceil(BUDGET / lam)
        elif strategy in ("lsq", "ga+lsq", "auto"):  # their batches vary: the budget is BUDGET
            settings["max_generations"] = 10**6
            if strategy != "ga+lsq":
                settings.pop("derivative_tol", None)  # off by default (0), method stops or not
        else:
            settings["max_generations"] = MAX_GENERATIONS
        self.opt = make_optimizer(strategy, space, objective, {**settings, **(extra or {})},
                                  seed)  # fmt: skip

    def ask(self) -> np.ndarray:
        return self.opt.ask()

    def _tell(self, omc: np.ndarray, err: np.ndarray) -> None:
        # our fitness: identical to the optimizer's own Objective error when the ranges agree
        self.opt.tell(fitness=err, omc=omc)

    def _optimizer_stop(self) -> str | None:
        return self.opt.result().stop_reason if self.opt.done else None

    def _max_evaluations(self) -> int:
        return BUDGET

    def _max_generations(self) -> int:
        return MAX_GENERATIONS if self.strategy in ("ga", "de") else 10**9


# ============================================================================ pymoo's GA
def sobol_initial(space, seed: int, n: int = POP) -> np.ndarray:
    """Grid integers (n, d) of our GA's generation 0 for ``seed`` (:mod:`ga.genetic`)."""
    engine = qmc.Sobol(space.dim, scramble=True, rng=np.random.default_rng([seed, 0]))
    with warnings.catch_warnings():  # a 2^m draw keeps the balance; we take a prefix
        warnings.simplefilter("ignore", UserWarning)
        u = engine.random_base2(max(1, math.ceil(math.log2(n))))[:n]
    return enc.quantise(space.lb + u * (space.ub - space.lb), space.lb, space.ub, BITS)


class PymooRun(Run):
    """pymoo's binary GA, driven through its ask/tell interface (see the module docstring).

    ``Problem._evaluate`` receives the bit matrix, decodes it (Gray, 16 bits per CV) and takes
    the criteria of each row from the lockstep batch (or evaluates it itself if absent).
    """

    strategy = "pymoo-ga"

    def __init__(self, space, seed, objective, curve: CurveFitProblem) -> None:
        from pymoo.algorithms.soo.nonconvex.ga import GA
        from pymoo.core.problem import Problem
        from pymoo.operators.crossover.pntx import PointCrossover
        from pymoo.operators.mutation.bitflip import BitflipMutation
        from pymoo.termination.collection import TerminationCollection
        from pymoo.termination.fmin import MinimumFunctionValueTermination
        from pymoo.termination.max_gen import MaximumGenerationTermination

        super().__init__(seed, objective)
        self.space = space
        self.cache: dict[bytes, np.ndarray] = {}
        run = self
        d = space.dim

        class BinaryCurveFit(Problem):
            """The curve fit on d x 16 Gray-coded bits; F = Err [%]."""

            def __init__(self) -> None:
                super().__init__(n_var=d * BITS, n_obj=1, xl=0, xu=1, vtype=bool)

            def _evaluate(self, X, out, *args, **kwargs):
                x = run.decode(np.asarray(X))
                rows = [run.cache.get(r.tobytes()) for r in x]
                missing = [i for i, r in enumerate(rows) if r is None]
                if missing:  # not served by the lockstep batch: evaluate here
                    own = curve.evaluate(x[missing])
                    for i, r in zip(missing, own, strict=True):
                        rows[i] = r
                omc = np.array(rows).reshape(len(x), -1)
                run._last = (omc, x)
                out["F"] = run.objective_for(omc).error(omc)[:, None]

        self.problem = BinaryCurveFit()
        genes = enc.codes_to_bits(sobol_initial(space, seed), BITS, "gray").astype(bool)
        self.algorithm = GA(
            pop_size=POP,
            sampling=genes,
            crossover=PointCrossover(n_points=4, prob=1.0),
            mutation=BitflipMutation(prob=1.0, prob_var=P_MUTATION0 / BITS),
            eliminate_duplicates=True,
        )
        term = TerminationCollection(MinimumFunctionValueTermination(TARGET_ERROR),
                                     MaximumGenerationTermination(MAX_GENERATIONS))  # fmt: skip
        self.algorithm.setup(self.problem, termination=term, seed=seed, verbose=False)
        self._pop = None
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def decode(self, bits: np.ndarray) -> np.ndarray:
        """Designs (n, d) of a bit matrix (n, d·16), Gray code, most significant bit first."""
        codes = enc.bits_to_codes(bits.astype(np.uint8), self.space.dim, BITS, "gray")
        return enc.decode(codes, self.space.lb, self.space.ub, BITS)

    def objective_for(self, omc: np.ndarray) -> Objective:
        if self.objective.ranges is None:  # the method: ranges of the first told generation
            self.objective = self.objective.with_ranges_from(omc)
        return self.objective

    def ask(self) -> np.ndarray:
        self._pop = self.algorithm.ask()
        return self.decode(self._pop.get("X"))

    def tell(self, omc: np.ndarray) -> None:
        x = self.decode(self._pop.get("X"))
        for xi, oi in zip(x, omc, strict=True):
            self.cache[xi.tobytes()] = oi
        self.algorithm.evaluator.eval(self.problem, self._pop, algorithm=self.algorithm)
        self.cache.clear()
        super().tell(omc)

    def _tell(self, omc: np.ndarray, err: np.ndarray) -> None:
        self.algorithm.tell(infills=self._pop)

    def _optimizer_stop(self) -> str | None:
        return None if self.algorithm.has_next() else "pymoo termination"

    def _max_evaluations(self) -> int:
        return BUDGET

    def _max_generations(self) -> int:
        return MAX_GENERATIONS


# ============================================================================ evaluation
_WORKER: CurveFitProblem | None = None


def _init_worker(parent_pid: int) -> None:
    global _WORKER
    from services.executors.process_setup import init_simulation_process

    init_simulation_process(parent_pid)  # one compute thread, dies with the benchmark
    _WORKER = CurveFitProblem()
    _WORKER.evaluate(_WORKER.answer[None])  # warm-up


def _evaluate_chunk(x: np.ndarray) -> np.ndarray:
    assert _WORKER is not None
    return _WORKER.evaluate(x)


class Evaluator:
    """:meth:`CurveFitProblem.evaluate`, optionally split over ``jobs`` worker processes.

    The rows of one lockstep batch are cut into ``jobs`` contiguous chunks (each still one
    vectorised call); the result is the same as one call (rows are independent).
    """

    def __init__(self, curve: CurveFitProblem, jobs: int = 1) -> None:
        self.curve = curve
        self.jobs = max(1, jobs)
        self.pool = None
        if self.jobs > 1:  # spawn: numba's parallel kernel threads must not be forked
            ctx = multiprocessing.get_context("spawn")
            self.pool = ProcessPoolExecutor(self.jobs, mp_context=ctx, initializer=_init_worker,
                                            initargs=(os.getpid(),))  # fmt: skip

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.pool is None or x.shape[0] < 2 * self.jobs:
            return self.curve.evaluate(x)
        chunks = np.array_split(x, self.jobs)
        return np.concatenate(list(self.pool.map(_evaluate_chunk, chunks)))

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()


# ============================================================================ the race
def race_strategy(
    strategy: str,
    curve: CurveFitProblem,
    evaluate: Evaluator,
    seeds: list[int],
    ranges: dict[int, np.ndarray | None],
    method_stops: bool,
    extra: dict | None = None,
) -> tuple[list[RunRecord], float, float]:
    """All seeds of one strategy in lockstep; (records, wall [s], evaluation time [s])."""
    t_start = time.perf_counter()
    runs: list[Run] = []
    for s in seeds:
        obj = curve.objective(ranges[s])
        if strategy == "pymoo-ga":
            runs.append(PymooRun(curve.space, s, obj, curve))
        else:
            runs.append(OptimizerRun(strategy, curve.space, s, obj, method_stops, extra))
    t_eval = 0.0
    while live := [r for r in runs if not r.done]:
        xs = [r.ask() for r in live]
        t0 = time.perf_counter()
        omc = evaluate(np.concatenate(xs))
        t_eval += time.perf_counter() - t0
        start = 0
        for r, x in zip(live, xs, strict=True):
            r.tell(omc[start : start + x.shape[0]])
            start += x.shape[0]
    return [r.record() for r in runs], time.perf_counter() - t_start, t_eval


def sobol_ranges(
    curve: CurveFitProblem, seeds: list[int], evaluate: Evaluator
) -> dict[int, np.ndarray]:
    """Per seed: ranges of the criteria over our GA's 120 Sobol designs of generation 0."""
    space = curve.space
    xs = [enc.decode(sobol_initial(space, s), space.lb, space.ub, BITS) for s in seeds]
    omc = evaluate(np.concatenate(xs))
    out = {}
    for i, s in enumerate(seeds):
        part = omc[i * POP : (i + 1) * POP]
        r = curve.objective().with_ranges_from(part).ranges
        out[s] = r
    return out


def summarise(records: list[RunRecord], wall: float, t_eval: float) -> dict:
    ok = [r for r in records if r.success]
    total = sum(r.evaluations for r in records)
    return {
        "strategy": records[0].strategy,
        "success": f"{len(ok)}/{len(records)}",
        "median_evals": float(np.median([r.evals_to_target for r in ok])) if ok else None,
        "ert": total / len(ok) if ok else None,
        "median_final_err": float(np.median([r.final_error for r in records])),
        "median_evaluations": float(np.median([r.evaluations for r in records])),
        "wall_s": wall,
        "eval_s": t_eval,
    }


def _fmt(v: float | None, spec: str) -> str:
    return "–" if v is None else format(v, spec)


def print_table(rows: list[dict]) -> None:
    head = ("strategy", "success Err<1%", "median evals to <1%", "ERT", "median final Err [%]",
            "median evals used", "wall [s] (eval)")  # fmt: skip
    lines = [head]
    for r in rows:
        lines.append((r["strategy"], r["success"], _fmt(r["median_evals"], ".0f"),
                      _fmt(r["ert"], ".0f"), _fmt(r["median_final_err"], ".3g"),
                      _fmt(r["median_evaluations"], ".0f"),
                      f"{r['wall_s']:.1f} ({r['eval_s']:.1f})"))  # fmt: skip
    widths = [max(len(str(row[i])) for row in lines) for i in range(len(head))]
    for j, row in enumerate(lines):
        print("| " + " | ".join(str(c).ljust(w) for c, w in zip(row, widths, strict=True)) + " |")
        if j == 0:
            print("|" + "|".join("-" * (w + 2) for w in widths) + "|")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=15, help="seeds 0 .. n-1 per strategy")
    parser.add_argument("--quick", action="store_true", help="3-seed smoke run")
    parser.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=STRATEGIES)
    parser.add_argument("--ranges", choices=("sobol", "own"), default="sobol")
    parser.add_argument("--method-stops", action="store_true",
                        help="keep the derivative stop criterion of ga/cmaes/de")  # fmt: skip
    parser.add_argument("--jobs", type=int, default=1,
                        help="worker processes for the evaluation of each batch")  # fmt: skip
    parser.add_argument("--json", type=Path, help="write every run's record here")
    parser.add_argument(
        "--settings",
        type=json.loads,
        default={},
        help='settings per strategy, e.g. \'{"auto": {"starts": 5}}\'',
    )
    args = parser.parse_args(argv)
    seeds = list(range(3 if args.quick else args.seeds))
    t0 = time.perf_counter()
    curve = CurveFitProblem()
    curve.evaluate(curve.answer[None])  # warm-up (numba, caches)
    evaluate = Evaluator(curve, args.jobs)
    print(f"curve-fit problem: {curve.space.dim} CVs, {len(curve.targets)} criteria; "
          f"set-up {time.perf_counter() - t0:.1f} s; seeds {seeds[0]}..{seeds[-1]}; "
          f"ranges: {args.ranges}; jobs: {evaluate.jobs}")  # fmt: skip
    if args.ranges == "sobol":
        t0 = time.perf_counter()
        ranges: dict[int, np.ndarray | None] = dict(sobol_ranges(curve, seeds, evaluate))
        print(f"ranges from {len(seeds)} x {POP} Sobol designs: {time.perf_counter() - t0:.1f} s")
    else:
        ranges = dict.fromkeys(seeds)
    rows, records = [], []
    for strategy in args.strategies:
        recs, wall, t_eval = race_strategy(
            strategy,
            curve,
            evaluate,
            seeds,
            ranges,
            args.method_stops,
            args.settings.get(strategy),
        )
        records += recs
        rows.append(summarise(recs, wall, t_eval))
        r = rows[-1]
        print(f"  {strategy}: {r['success']} successful, median final Err "
              f"{r['median_final_err']:.3g} %, {wall:.1f} s", flush=True)  # fmt: skip
    evaluate.close()
    print()
    print_table(rows)
    if args.json:
        args.json.write_text(json.dumps({"summary": rows, "runs": [asdict(r) for r in records]},
                                        indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
