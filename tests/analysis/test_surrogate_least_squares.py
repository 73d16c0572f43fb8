"""Meta-model-assisted least squares: the model's slope replaces the simulated Jacobian rows
of the criteria it is trusted with, every step is simulated, a model that misleads is caught
by the steps and replaced by simulated Jacobians, and the answer is the simulator's.

The synthetic 'simulator' is the three smooth outputs of ``test_surrogate_optimization``,
each its own cost group (maneuver), so the model can stand in for any of them."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from analysis.correlation import sobol_design
from analysis.metamodel import fit_metamodel
from analysis.surrogate_least_squares import surrogate_least_squares
from analysis.surrogate_optimization import plain_optimize
from ga import DesignSpace, Objective
from tests.analysis.test_surrogate_optimization import CVS, LB, OMC, UB, X_TRUE, Counting, f

GROUPS = {"y0": "a", "y1": "b", "y2": "c"}
LSQ = {"max_generations": 60, "target_error": 1e-3}


@pytest.fixture(scope="module")
def doe() -> tuple[np.ndarray, np.ndarray]:
    X = sobol_design(LB, UB, 32, seed=2)
    return X, f(X)


@pytest.fixture(scope="module")
def problem(doe) -> tuple[Objective, DesignSpace]:
    Y = doe[1]
    return (Objective.create(f(X_TRUE)[0], names=OMC, ranges=Y.max(axis=0) - Y.min(axis=0)),
            DesignSpace.from_bounds(CVS, LB, UB))  # fmt: skip


def _model(doe, Y):
    return fit_metamodel(doe[0], Y, CVS, OMC, kind="gp", lb=LB, ub=UB)


def test_a_good_model_supplies_the_jacobians_and_the_simulator_only_the_steps(doe, problem):
    objective, space = problem
    model = _model(doe, doe[1])
    assert model.gated == tuple(OMC)
    ev = Counting()
    r = surrogate_least_squares(objective, space, model, ev, LSQ, groups=GROUPS)
    assert r.surrogate_omc == tuple(OMC)
    assert r.actual_error < 1e-3 and r.stop_reason == "fitness"
    np.testing.assert_allclose(r.best_x, X_TRUE, atol=2e-3)
    assert r.partial_evaluations == 0 and r.fallbacks == 0  # every Jacobian from the model
    assert {h.mode for h in r.history} <= {"jacobian-model", "real"}
    steps = [h for h in r.history if h.mode == "real"]
    assert ev.rows == r.real_evaluations == sum(h.real_full for h in steps) + 1  # + the final
    # the plain run from the same start simulates its d-design Jacobians too
    plain_ev = Counting()
    plain = plain_optimize(objective, space, plain_ev, "lsq", {**LSQ, "init_samples": 32})
    assert plain.actual_error < 1e-3
    assert r.real_evaluations < 0.5 * plain.real_evaluations, (r.real_evaluations,
                                                                plain.real_evaluations)  # fmt: skip
    # the answer is the simulator's: re-simulated, and what the model claims is beside it
    assert r.actual_error == pytest.approx(float(objective.error(f(r.best_x))[0]), abs=1e-12)
    assert math.isfinite(r.metamodel_error)


def test_a_misleading_model_is_caught_by_the_steps_and_the_run_still_converges(doe, problem):
    """The DoE's record is the simulator's but the fitted models are of other functions
    (forced past the gate): their slopes are wrong, the steps from them fall short, simulated
    Jacobians take over (fallbacks), and the run still ends at the solution."""
    objective, space = problem
    X = doe[0]
    wrong = np.column_stack([np.cos(3 * X[:, 1]), X[:, 2] ** 3, np.sin(4 * X[:, 0])])
    model = dataclasses.replace(_model(doe, doe[1]), models=_model(doe, wrong).models)
    ev = Counting()
    r = surrogate_least_squares(objective, space, model, ev, LSQ, groups=GROUPS,
                                use_omc=OMC)  # fmt: skip
    assert r.fallbacks == 1  # once: every simulated Jacobian then measures the wrong slopes
    modes = [h.mode for h in r.history]
    assert modes.count("jacobian-model") == 1 and "jacobian-real" in modes
    assert r.actual_error < 1e-3
    np.testing.assert_allclose(r.best_x, X_TRUE, atol=2e-3)


def test_the_gate_decides_what_is_modelled(doe, problem):
    """y1's model is trained on noise: the gate rejects it, so y1 is simulated in every
    Jacobian (partial simulations of its group only) while y0 and y2 come from the model."""
    objective, space = problem
    Y = doe[1].copy()
    Y[:, 1] = np.random.default_rng(0).normal(size=len(Y))
    model = _model(doe, Y)
    assert "y1" not in model.gated and {"y0", "y2"} <= set(model.gated)
    ev = Counting()
    r = surrogate_least_squares(objective, space, model, ev, LSQ, groups=GROUPS)
    assert r.surrogate_omc == ("y0", "y2")
    assert r.partial_evaluations > 0
    assert ev.cells == r.partial_evaluations * 1 + r.real_evaluations * 3  # y1 alone, or all
    assert r.actual_error < 1e-3


def test_bad_arguments_are_named(doe, problem):
    objective, space = problem
    model = _model(doe, doe[1])
    with pytest.raises(ValueError, match="min_gain"):
        surrogate_least_squares(objective, space, model, Counting(), LSQ, min_gain=1.0)
    other = DesignSpace.from_bounds(["a", "b", "c"], LB, UB)
    with pytest.raises(ValueError, match="design variables"):
        surrogate_least_squares(objective, other, model, Counting(), LSQ)
