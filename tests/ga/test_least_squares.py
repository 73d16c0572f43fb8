"""The least-squares strategy (ga.least_squares): convergence where the targets are reachable,
bounds, exact resume, and bad input. References are the problems' known solutions."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ga.base import DesignSpace, Objective
from ga.factory import make_optimizer, needs_objective, optimizer_from_json
from ga.least_squares import LeastSquaresOptimizer

SPACE = DesignSpace.from_bounds(["a", "b", "c", "d"], [0.0, -1.0, 10.0, 0.5], [1.0, 1.0, 20.0, 0.7])
X_STAR = np.array([0.3, 0.25, 17.0, 0.55])


def curved(x: np.ndarray) -> np.ndarray:
    """Six smooth, coupled criteria of four variables (zero residual at ``X_STAR``)."""
    a, b, c, d = x.T
    return np.stack([a**2 + b, a * b * c, np.sin(b) + d, np.exp(d) * a, c / 10 + d**2,
                     a - b + 0.1 * c], axis=1)  # fmt: skip


def _objective(f=curved, x_star=X_STAR) -> Objective:
    return Objective.create(targets=f(x_star[None])[0])


def _run(opt, f=curved, asked: list | None = None, restore: bool = False):
    while not opt.done:
        if restore:
            opt = optimizer_from_json(json.loads(opt.to_json()))
        x = opt.ask()
        if asked is not None:
            asked.append(x)
        if restore:
            opt = optimizer_from_json(json.loads(opt.to_json()))
            np.testing.assert_array_equal(opt.ask(), x)  # the pending batch survives
        opt.tell(omc=f(x))
    return opt


@pytest.mark.parametrize("norm", ["l1", "l2"])
def test_recovers_the_solution_of_a_reachable_nonlinear_problem(norm):
    """From a Sobol' start the zero-residual solution is found to 1e-6 of each box width in
    a few dozen generations, for five seeds; each generation is one batch of designs."""
    width = SPACE.ub - SPACE.lb
    for seed in range(5):
        opt = _run(make_optimizer("lsq", SPACE, _objective(),
                                  {"target_error": 1e-6, "norm": norm}, seed))  # fmt: skip
        r = opt.result()
        assert r.stop_reason == "fitness" and r.best_error < 1e-6, (seed, r.best_error)
        assert np.all(np.abs(r.best_x - X_STAR) < 1e-6 * width), (seed, r.best_x)
        assert r.generations < 60, r.generations
        assert r.evaluations == sum(h.population for h in r.history)
        np.testing.assert_allclose(r.best_omc, curved(r.best_x[None])[0], rtol=1e-12)
        best = [h.best_error for h in r.history]
        assert best == sorted(best, reverse=True)


def test_far_fewer_simulations_than_cmaes_on_the_same_problem():
    """The point of the strategy (ADR 0014): to Err < 0.01 %, an order of magnitude fewer
    evaluations than CMA-ES (same objective, ranges measured on each one's first batch)."""
    n = {}
    for strategy in ("lsq", "cmaes"):
        opt = _run(make_optimizer(strategy, SPACE, _objective(),
                                  {"target_error": 1e-2, "derivative_tol": 0.0,
                                   "max_generations": 2000}, 0))  # fmt: skip
        assert opt.result().stop_reason == "fitness", strategy
        n[strategy] = opt.result().evaluations
    assert 5 * n["lsq"] < n["cmaes"], n


def test_an_unreachable_target_ends_on_the_bound_it_pushes_against():
    """OMC = x with target a = 1.4 beyond ub = 1: the run ends with a on its bound (held by
    the active set) and the other three at their targets; every asked design is inside."""
    target = np.array([1.4, 0.25, 17.0, 0.55])
    asked: list = []
    opt = _run(make_optimizer("lsq", SPACE, Objective.create(targets=target),
                              {"target_error": 0.0}, 1), f=lambda x: x, asked=asked)  # fmt: skip
    x = np.concatenate(asked)
    assert np.all(x >= SPACE.lb) and np.all(x <= SPACE.ub)
    r = opt.result()
    assert r.best_x[0] == SPACE.ub[0]
    np.testing.assert_allclose(r.best_x[1:], target[1:], atol=1e-9 * 20)
    assert opt.stop_reason in ("lsq:stalled", "lsq:xtol", "lsq:gtol", "max_generations")


def test_json_round_trip_after_every_ask_and_every_tell_is_bit_identical():
    settings = {"target_error": 0.0, "max_generations": 30}
    ref_asked: list = []
    ref = _run(make_optimizer("lsq", SPACE, _objective(), settings, 3), asked=ref_asked)
    asked: list = []
    opt = _run(make_optimizer("lsq", SPACE, _objective(), settings, 3), asked=asked,
               restore=True)  # fmt: skip
    assert len(asked) == len(ref_asked)
    for a, b in zip(asked, ref_asked, strict=True):
        np.testing.assert_array_equal(a, b)
    assert opt.result().to_dict() == ref.result().to_dict()


def test_missing_criteria_get_a_large_residual_and_the_state_stays_strict_json():
    opt = make_optimizer("lsq", SPACE, _objective(), {}, 0)
    x = opt.ask()
    omc = curved(x)
    omc[1:, 2] = np.nan  # all but the first design miss a criterion
    opt.tell(omc=omc)
    assert opt.result().best_x.tolist() == x[0].tolist()  # the complete one is the centre
    np.testing.assert_allclose(opt.u_c, (x[0] - SPACE.lb) / (SPACE.ub - SPACE.lb), rtol=1e-12)
    x2 = opt.ask()
    opt.tell(omc=np.full((len(x2), 6), np.nan))  # a whole Jacobian batch failed
    assert not opt.done
    json.loads(opt.to_json(), parse_constant=lambda c: pytest.fail(f"constant {c}"))
    assert np.all(np.isfinite(opt.jac))


def test_needs_the_objective_and_the_omc():
    assert needs_objective("lsq") and not needs_objective("cmaes")
    opt = LeastSquaresOptimizer(SPACE, None)
    opt.ask()
    with pytest.raises(ValueError, match="objective and the OMC"):
        opt.tell(omc=np.zeros((24, 6)))
    opt = LeastSquaresOptimizer(SPACE, _objective())
    x = opt.ask()
    with pytest.raises(ValueError, match="objective and the OMC"):
        opt.tell(fitness=np.zeros(len(x)))
    with pytest.raises(ValueError, match=r"settings\.fd_step"):
        LeastSquaresOptimizer(SPACE, _objective(), {"fd_step": 0.5})
    with pytest.raises(ValueError, match=r"settings\.simplex"):
        LeastSquaresOptimizer(SPACE, _objective(), {"simplex": 1})


def test_assistance_hooks_start_centre_and_refresh():
    """``use_initial_designs`` makes given designs generation 0 (its best the centre, with its
    told OMC), ``refresh_jacobian`` after a failed step asks the same centre's Jacobian again
    with the damping just tried, and both survive the JSON state; misuse is named."""
    opt = LeastSquaresOptimizer(SPACE, _objective(), {"target_error": 0.0}, 0)
    with pytest.raises(RuntimeError, match="centre"):
        opt.centre()
    with pytest.raises(ValueError, match="designs"):
        opt.use_initial_designs(np.zeros((2, 3)))
    X0 = SPACE.from_unit(np.random.default_rng(0).random((8, SPACE.dim)))
    opt.use_initial_designs(X0)
    np.testing.assert_allclose(opt.ask(), X0, rtol=1e-12)
    opt.tell(omc=curved(X0))
    best = int(np.argmin(_objective().with_ranges_from(curved(X0)).error(curved(X0))))
    x_c, o_c = opt.centre()
    np.testing.assert_allclose(x_c, X0[best], rtol=1e-12)
    np.testing.assert_array_equal(o_c, curved(X0)[best])
    with pytest.raises(RuntimeError, match="generation 0"):
        opt.use_initial_designs(X0)
    with pytest.raises(RuntimeError, match="failed"):
        opt.refresh_jacobian()
    J = opt.ask()
    opt.tell(omc=curved(J))  # the Jacobian
    lam = opt.lam
    steps = opt.ask()
    bad = np.full((len(steps), 6), 1e6)  # every candidate far worse: the step fails
    opt.tell(omc=bad)
    assert opt.step_failed and opt.phase == "step" and opt.lam > lam
    opt = optimizer_from_json(json.loads(opt.to_json()))
    opt.refresh_jacobian()
    assert opt.phase == "jacobian" and opt.lam == lam
    np.testing.assert_allclose(opt.ask(), J, rtol=1e-12)  # the same centre's designs


SPACE_1D = DesignSpace.from_bounds(["x"], [0.0], [1.0])


def two_wells(x: np.ndarray) -> np.ndarray:
    """One criterion ``r = (x − 0.8)² ((x − 0.2)² + 0.01)`` with the target 0: the global
    minimum r = 0 at x = 0.8, a local one r ≈ 0.0035 at x ≈ 0.218 (the root of
    2x² − 1.4x + 0.21 = 0 below 0.35), a ridge at x ≈ 0.482 between them."""
    u = x[:, 0]
    return ((u - 0.8) ** 2 * ((u - 0.2) ** 2 + 0.01))[:, None]


def _seed_starting_in_the_local_well(n: int = 4) -> int:
    for seed in range(200):
        opt = make_optimizer("lsq", SPACE_1D, Objective.create([0.0]), {"init_samples": n}, seed)
        x = opt.ask()
        if x[np.argmin(np.abs(two_wells(x)[:, 0])), 0] < 0.45:
            return seed
    raise AssertionError("no seed starts in the local well")


def test_restarts_leave_a_local_minimum_and_resume_exactly():
    """Without restarts the run stalls in the local well; with them a later start reaches
    the global minimum; the state round-trips through JSON after every step."""
    seed = _seed_starting_in_the_local_well()
    base = {"init_samples": 4, "max_generations": 400, "target_error": 1e-3}
    one = _run(make_optimizer("lsq", SPACE_1D, Objective.create([0.0]), base, seed),
               f=two_wells)  # fmt: skip
    assert one.stop_reason == "lsq:stalled" and one.best_x[0] < 0.45
    more = {**base, "restarts": 3}
    multi = _run(make_optimizer("lsq", SPACE_1D, Objective.create([0.0]), more, seed),
                 f=two_wells)  # fmt: skip
    assert multi.best_error <= 1e-3 and abs(multi.best_x[0] - 0.8) < 1e-2
    again = _run(make_optimizer("lsq", SPACE_1D, Objective.create([0.0]), more, seed),
                 f=two_wells, restore=True)  # fmt: skip
    assert again.result().to_dict() == multi.result().to_dict()


def test_step_and_gradient_tolerances_end_a_converged_run():
    """The step tolerance: on the reachable problem with the fitness criterion off, an
    accepted step below ``xtol`` ends the run (with it off the same run goes on to the
    stall). The gradient tolerance: two criteria of one variable with targets 0.3 and 0.6
    (no zero residual; Σ r² is least at 0.45 with a merit of 2 · 0.15² · 100²) end by
    ``lsq:gtol`` at that minimum."""
    s = {"target_error": 0.0, "max_generations": 400}
    ended = _run(make_optimizer("lsq", SPACE, _objective(), {**s, "xtol": 1e-3}, 0))
    assert ended.stop_reason == "lsq:xtol", ended.stop_reason
    off = _run(make_optimizer("lsq", SPACE, _objective(), {**s, "xtol": 0.0, "gtol": 0.0}, 0))
    assert off.stop_reason in ("lsq:stalled", "max_generations")
    assert off.result().generations > ended.result().generations
    line = DesignSpace.from_bounds(["a"], [0.0], [1.0])
    obj = Objective.create(targets=[0.3, 0.6], ranges=[1.0, 1.0])
    opt = _run(make_optimizer("lsq", line, obj, {**s, "norm": "l2", "xtol": 0.0,
                                                 "gtol": 1e-3}, 0),
               f=lambda x: np.hstack([x, x]))  # fmt: skip
    assert opt.stop_reason == "lsq:gtol", opt.stop_reason
    assert abs(opt.centre()[0][0] - 0.45) < 1e-3  # (Err, the l1 sum, is flat on [0.3, 0.6])


def test_the_progress_tolerance_ends_a_start_that_no_longer_gains():
    """``ftol``: a start ends (``lsq:ftol``) once its centre's merit fell by less than the
    fraction ``ftol`` over the last ``ftol_window`` accepted steps — checked on the recorded
    merits. OMC = x with a target beyond the upper bound (the merit levels off at the
    bound's residual); with ``restarts`` the next start follows and its record begins
    afresh."""
    target = np.array([1.4, 0.25, 17.0, 0.55])
    s = {"target_error": 0.0, "max_generations": 400, "ftol": 0.01, "ftol_window": 2,
         "xtol": 0.0, "gtol": 0.0}  # fmt: skip

    def run(settings):
        return _run(make_optimizer("lsq", SPACE, Objective.create(targets=target), settings, 1),
                    f=lambda x: x)  # fmt: skip

    opt = run(s)
    assert opt.stop_reason == "lsq:ftol", opt.stop_reason
    m = opt.merits
    assert len(m) > 2 and m[-3] - m[-1] < 0.01 * m[-3]
    assert all(m[i] - m[i + 2] >= 0.01 * m[i] for i in range(len(m) - 3))  # not earlier
    assert opt.result().best_x[0] == SPACE.ub[0]
    again = run({**s, "restarts": 1})
    assert again.stop_reason == "lsq:ftol" and again.next_start == 2
    assert again.result().evaluations > opt.result().evaluations


def test_broyden_updates_satisfy_the_secant_condition_and_keep_a_linear_jacobian():
    """``jacobian="broyden"``: an accepted step ``δ`` updates ``J`` so that ``J δ`` equals
    the residual change it caused (Broyden's secant condition) while ``J`` is unchanged on
    directions orthogonal to ``δ``; on linear criteria (an exact difference Jacobian) the
    update is zero, so one Jacobian generation serves the whole run."""
    opt = make_optimizer("lsq", SPACE, _objective(), {"jacobian": "broyden",
                                                      "target_error": 0.0}, 0)  # fmt: skip
    opt.tell(omc=curved(opt.ask()))
    opt.tell(omc=curved(opt.ask()))  # the difference Jacobian
    J0, u0, r0 = opt.jac.copy(), opt.u_c.copy(), opt.r_c.copy()
    opt.tell(omc=curved(opt.ask()))  # a step: accepted from this sample's best design
    assert not opt.step_failed and opt.phase == "step" and not opt.jac_fresh
    delta = opt.u_c - u0
    np.testing.assert_allclose(opt.jac @ delta, opt.r_c - r0, rtol=1e-10, atol=1e-10)
    ortho = np.linalg.svd(delta[None, :])[2][1:]  # a basis of the complement of δ
    np.testing.assert_allclose(opt.jac @ ortho.T, J0 @ ortho.T, rtol=1e-10, atol=1e-10)

    A = np.random.default_rng(4).normal(size=(6, 4))
    lin = Objective.create(targets=A @ X_STAR)
    seen = []
    opt = make_optimizer("lsq", SPACE, lin, {"jacobian": "broyden", "target_error": 1e-6}, 0)
    while not opt.done:
        seen.append(opt.phase)
        opt.tell(omc=opt.ask() @ A.T)
    assert opt.stop_reason == "fitness" and seen.count("jacobian") == 1, seen


def test_broyden_reaches_the_solution_with_fewer_simulations_and_resumes_exactly():
    """The secant version (Madsen, Nielsen & Tingleff 2004, §3.4) finds the zero-residual
    solution as the difference version does, in fewer evaluations summed over eight seeds
    (a step costs ``candidates`` simulations, a Jacobian ``d``); a step that fails with an
    updated Jacobian differences it afresh at the same centre with the same damping; the
    JSON state round-trips bit-identically."""
    width, used = SPACE.ub - SPACE.lb, {}
    for jac in ("differences", "broyden"):
        used[jac] = 0
        for seed in range(8):
            opt = _run(make_optimizer("lsq", SPACE, _objective(),
                                      {"target_error": 1e-6, "jacobian": jac}, seed))  # fmt: skip
            r = opt.result()
            assert r.stop_reason == "fitness", (jac, seed, r.stop_reason)
            assert np.all(np.abs(r.best_x - X_STAR) < 1e-6 * width), (jac, seed)
            used[jac] += r.evaluations
    assert used["broyden"] < used["differences"], used

    opt = make_optimizer("lsq", SPACE, _objective(), {"jacobian": "broyden",
                                                      "target_error": 0.0}, 0)  # fmt: skip
    for _ in range(3):  # start, Jacobian, an accepted step: the Jacobian is now a secant one
        opt.tell(omc=curved(opt.ask()))
    assert not opt.jac_fresh and opt.phase == "step"
    lam, centre = opt.lam, opt.u_c.copy()
    opt.tell(omc=np.full((len(opt.ask()), 6), 1e6))  # the step fails
    assert opt.step_failed and opt.phase == "jacobian" and opt.lam == lam
    np.testing.assert_array_equal(opt.u_c, centre)
    opt.refresh_jacobian()  # what an assisted job calls after a failed step: already pending
    assert opt.phase == "jacobian" and opt.lam == lam

    s = {"target_error": 0.0, "max_generations": 30, "jacobian": "broyden"}
    ref_asked: list = []
    ref = _run(make_optimizer("lsq", SPACE, _objective(), s, 3), asked=ref_asked)
    asked: list = []
    again = _run(make_optimizer("lsq", SPACE, _objective(), s, 3), asked=asked, restore=True)
    assert len(asked) == len(ref_asked)
    for a, b in zip(asked, ref_asked, strict=True):
        np.testing.assert_array_equal(a, b)
    assert again.result().to_dict() == ref.result().to_dict()
