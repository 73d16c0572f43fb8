"""Every strategy runs the curve-fit race problem through the one interface, and it is solvable.

The full race (15 seeds × 7 strategies) is ``benchmarks/race_optimizers.py``; this keeps a
3-seed race of ``auto`` against CMA-ES (issue 23: ``auto`` reaches Err < 1 % on each — the
problem has a reachable zero-error answer — and CMA-ES has not with as many evaluations), the
problem's local minimum that traps one least-squares start and not ``auto``, and checks that
the GA and DE beat random search of the same budget by a wide margin.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.curve_fit_problem import CurveFitProblem
from ga import make_optimizer, optimizer_from_json
from tests.paths import MF61_TIR


@pytest.fixture(scope="module")
def problem() -> CurveFitProblem:
    return CurveFitProblem(MF61_TIR)


def drive(opt, problem, generations: int):
    while not opt.done and len(opt.history) < generations:
        opt.tell(omc=problem.evaluate(opt.ask()))
    return opt


def _sobol_ranges(problem, seed: int):
    """Ranges of the race (``benchmarks/race_optimizers.py --ranges sobol``): the spread over
    120 scrambled Sobol' designs, the same for both strategies."""
    from scipy.stats import qmc

    s = problem.space
    u = qmc.Sobol(s.dim, scramble=True, seed=seed).random(128)[:120]
    return problem.objective().with_ranges_from(problem.evaluate(s.from_unit(u))).ranges


def test_auto_needs_no_more_evaluations_than_cmaes_on_three_seeds(problem):
    """The 3-seed race: ``auto`` (its defaults) reaches Err < 1 % on every seed, and CMA-ES
    (its defaults) has not reached it with the evaluations ``auto`` needed. CMA-ES is run only
    that far: the claim is that its evaluations to < 1 % are at least ``auto``'s."""
    for seed in range(3):
        ranges = _sobol_ranges(problem, seed)
        auto = make_optimizer("auto", problem.space, problem.objective(ranges), {}, seed)
        drive(auto, problem, 10_000)
        r = auto.result()
        assert r.stop_reason == "fitness" and r.best_error < 1.0, (seed, r.best_error)
        assert r.evaluations <= 600, (seed, r.evaluations)  # the race's median: 104
        cma = make_optimizer("cmaes", problem.space, problem.objective(ranges), {}, seed)
        while cma.evaluations + cma.ask().shape[0] < r.evaluations:
            cma.tell(omc=problem.evaluate(cma.ask()))
        assert cma.result().best_error >= 1.0, (seed, cma.evaluations, r.evaluations)


def test_a_local_minimum_traps_a_single_least_squares_start_and_not_auto(problem):
    """The race problem's local minimum (ADR 0019, ``benchmarks/multimodality.py``: start 28
    of 64 Sobol' designs, seed 1): least squares from that design alone converges there
    (Err ≈ 19 %, ended by its own progress rule), while ``auto`` whose start sample has that
    design as its best and four worse ones beside it leaves it by its second start and
    reaches Err < 1 % — the multi-start is what finds the answer."""
    from scipy.stats import qmc

    from ga.least_squares import LeastSquaresOptimizer

    s = problem.space
    obj = problem.objective(_sobol_ranges(problem, 0))
    x = s.from_unit(qmc.Sobol(s.dim, scramble=True, seed=1).random(64))
    omc = problem.evaluate(x)
    err = obj.error(omc)
    trap = 28
    lsq = LeastSquaresOptimizer(s, obj, {"target_error": 1.0, "max_generations": 300,
                                         "fd_step": 3e-3, "ftol": 0.01}, 0)  # fmt: skip
    lsq.start_from(x[trap : trap + 1], omc[trap : trap + 1])
    drive(lsq, problem, 300)
    assert lsq.stop_reason.startswith("lsq:") and lsq.result().best_error > 10.0
    worse = [i for i in np.argsort(err) if err[trap] < err[i] < 1e5][:4]
    auto = make_optimizer("auto", s, obj, {"max_generations": 300}, 0)
    auto.use_initial_designs(np.vstack([x[trap : trap + 1], x[worse]]))
    drive(auto, problem, 300)
    r = auto.result()
    assert r.stop_reason == "fitness" and r.best_error < 1.0
    np.testing.assert_allclose(auto.handover["starts"][0], x[trap])  # the trap came first
    assert {h.start for h in r.history if h.phase == "local"} >= {0, 1}


@pytest.mark.parametrize(("strategy", "margin"), [("ga", 2.0), ("de", 1.2)])
def test_ga_and_de_beat_random_search_of_the_same_budget(problem, strategy, margin):
    """15 generations (1,800 designs): GA ≈ 37 %, DE ≈ 66 %, random search ≈ 100 % (seed 1)."""
    opt = make_optimizer(strategy, problem.space, problem.objective(),
                         {"derivative_tol": 0.0}, seed=1)  # fmt: skip
    drive(opt, problem, 15)
    res = opt.result()
    s = problem.space
    x = np.random.default_rng(9).uniform(s.lb, s.ub, (res.evaluations, s.dim))
    random_best = opt.objective.error(problem.evaluate(x)).min()
    assert res.best_error < random_best / margin, (res.best_error, random_best)
    # a JSON round trip mid-run continues identically
    twin = optimizer_from_json(opt.to_json())
    a, b = drive(opt, problem, 17), drive(twin, problem, 17)
    assert [vars(x) for x in a.history] == [vars(x) for x in b.history]
    np.testing.assert_array_equal(a.result().best_x, b.result().best_x)
