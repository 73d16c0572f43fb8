"""The surrogate-assisted loop: the Kendall-τ check passes with a good model and falls back
with a wrong one, real simulations are counted, the optimizer never sees a meta-model error
below a real one, and the final answer is the simulator's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.correlation import sobol_design
from analysis.metamodel import TrainedMetaModel, fit_metamodel, train
from analysis.surrogate_optimization import (
    SimulatorEvaluator,
    plain_optimize,
    surrogate_optimize,
)
from ga import DesignSpace, Objective
from sim.tire.tir_io import read_tir
from tests.paths import MF61_TIR

CVS = ["x0", "x1", "x2"]
OMC = ["y0", "y1", "y2"]
LB, UB = np.zeros(3), np.ones(3)
X_TRUE = np.array([0.3, 0.6, 0.45])
CMAES = {"popsize": 12, "max_generations": 8, "derivative_tol": 0.0, "target_error": 0.0}


def f(X: np.ndarray) -> np.ndarray:
    """The 'simulator': three smooth outputs of three inputs on [0, 1]^3."""
    X = np.atleast_2d(X)
    return np.column_stack([np.sin(2 * X[:, 0]) + X[:, 1] ** 2,
                            X[:, 0] * X[:, 1] + np.cos(X[:, 2]),
                            np.exp(0.5 * X[:, 2]) - 0.5 * X[:, 0]])  # fmt: skip


class Counting:
    """Real evaluator on :func:`f` that counts rows and requested OMC cells."""

    def __init__(self) -> None:
        self.rows = 0
        self.cells = 0

    def __call__(self, X: np.ndarray, names) -> np.ndarray:
        self.rows += len(X)
        self.cells += len(X) * len(names)
        return f(X)[:, [OMC.index(n) for n in names]]


@pytest.fixture(scope="module")
def doe() -> tuple[np.ndarray, np.ndarray]:
    X = sobol_design(LB, UB, 64, seed=1)
    return X, f(X)


@pytest.fixture(scope="module")
def problem(doe) -> tuple[Objective, DesignSpace]:
    _, Y = doe
    ranges = Y.max(axis=0) - Y.min(axis=0)
    return (Objective.create(f(X_TRUE)[0], names=OMC, ranges=ranges),
            DesignSpace.from_bounds(CVS, LB, UB))  # fmt: skip


def _model(doe, Y: np.ndarray) -> TrainedMetaModel:
    return fit_metamodel(doe[0], Y, CVS, OMC, kind="gp", lb=LB, ub=UB)


@pytest.fixture(scope="module")
def plain(problem):
    objective, space = problem
    ev = Counting()
    return plain_optimize(objective, space, ev, "cmaes", CMAES, seed=3), ev


def test_good_model_passes_every_check_and_halves_the_real_simulations(doe, problem, plain):
    objective, space = problem
    model = _model(doe, doe[1])
    assert model.gated == tuple(OMC)
    ev = Counting()
    res = surrogate_optimize(objective, space, model, ev, "cmaes", CMAES, seed=3)
    assert res.fallbacks == 0 and res.generations == 8
    assert all(h.mode == "surrogate" and h.tau >= 0.85 for h in res.history)
    assert all(h.top_k == 6 and h.real_full == 6 and h.real_partial == 6 for h in res.history)
    # 6 of 12 per generation + the final confirmation, vs 12 per generation + 1
    assert res.real_evaluations == 8 * 6 + 1 == ev.rows
    base, base_ev = plain
    assert base.real_evaluations == 8 * 12 + 1 == base_ev.rows
    assert res.partial_evaluations == 8 * 6  # nothing needed the simulator for them
    # one cost group per analytic OMC: group runs = OMC cells requested
    assert res.group_runs == ev.cells and base.group_runs == base_ev.cells
    # the ranking is the simulator's, so CMA-ES takes the same path as on the simulator alone
    np.testing.assert_allclose(res.best_x, base.best_x, rtol=0, atol=1e-12)
    assert res.actual_error == pytest.approx(base.actual_error, rel=1e-12)
    assert res.actual_error < 0.5 * base.history[0].best_error  # it did optimize
    assert res.metamodel_error == pytest.approx(res.actual_error, rel=1e-2)
    np.testing.assert_allclose(res.best_omc, f(res.best_x)[0], rtol=1e-12)


def test_wrong_model_that_passes_the_gate_is_caught_by_kendall_tau(doe, problem, plain):
    """A model of the mirror image of the error landscape (``t + D - (y - t)²/r``: smooth, so
    it passes k-fold CV on its own data -- as a model of the wrong setup would): its ranking
    is reversed, every generation falls back, and the run is the plain one."""
    objective, space = problem
    Y = doe[1]
    t, r = objective.targets, objective.ranges
    D = 1.2 * ((Y - t) ** 2 / r).max(axis=0)
    wrong = _model(doe, t + D - (Y - t) ** 2 / r)
    assert wrong.gated == tuple(OMC)  # the gate cannot see this
    ev = Counting()
    res = surrogate_optimize(objective, space, wrong, ev, "cmaes", CMAES, seed=3)
    assert res.fallbacks == res.generations == 8
    assert all(h.mode == "fallback" and h.tau < 0 for h in res.history)
    base, _ = plain
    assert res.real_evaluations == base.real_evaluations == ev.rows  # no saving
    assert res.actual_error == pytest.approx(base.actual_error, rel=1e-12)
    assert res.metamodel_error > 10 * res.actual_error  # what the model would have claimed


def test_a_model_claiming_perfection_never_stops_the_run(doe, problem):
    """Table IX trap: a model that predicts the targets everywhere claims Err = 0 < 1 %.
    Its errors are all tied (τ undefined) -> fallback; the fitness stop fires only on real
    errors."""
    objective, space = problem
    flat = _model(doe, np.tile(objective.targets, (doe[0].shape[0], 1)))
    assert flat.gated == ()  # constant outputs: undefined figures, rejected
    settings = {**CMAES, "target_error": 1.0, "max_generations": 4}
    res = surrogate_optimize(objective, space, flat, Counting(), "cmaes", settings, seed=3,
                             use_omc=OMC)  # fmt: skip
    assert res.metamodel_error == pytest.approx(0.0, abs=1e-9)
    assert res.actual_error > 1.0 and res.stop_reason == "max_generations"
    assert res.fallbacks == 4 and all(math.isnan(h.tau) for h in res.history)


def test_optimizer_never_sees_a_meta_error_below_a_real_one(doe, problem, plain):
    """A model that shrinks every deviation tenfold (``t + (y - t)/10``) ranks well but
    claims a tenth of the error. The rest of each generation is shifted behind the
    re-simulated best, so the optimizer's best told error is a real one and its fitness stop
    cannot fire on a claim: with the target just below the final real error the run ends on
    max_generations. (Without the shift the optimizer's best is a claim, 3.7 vs 13.7 %.)"""
    objective, space = problem
    t = objective.targets
    tenth = _model(doe, t + 0.1 * (doe[1] - t))
    res = surrogate_optimize(objective, space, tenth, Counting(), "cmaes", CMAES, seed=3)
    assert res.fallbacks == 0 and res.real_evaluations == 8 * 6 + 1
    assert res.optimizer_result.best_error == pytest.approx(res.actual_error, rel=1e-12)
    assert res.metamodel_error == pytest.approx(0.1 * res.actual_error, rel=5e-2)
    assert res.actual_error < 2.0 * plain[0].actual_error  # it optimizes as well, roughly
    strict = {**CMAES, "target_error": 0.9 * res.actual_error}
    again = surrogate_optimize(objective, space, tenth, Counting(), "cmaes", strict, seed=3)
    assert again.stop_reason == "max_generations" and again.generations == 8
    assert again.actual_error == pytest.approx(res.actual_error, rel=1e-12)


def test_nothing_gated_runs_on_the_simulator_and_refit_reselects(doe, problem, plain):
    objective, space = problem
    noisy = _model(doe, doe[1] + np.random.default_rng(0).normal(0, 0.2, doe[1].shape))
    assert noisy.gated == ()
    res = surrogate_optimize(objective, space, noisy, Counting(), "cmaes", CMAES, seed=3)
    assert all(h.mode == "real" for h in res.history) and res.fallbacks == 0
    assert res.real_evaluations == plain[0].real_evaluations
    # the mirrored model with refits: after the first fallback it is refitted on its (wrong)
    # rows plus the 12 real ones, fails the gate there, and the loop goes on the simulator
    t, r = objective.targets, objective.ranges
    Y = doe[1]
    wrong = _model(doe, t + 1.2 * ((Y - t) ** 2 / r).max(axis=0) - (Y - t) ** 2 / r)
    res = surrogate_optimize(objective, space, wrong, Counting(), "cmaes",
                             {**CMAES, "max_generations": 3}, seed=3, refit=True)  # fmt: skip
    assert [(h.mode, h.refit) for h in res.history] == [("fallback", True), ("real", False),
                                                       ("real", False)]  # fmt: skip
    assert res.refits == res.fallbacks == 1
    assert res.real_evaluations == 3 * 12 + 1


def test_input_checks(doe, problem):
    objective, space = problem
    model = _model(doe, doe[1])
    other = DesignSpace.from_bounds(["a", "b", "c"], LB, UB)
    with pytest.raises(ValueError, match="design variables"):
        surrogate_optimize(objective, other, model, Counting())
    with pytest.raises(ValueError, match="top_k_frac"):
        surrogate_optimize(objective, space, model, Counting(), top_k_frac=0.0)
    with pytest.raises(ValueError, match="use_omc"):
        surrogate_optimize(objective, space, model, Counting(), use_omc=["nope"])
    # without ranges the meta-model's DoE provides them
    bare = Objective.create(objective.targets, names=OMC)
    res = surrogate_optimize(bare, space, model, Counting(), "cmaes",
                             {**CMAES, "max_generations": 1}, seed=0)  # fmt: skip
    assert res.generations == 1 and math.isfinite(res.actual_error)


def test_on_the_simulator_with_a_real_maneuver_beside_the_surrogate_one():
    """Ramp-steer OMC from a GP, a fixed-amplitude step steer always simulated: the step steer
    runs for every design, the ramp steer only for the checked ones (counted as maneuver
    runs). With a *calibrated* step steer the ramp runs for everyone anyway (it sets the step
    amplitude), so nothing is left to the meta-model."""
    base = read_tir(MF61_TIR).to_batch()
    ramp = ("ramp_steer", {"rate_deg_s": 8, "delta_h_max_deg": 120})
    step = ("step_steer", {"delta_h_deg": 30.0})
    sur_omc = ["understeer_gradient", "ay_max"]
    model = train(base, ["ky_nom", "mu_y_nom"], sur_omc, [ramp], n=32, seed=0, kind="gp")
    assert model.gated == tuple(sur_omc)
    names = [*sur_omc, "step_yaw_gain"]
    ev = SimulatorEvaluator(base, model.cv_names, [ramp, step])
    assert ev.groups(["step_yaw_gain"]) == {"step_steer"}
    x_true = model.lb + np.array([0.3, 0.7]) * (model.ub - model.lb)
    targets = ev(x_true[None, :], names)[0]
    ranges = np.append(model.omc_ranges, abs(targets[2]) * 0.5)
    objective = Objective.create(targets, names=names, ranges=ranges)
    space = DesignSpace.from_bounds(model.cv_names, model.lb, model.ub)
    settings = {"popsize": 8, "max_generations": 4, "derivative_tol": 0.0, "target_error": 0.0}
    before = ev.maneuver_runs
    res = surrogate_optimize(objective, space, model, ev, "cmaes", settings, seed=1)
    assert res.surrogate_omc == tuple(sur_omc)
    assert res.group_runs == ev.maneuver_runs - before
    k, n_sur, n_fb = 6, sum(h.mode == "surrogate" for h in res.history), res.fallbacks
    assert n_sur + n_fb == 4 and n_sur >= 3
    # step steer: 8 per generation; ramp steer: k (surrogate) or 8 (fallback); final: 2
    assert res.group_runs == 4 * 8 + n_sur * k + n_fb * 8 + 2
    assert res.partial_evaluations == n_sur * (8 - k)
    assert res.actual_error < res.history[0].best_error
    # the claim is off by the model's error on two OMC (gate: RMSE <= 3 % of range each);
    # measured 4.06 vs 3.59 %
    assert res.metamodel_error != res.actual_error
    assert abs(res.metamodel_error - res.actual_error) < 1.0
    # the calibrated step steer needs the ramp: every OMC comes from the simulator
    calibrated = SimulatorEvaluator(base, model.cv_names, [ramp, "step_steer"])
    assert calibrated.groups(["step_yaw_gain"]) == {"ramp_steer", "step_steer"}
    res = surrogate_optimize(objective, space, model, calibrated, "cmaes",
                             {**settings, "max_generations": 1}, seed=1)  # fmt: skip
    assert res.surrogate_omc == () and res.history[0].mode == "real"
