"""Every strategy runs the curve-fit race problem through the one interface, and it is solvable.

The full race (15 seeds × 4 strategies) is ``benchmarks/race_optimizers.py``; this keeps one
seed of CMA-ES reaching Err < 1 % (the problem has a reachable zero-error answer) and checks
that the GA and DE beat random search of the same budget by a wide margin.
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


def test_cmaes_solves_the_race_problem(problem):
    settings = {"derivative_tol": 0.0, "max_generations": 300, "popsize": 40}
    opt = drive(make_optimizer("cmaes", problem.space, problem.objective(), settings, seed=0),
                problem, 300)  # fmt: skip
    res = opt.result()
    assert res.stop_reason == "fitness" and res.best_error < 1.0
    assert res.evaluations < 12000
    # the found CVs are near the answer in the directions the criteria see
    omc = problem.evaluate(res.best_x[None])
    assert opt.objective.error(omc)[0] == pytest.approx(res.best_error, rel=1e-12)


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
