"""Job drivers (analysis.drivers, ADR 0021): the library loop over a driver ends exactly as
the optimizer or the study run by hand (independent references: ``ga.make_optimizer``
driven directly, ``analysis.studies.study_result`` on the same sample); a driver restored
from its JSON state after every tell ends the same; bad kinds are named."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.curve_fit_problem import CurveFitProblem
from analysis.drivers import OptimizeDriver, StudyDriver, driver_from_state, run
from analysis.studies import sample, study_result
from ga.factory import make_optimizer
from tests.paths import MF61_TIR


@pytest.fixture(scope="module")
def problem() -> CurveFitProblem:
    return CurveFitProblem(MF61_TIR)


@pytest.mark.parametrize("strategy", ["auto", "cmaes"])
def test_an_optimize_driver_ends_as_the_optimizer_driven_by_hand(problem, strategy):
    settings = {"max_generations": 12, "target_error": 0.0}
    opt = make_optimizer(strategy, problem.space, problem.objective(), settings, 4)
    while not opt.done:
        opt.tell(omc=problem.evaluate(opt.ask()))
    ref = opt.result()
    phases = []
    driver = OptimizeDriver(strategy, problem.space, problem.objective(), settings, 4)
    out = run(driver, lambda plan: problem.evaluate(plan.designs),
              on_plan=lambda d: phases.append(d.optimizer.history[-1].phase))  # fmt: skip
    assert out["best_error"] == ref.best_error and out["evaluations"] == ref.evaluations
    np.testing.assert_array_equal(list(out["cvs"].values()), ref.best_x)
    assert out["stop_reason"] == ref.stop_reason == "max_generations"
    if strategy == "auto":  # the plans carry the composite's phases
        assert phases[0] == "start" and "local" in phases


def test_a_driver_restored_after_every_tell_ends_the_same(problem):
    settings = {"max_generations": 10, "target_error": 0.0}
    ref = run(OptimizeDriver("auto", problem.space, problem.objective(), settings, 1),
              lambda plan: problem.evaluate(plan.designs))  # fmt: skip
    driver = OptimizeDriver("auto", problem.space, problem.objective(), settings, 1)
    while not driver.done:
        driver.tell(problem.evaluate(driver.plan().designs))
        driver = driver_from_state(json.loads(json.dumps(driver.state())))
    assert driver.result() == ref


def test_a_study_driver_is_one_plan_of_the_sample_then_the_analysis(problem):
    """A correlation study over the race problem's box: the plan is the study's sample, and
    the result is the analysis of its criteria, as ``study_result`` computes it directly."""
    names, lb, ub = list(problem.space.names), problem.space.lb, problem.space.ub
    crit = list(problem.criterion_names)
    driver = StudyDriver("correlation", names, lb, ub, crit, n=32, seed=3, threshold=0.9)
    plans = []
    out = run(driver, lambda plan: plans.append(plan) or problem.evaluate(plan.designs))
    assert len(plans) == 1
    np.testing.assert_array_equal(plans[0].designs, sample("correlation", lb, ub, 32, 3))
    direct = study_result("correlation", plans[0].designs, problem.evaluate(plans[0].designs),
                          crit, names, lb, ub, n=32, seed=3, threshold=0.9)  # fmt: skip
    assert out == {"kind": "correlation", "analysis": direct}
    again = driver_from_state(json.loads(json.dumps(driver.state())))
    assert again.done and again.result() == out
    with pytest.raises(RuntimeError, match="done"):
        driver.plan()


def test_unknown_kinds_are_named():
    with pytest.raises(ValueError, match="unknown driver 'simplex'; known: optimize"):
        driver_from_state({"kind": "simplex"})
    with pytest.raises(ValueError, match="unknown study 'anova'"):
        StudyDriver("anova", ["a"], [0.0], [1.0], ["x"], n=4)
