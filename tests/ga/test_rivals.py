"""Rival strategies CMA-ES and DE: convergence, search quality, bounds, resume, stops, settings."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import qmc

from ga import DesignSpace, Objective, SettingsError, make_optimizer, optimizer_from_json
from ga.cmaes import CMAESOptimizer
from ga.differential_evolution import DEOptimizer, reflect, trial_vectors
from ga.stopping import json_floats, unjson_floats

#: (strategy, extra settings) of every rival configuration under test
RIVALS = [("cmaes", {}), ("de", {}), ("de", {"variant": "best/1/bin"})]
IDS = ["cmaes", "de-rand", "de-best"]
CLASSES = {"cmaes": CMAESOptimizer, "de": DEOptimizer}
#: stop criteria off except max_generations (target 0 and tolerance 0 never fire for f >= 0)
FIXED_BUDGET = {"target_error": 0.0, "derivative_tol": 0.0}

D = 10
BOX = DesignSpace.from_bounds([f"x{i}" for i in range(D)], -5.12 * np.ones(D), 5.12 * np.ones(D))
#: a box of mixed units and scales: the fake-OMC problem (OMC = x, targets inside the box)
SPACE = DesignSpace.from_bounds(["a", "b", "c", "d"], [0.0, -1.0, 10.0, 0.5], [1.0, 1.0, 20.0, 0.7])
TARGET = np.array([0.3, 0.25, 17.0, 0.55])


def fake_omc_objective() -> Objective:
    """Err = Σ |x − target| / range · 100, ranges measured on the first told batch."""
    return Objective.create(targets=TARGET, names=SPACE.names)


def rastrigin(x: np.ndarray, shift: np.ndarray) -> np.ndarray:
    z = x - shift
    return 10 * x.shape[1] + (z**2 - 10 * np.cos(2 * np.pi * z)).sum(axis=1)


def ackley(x: np.ndarray, shift: np.ndarray) -> np.ndarray:
    z, d = x - shift, x.shape[1]
    return (
        -20 * np.exp(-0.2 * np.sqrt((z**2).sum(axis=1) / d))
        - np.exp(np.cos(2 * np.pi * z).sum(axis=1) / d)
        + 20
        + np.e
    )


def run(opt, f=None, stop_after: int | None = None, asked: list | None = None):
    """Drive ``opt`` until done (or ``stop_after`` tells): ``tell(fitness=f(x))``, or the fake
    OMC ``tell(omc=x)`` if ``f`` is None; asked batches are appended to ``asked``."""
    n = 0
    while not opt.done and (stop_after is None or n < stop_after):
        x = opt.ask()
        if asked is not None:
            asked.append(x)
        opt.tell(omc=x) if f is None else opt.tell(fitness=f(x))
        n += 1
    return opt


def restore(opt):
    """A new optimizer from the JSON text of ``opt`` (through the factory)."""
    return optimizer_from_json(json.loads(opt.to_json()))


def without_clock(state: dict) -> dict:
    return {k: v for k, v in state.items() if k != "elapsed_s"}


# ---------------------------------------------------------------------------- convergence
@pytest.mark.parametrize(("strategy", "extra"), RIVALS, ids=IDS)
def test_reaches_one_percent_error_on_the_fake_omc_problem(strategy, extra):
    # the derivative criterion is off: with the GA's default (0.05 % over 4 generations) the
    # rivals' best-so-far plateaus stop most runs early (measured numbers in the report)
    for seed in range(5):
        opt = run(make_optimizer(strategy, SPACE, fake_omc_objective(),
                                 {**extra, "derivative_tol": 0.0}, seed=seed))  # fmt: skip
        r = opt.result()
        assert r.stop_reason == "fitness" and r.best_error < 1.0, (seed, r.best_error)
        assert r.generations < 100 and r.evaluations == sum(h.population for h in r.history)
        width = SPACE.ub - SPACE.lb
        assert np.all(np.abs(r.best_x - TARGET) < 0.01 * width), "each variable within 1 %"
        np.testing.assert_array_equal(r.best_omc, r.best_x)  # the told OMC of the best design
        best = [h.best_error for h in r.history]
        assert best == sorted(best, reverse=True), "best-so-far is monotone"


# ---------------------------------------------------------------------------- search quality
@pytest.mark.parametrize("f", [rastrigin, ackley], ids=["rastrigin", "ackley"])
@pytest.mark.parametrize(("strategy", "extra"), RIVALS, ids=IDS)
def test_beats_random_search_of_the_same_budget_on_most_seeds(strategy, extra, f):
    """10-D, optimum shifted off the box centre; 100 generations (CMA-ES λ = 10: 1,000
    evaluations; DE NP = 100: 10,000); random search gets the same number of evaluations."""
    wins = 0
    fixed = {**FIXED_BUDGET, **({"tolfun_rel": 0.0} if strategy == "cmaes" else {})}  # no stop
    for seed in range(10):
        shift = np.random.default_rng(1000 + seed).uniform(-2, 2, D)
        opt = run(make_optimizer(strategy, BOX, settings={**extra, **fixed}, seed=seed),
                  lambda x, s=shift: f(x, s))  # fmt: skip
        r = opt.result()
        assert r.stop_reason == "max_generations" and r.generations == 100
        x = np.random.default_rng(500 + seed).uniform(BOX.lb, BOX.ub, (r.evaluations, D))
        wins += r.best_error < f(x, shift).min()
    assert wins >= 8, f"{wins}/10 seeds beat random search"


# ---------------------------------------------------------------------------- bounds
@pytest.mark.parametrize(("strategy", "extra"), RIVALS, ids=IDS)
def test_asked_points_stay_inside_the_bounds_with_the_optimum_on_a_corner(strategy, extra):
    space = DesignSpace.from_bounds(["p", "q", "r"], [-3.0, 100.0, 1e-3], [7.0, 250.0, 2e-3])
    width = space.ub - space.lb

    def to_corner(x):  # >= 0, zero at the upper corner: pushes every variable onto its bound
        return ((space.ub - x) / width).sum(axis=1)

    asked = []
    s = {**extra, **FIXED_BUDGET, "max_generations": 60}
    opt = run(make_optimizer(strategy, space, settings=s, seed=2), to_corner, asked=asked)
    x = np.concatenate(asked)
    assert x.shape[1] == 3 and np.all(x >= space.lb) and np.all(x <= space.ub)
    assert np.all(opt.result().best_x > space.ub - 0.01 * width), "searched right up to the face"


def test_de_reflection_mirrors_at_the_faces_and_leaves_the_inside_alone():
    u = np.array([-0.3, 1.2, 2.5, -1.75, 0.0, 1.0, 0.1, 1 - 1e-17])
    np.testing.assert_allclose(reflect(u), [0.3, 0.8, 0.5, 0.25, 0.0, 1.0, 0.1, 1.0], atol=1e-15)
    inside = np.random.default_rng(0).random(1000)
    np.testing.assert_array_equal(reflect(inside), inside)  # bit-for-bit, no round trip


# ---------------------------------------------------------------------------- DE operators
def test_de_rand_1_picks_three_distinct_others_and_crosses_binomially():
    n, gens = 6, 400
    pop = 0.25 + 0.25 * np.eye(n)  # individual k is marked by its coordinate k
    seen = np.zeros((n, n), dtype=int)
    for g in range(gens):
        t = trial_vectors(pop, np.zeros(n), 0.5, 1.0, "rand/1/bin", np.random.default_rng(g))
        # CR = 1: the mutant x_r1 + F (x_r2 − x_r3) marks r1 by 0.5, r2 by 0.375, r3 by 0.125
        for mark in (0.5, 0.375, 0.125):
            assert np.all((t == mark).sum(axis=1) == 1)
        r1 = np.argmax(t == 0.5, axis=1)
        assert np.all(np.diag(t) == 0.25), "r1, r2, r3 differ from i"
        seen[np.arange(n), r1] += 1
    off = seen[~np.eye(n, dtype=bool)]
    assert off.min() > 0.6 * gens / (n - 1), "r1 uniform over the others"
    # binomial crossover: CR = 0 takes exactly one coordinate (j_rand) from the mutant, CR = 1 all
    rng = np.random.default_rng(9)
    pop, errors = rng.random((20, 5)), rng.random(20)
    for cr, changed in ((0.0, 1), (1.0, 5)):
        t = trial_vectors(pop, errors, 0.5, cr, "rand/1/bin", np.random.default_rng(1))
        assert np.all((t != pop).sum(axis=1) == changed)


def test_de_best_1_builds_on_the_best_individual():
    n = 8
    pop = 0.25 + 0.25 * np.eye(n)
    errors = np.arange(n, dtype=float)[::-1]  # individual n-1 is the best
    for g in range(50):
        t = trial_vectors(pop, errors, 0.5, 1.0, "best/1/bin", np.random.default_rng(g))
        assert np.all(t[:, n - 1] >= 0.375), "base vector is x_best"


def test_de_generation_zero_is_the_scrambled_sobol_prefix_and_popsize_default():
    opt = DEOptimizer(BOX, seed=11)
    x = opt.ask()
    u = qmc.Sobol(D, scramble=True, rng=np.random.default_rng([11, 0])).random_base2(7)[:100]
    np.testing.assert_array_equal(x, BOX.lb + u * (BOX.ub - BOX.lb))
    assert qmc.discrepancy(u) < qmc.discrepancy(np.random.default_rng(0).random((100, D)))
    sizes = {}
    for d in (1, 3, 12, 13, 40):
        space = DesignSpace.from_bounds([f"v{i}" for i in range(d)], np.zeros(d), np.ones(d))
        sizes[d] = DEOptimizer(space).settings.popsize
    assert sizes == {1: 10, 3: 30, 12: 120, 13: 120, 40: 120}  # min(10 d, 120)
    assert DEOptimizer(BOX, settings={"popsize": 7}).ask().shape == (7, D)


# ---------------------------------------------------------------------------- CMA-ES specifics
def test_cmaes_starts_at_the_centre_or_x0_with_sigma0_in_normalised_units():
    space = DesignSpace.from_bounds(["small", "large"], [0.0, -5e3], [1e-3, 5e3])
    width = space.ub - space.lb
    assert CMAESOptimizer(space).settings.popsize == 6  # pycma's 4 + ⌊3 ln 2⌋
    assert CMAESOptimizer(BOX).settings.popsize == 10
    x = CMAESOptimizer(space, settings={"sigma0": 1e-6}).ask()
    assert np.all(np.abs(x - (space.lb + 0.5 * width)) < 1e-5 * width)
    x0 = [2e-4, 4e3]
    x = CMAESOptimizer(space, settings={"sigma0": 1e-6, "x0": x0}).ask()
    assert np.all(np.abs(x - x0) < 1e-5 * width)
    # sigma0 = 0.25 of each box width alike, although the widths differ by 10^7
    x = CMAESOptimizer(space, settings={"popsize": 4000}, seed=1).ask()
    u = (x - space.lb) / width
    np.testing.assert_allclose(u.mean(axis=0), 0.5, atol=0.02)
    assert np.all((u.std(axis=0) > 0.2) & (u.std(axis=0) < 0.27))


@pytest.mark.parametrize("strategy", ["cmaes", "de"])
def test_no_global_random_state_used_and_no_files_written(strategy, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.random.seed(123)  # noqa: NPY002 - the legacy global state is what must stay untouched
    before = np.random.get_state()  # noqa: NPY002
    run(make_optimizer(strategy, SPACE, fake_omc_objective(), {"max_generations": 10}, seed=4))
    after = np.random.get_state()  # noqa: NPY002
    assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))
    assert list(tmp_path.iterdir()) == []  # pycma's outcmaes/ logging is off


def test_cmaes_replay_that_diverges_is_an_error_not_a_different_run():
    opt = run(CMAESOptimizer(SPACE, fake_omc_objective()), stop_after=3)
    state = json.loads(opt.to_json())
    state["ask_digest"] = "0" * 64
    with pytest.raises(ValueError, match="does not reproduce"):
        CMAESOptimizer.from_state(state)
    with pytest.raises(ValueError, match="'cmaes' state"):
        DEOptimizer.from_state(json.loads(opt.to_json()))


# ---------------------------------------------------------------------------- exact resume
RESUME = {**FIXED_BUDGET, "max_generations": 25}
REFERENCE: dict = {}


def _uninterrupted(strategy: str, extra: dict, seed: int):
    key = (strategy, json.dumps(extra), seed)
    if key not in REFERENCE:
        asked: list = []
        opt = run(make_optimizer(strategy, SPACE, fake_omc_objective(), {**extra, **RESUME},
                                 seed=seed), asked=asked)  # fmt: skip
        REFERENCE[key] = opt, asked
    return REFERENCE[key]


def _assert_same_run(opt, asked, ref, ref_asked):
    assert len(asked) == len(ref_asked)
    for a, b in zip(asked, ref_asked, strict=True):
        np.testing.assert_array_equal(a, b)
    assert opt.result().to_dict() == ref.result().to_dict()  # exact floats, full history
    assert without_clock(opt.state()) == without_clock(ref.state())


@pytest.mark.parametrize(("strategy", "extra"), RIVALS, ids=IDS)
def test_json_round_trip_after_every_ask_and_every_tell_is_bit_identical(strategy, extra):
    ref, ref_asked = _uninterrupted(strategy, extra, 3)
    opt = make_optimizer(strategy, SPACE, fake_omc_objective(), {**extra, **RESUME}, seed=3)
    asked = []
    while not opt.done:
        opt = restore(opt)
        x = opt.ask()
        asked.append(x)
        opt = restore(opt)
        np.testing.assert_array_equal(opt.ask(), x)  # the pending batch survives
        opt.tell(omc=x)
    _assert_same_run(restore(opt), asked, ref, ref_asked)


@settings(max_examples=12, deadline=None)
@given(
    rival=st.sampled_from(RIVALS),
    seed=st.sampled_from([0, 7]),
    stop=st.integers(0, 25),
    after_ask=st.booleans(),
)
def test_interrupted_at_a_random_point_and_resumed_is_bit_identical(rival, seed, stop, after_ask):
    strategy, extra = rival
    ref, ref_asked = _uninterrupted(strategy, extra, seed)
    asked: list = []
    opt = make_optimizer(strategy, SPACE, fake_omc_objective(), {**extra, **RESUME}, seed=seed)
    run(opt, stop_after=stop, asked=asked)
    if after_ask and not opt.done:
        asked.append(opt.ask())
        text = opt.to_json()
        opt = type(opt).from_state(json.loads(text))
        opt.tell(omc=asked[-1])
    else:
        opt = type(opt).from_state(json.loads(opt.to_json()))
    run(opt, asked=asked)
    _assert_same_run(opt, asked, ref, ref_asked)


@pytest.mark.parametrize("strategy", ["cmaes", "de"])
def test_state_is_strict_json_with_missing_and_failed_results(strategy):
    opt = make_optimizer(strategy, SPACE, fake_omc_objective(), seed=0)
    x = opt.ask()
    omc = x.copy()
    omc[0, 3] = np.inf  # one criterion missing in the first design ...
    omc[1:, 1:3] = np.nan  # ... two in all others: the first is the best, with an inf OMC
    opt.tell(omc=omc)
    best = opt.result()
    assert 1e6 < best.best_error < 1.1e6 and best.best_omc[3] == np.inf
    fail = np.full(len(opt.ask()), np.nan)  # a whole generation of failed simulations
    fail[0] = -np.inf
    opt.tell(fitness=fail, omc=np.full((fail.size, 4), np.nan))
    assert not opt.done and opt.history[-1].best_error == best.best_error
    text = opt.to_json()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    again = restore(opt)
    assert again.result().to_dict() == opt.result().to_dict()  # inf restored as inf
    np.testing.assert_array_equal(again.ask(), opt.ask())


def test_non_finite_floats_round_trip_through_strict_json():
    a = np.array([[1.5, np.nan, np.inf], [-np.inf, -0.0, 1e-300]])
    text = json.dumps(json_floats(a), allow_nan=False)
    back = unjson_floats(json.loads(text))
    np.testing.assert_array_equal(back, a)
    assert np.signbit(back[1, 1])


# ---------------------------------------------------------------------------- stop criteria
@pytest.mark.parametrize(("strategy", "extra"), RIVALS, ids=IDS)
def test_each_stop_criterion_fires_and_is_reported(strategy, extra):
    def make(s, objective=None):
        return make_optimizer(strategy, SPACE, objective, {**extra, **s}, seed=1)

    fit = run(make({"target_error": 20.0, "derivative_tol": 0.0}, fake_omc_objective()))
    r = fit.result()
    assert r.stop_reason == "fitness" and r.best_error < 20.0
    assert all(h.best_error >= 20.0 for h in r.history[:-1]), "fires at the first crossing"

    flat = run(make({"derivative_window": 3, "derivative_tol": 0.05}),
               lambda x: np.full(x.shape[0], 5.0))  # fmt: skip
    assert flat.result().stop_reason == "derivative" and flat.result().generations == 4

    def slow(x):  # improves by 0.01 per generation < derivative_tol 0.05 over 4 generations
        slow.g = getattr(slow, "g", 0) + 1
        return np.full(x.shape[0], 100.0 - 0.01 * slow.g)

    assert run(make({"derivative_tol": 0.05}), slow).result().stop_reason == "derivative"

    gens = run(make({**FIXED_BUDGET, "max_generations": 7}), lambda x: ((x - TARGET) ** 2).sum(1))
    assert gens.result().stop_reason == "max_generations" and gens.result().generations == 7

    wall = make({**FIXED_BUDGET, "max_wall_s": 0.01})
    x = wall.ask()
    time.sleep(0.02)
    wall.tell(omc=x, fitness=np.ones(len(x)))
    assert wall.done and wall.result().stop_reason == "max_wall_s"
    assert wall.result().generations == 1
    with pytest.raises(RuntimeError, match="stopped"):
        wall.ask()
    with pytest.raises(RuntimeError, match="nothing was asked"):
        make({}).tell(fitness=[1.0])


def test_cmaes_reports_its_own_degeneracy_stop():
    # stop criteria off: the sphere converges until pycma's step size vanishes (tolx)
    opt = run(CMAESOptimizer(SPACE, settings={**FIXED_BUDGET, "max_generations": 3000,
                                              "tolx": 1e-11, "tolfun_rel": 0.0}),
              lambda x: (((x - TARGET) / (SPACE.ub - SPACE.lb)) ** 2).sum(1))  # fmt: skip
    r = opt.result()
    assert r.stop_reason.startswith("cma:tol") and r.generations < 3000 and r.best_error < 1e-15


def test_cmaes_stops_on_its_own_stagnation_rule_not_the_ga_s_derivative_one():
    """CMA-ES's defaults: the GA's derivative criterion is off, so a run that improves slowly
    (0.01 % per generation, below the GA's 0.05 % over 4 generations) goes on; a flat error
    stops by ``cma:tolfun`` once the history window 10 + ⌈30 d/λ⌉ has passed."""
    from ga.cmaes import CMAESSettings

    s = CMAESSettings()
    assert s.derivative_tol == 0.0
    lam = 4 + int(3 * math.log(SPACE.dim))
    window = 10 + math.ceil(30 * SPACE.dim / lam)
    assert CMAESOptimizer(SPACE).history_window == window

    def slow(x):
        slow.g = getattr(slow, "g", 0) + 1
        return np.full(x.shape[0], 100.0 - 0.01 * slow.g)

    r = run(CMAESOptimizer(SPACE, settings={"max_generations": 60}, seed=0), slow).result()
    # 0.25 over the window is more than 1e-3 · 100: no stagnation
    assert r.stop_reason == "max_generations" and r.generations == 60
    flat = run(CMAESOptimizer(SPACE, settings={"max_generations": 500}, seed=0),
               lambda x: np.full(x.shape[0], 5.0)).result()  # fmt: skip
    assert flat.stop_reason == "cma:tolfun" and flat.generations == window + 1


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("strategy", "settings_", "field"),
    [("cmaes", {"popsize": -3}, "popsize"), ("cmaes", {"popsize": 1}, "popsize"),
     ("cmaes", {"sigma0": 0.0}, "sigma0"), ("cmaes", {"sigma0": -0.1}, "sigma0"),
     ("cmaes", {"sigma0": math.inf}, "sigma0"), ("cmaes", {"x0": [0.5] * 3}, "x0"),
     ("cmaes", {"x0": [2.0, 0, 15, 0.6]}, "x0"), ("cmaes", {"F": 0.5}, "F"),
     ("de", {"popsize": -3}, "popsize"), ("de", {"popsize": 3}, "popsize"),
     ("de", {"F": 0.0}, "F"), ("de", {"F": 2.5}, "F"), ("de", {"F": -1}, "F"),
     ("de", {"CR": -0.1}, "CR"), ("de", {"CR": 1.1}, "CR"), ("de", {"variant": "rand/2/exp"},
     "variant"), ("de", {"sigma0": 0.2}, "sigma0"), ("de", {"mutation": 0.5}, "mutation")]
    + [(s, bad, next(iter(bad))) for s in ("cmaes", "de")
       for bad in ({"max_generations": 0}, {"target_error": -1}, {"derivative_tol": -0.1},
                   {"derivative_window": 0}, {"max_wall_s": 0}, {"popsize": "many"})],
)  # fmt: skip
def test_bad_settings_are_rejected_by_name(strategy, settings_, field):
    with pytest.raises(SettingsError, match=rf"^settings\.{field}: "):
        make_optimizer(strategy, SPACE, settings=settings_)


@pytest.mark.parametrize("strategy", ["cmaes", "de"])
def test_bad_seed_and_tell_shapes_are_rejected(strategy):
    with pytest.raises(SettingsError, match="seed"):
        make_optimizer(strategy, SPACE, seed=-1)
    opt = make_optimizer(strategy, SPACE, fake_omc_objective())
    n = len(opt.ask())
    with pytest.raises(ValueError, match=f"expected {n} results"):
        opt.tell(fitness=np.ones(n + 1))
    with pytest.raises(ValueError, match=f"expected {n} OMC rows"):
        opt.tell(fitness=np.ones(n), omc=np.ones((n - 1, 4)))
    with pytest.raises(RuntimeError, match="no generation"):
        opt.result()
    assert isinstance(opt, CLASSES[strategy]) and opt.strategy == strategy
