"""The method's binary GA: coding, operators, schedules, stop criteria, resume, search quality."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import qmc

from ga import DesignSpace, GASettings, Objective, SettingsError, make_optimizer
from ga import encoding as enc
from ga.genetic import GeneticAlgorithm
from ga.operators import mutate, n_point_crossover

D = 10
BOX = DesignSpace.from_bounds([f"x{i}" for i in range(D)], -5.12 * np.ones(D), 5.12 * np.ones(D))


def rastrigin(x: np.ndarray) -> np.ndarray:
    return 10 * x.shape[1] + (x**2 - 10 * np.cos(2 * np.pi * x)).sum(axis=1)


def ackley(x: np.ndarray) -> np.ndarray:
    d = x.shape[1]
    return (
        -20 * np.exp(-0.2 * np.sqrt((x**2).sum(axis=1) / d))
        - np.exp(np.cos(2 * np.pi * x).sum(axis=1) / d)
        + 20
        + np.e
    )


def run(opt, f, stop_after: int | None = None):
    """Drive ``opt`` with fitness function ``f`` until done (or ``stop_after`` tells)."""
    n = 0
    while not opt.done and (stop_after is None or n < stop_after):
        opt.tell(fitness=f(opt.ask()))
        n += 1
    return opt


# ---------------------------------------------------------------------------- coding
def test_every_16_bit_code_decodes_and_encodes_back_exactly():
    lb, ub = np.array([-3.0, 0.1]), np.array([7.0, 0.2])
    c = np.stack([np.arange(2**16), np.arange(2**16)[::-1]], axis=1).astype(np.uint32)
    x = enc.decode(c, lb, ub, 16)
    np.testing.assert_array_equal(enc.quantise(x, lb, ub, 16), c)
    step = (ub - lb) / (2**16 - 1)
    np.testing.assert_allclose(np.diff(x[:, 0]), step[0], rtol=1e-9)
    assert x[0, 0] == lb[0] and x[-1, 0] == ub[0]
    # any design is within half a step of its grid point
    y = np.random.default_rng(0).uniform(lb, ub, size=(1000, 2))
    err = np.abs(enc.decode(enc.quantise(y, lb, ub, 16), lb, ub, 16) - y)
    assert np.all(err <= 0.5 * step * (1 + 1e-9))


@pytest.mark.parametrize("coding", ["gray", "binary"])
def test_bits_round_trip_and_gray_neighbours_differ_in_one_bit(coding):
    c = np.arange(2**16, dtype=np.uint32)[:, None]
    bits = enc.codes_to_bits(c, 16, coding)
    assert bits.shape == (2**16, 16) and set(np.unique(bits)) <= {0, 1}
    np.testing.assert_array_equal(enc.bits_to_codes(bits, 1, 16, coding), c)
    flips = np.abs(np.diff(bits.astype(int), axis=0)).sum(axis=1)
    if coding == "gray":
        assert np.all(flips == 1)
    else:
        assert flips.max() == 16  # 0111..1 -> 1000..0: the Hamming cliff Gray avoids
    # plain binary is the textbook weighting, most significant bit first
    if coding == "binary":
        assert bits[5].tolist() == [0] * 13 + [1, 0, 1]


# ---------------------------------------------------------------------------- operators
def test_crossover_conserves_each_locus_and_cuts_n_times():
    rng = np.random.default_rng(1)
    a = rng.integers(0, 2, (200, 96), dtype=np.uint8)
    b = rng.integers(0, 2, (200, 96), dtype=np.uint8)
    c1, c2 = n_point_crossover(a, b, 4, 1.0, np.random.default_rng(2))
    np.testing.assert_array_equal(np.sort(np.stack([a, b]), 0), np.sort(np.stack([c1, c2]), 0))
    # where the parents differ, the source of child 1 switches at exactly 4 cut points
    src = np.where(a == b, -1, (c1 == b).astype(int))
    for row in range(200):
        s = src[row][src[row] >= 0]
        assert np.count_nonzero(np.diff(s)) <= 4
    # without crossover the children are the parents
    k1, k2 = n_point_crossover(a, b, 4, 0.0, np.random.default_rng(3))
    np.testing.assert_array_equal(k1, a)
    np.testing.assert_array_equal(k2, b)


def test_crossover_mask_has_exactly_n_switches():
    a = np.zeros((500, 64), dtype=np.uint8)
    b = np.ones((500, 64), dtype=np.uint8)
    c1, _ = n_point_crossover(a, b, 4, 1.0, np.random.default_rng(4))
    switches = np.count_nonzero(np.diff(c1.astype(int), axis=1), axis=1)
    assert np.all(switches == 4) and np.all(c1[:, 0] == 0)


@pytest.mark.parametrize(("unit", "p"), [("variable", 0.1), ("bit", 0.03)])
def test_mutation_rate_is_the_probability_of_the_law(unit, p):
    d, bits, m = 20, 16, 5000
    genes = np.zeros((m, d * bits), dtype=np.uint8)
    out = mutate(genes, p, unit, d, bits, np.random.default_rng(5))
    flips = out.reshape(m, d, bits)
    if unit == "variable":
        per_var = flips.sum(axis=2)
        assert per_var.max() == 1, "a mutated variable flips exactly one bit"
        rate = per_var.mean()
    else:
        rate = flips.mean()
    sigma = np.sqrt(p * (1 - p) / flips[..., 0].size / (1 if unit == "variable" else bits))
    assert abs(rate - p) < 5 * sigma


# ---------------------------------------------------------------------------- schedules
def test_mutation_rate_and_population_follow_the_error_laws():
    s = GASettings(p_mutation0=0.2, p_mutation_min=0.01, beta=0.5, pop0=60, pop_min=20, alpha=0.7)
    opt = run(make_optimizer("ga", BOX, settings=s.model_dump(), seed=4), rastrigin, 25)
    h = opt.history
    e0 = h[0].best_error
    assert h[0].population == 60 and h[0].mutation_rate == 0.2
    for prev, cur in itertools.pairwise(h):
        ratio = prev.best_error / e0
        assert cur.mutation_rate == pytest.approx((0.2 - 0.01) * ratio**0.5 + 0.01, rel=1e-12)
        assert cur.population == round((60 - 20) * ratio**0.7 + 20)
        assert cur.best_error <= prev.best_error, "elitist survival"
    assert h[-1].population < 60


def test_generation_zero_is_the_scrambled_sobol_sample_on_the_grid():
    opt = GeneticAlgorithm(BOX, seed=11)
    x = opt.ask()
    u = qmc.Sobol(D, scramble=True, rng=np.random.default_rng([11, 0])).random_base2(7)[:120]
    expected = enc.decode(enc.quantise(BOX.lb + u * (BOX.ub - BOX.lb), BOX.lb, BOX.ub, 16),
                          BOX.lb, BOX.ub, 16)  # fmt: skip
    np.testing.assert_array_equal(x, expected)
    rand = np.random.default_rng(0).random((120, D))
    assert qmc.discrepancy(u) < qmc.discrepancy(rand), "low discrepancy"


# ---------------------------------------------------------------------------- stop criteria
def test_each_stop_criterion_fires_and_is_reported():
    target = Objective.create(targets=np.zeros(D), ranges=np.full(D, 10.24))
    fit = make_optimizer("ga", BOX, target, {"target_error": 60.0}, seed=1)
    while not fit.done:
        fit.tell(omc=fit.ask())
    assert fit.result().stop_reason == "fitness" and fit.result().best_error < 60.0

    flat = run(make_optimizer("ga", BOX, settings={"derivative_window": 3}, seed=1),
               lambda x: np.full(x.shape[0], 5.0))  # fmt: skip
    assert flat.result().stop_reason == "derivative" and flat.result().generations == 4

    s = {"derivative_tol": 0.0, "target_error": 0.0, "max_generations": 7}
    gens = run(make_optimizer("ga", BOX, settings=s, seed=1), rastrigin)
    assert gens.result().stop_reason == "max_generations" and gens.result().generations == 7

    wall = run(make_optimizer("ga", BOX, settings={"max_wall_s": 1e-9}, seed=1), rastrigin)
    assert wall.result().stop_reason == "max_wall_s" and wall.result().generations == 1
    with pytest.raises(RuntimeError, match="stopped"):
        wall.ask()


# ---------------------------------------------------------------------------- exact resume
REFERENCE = {}


def _uninterrupted(seed: int) -> GeneticAlgorithm:
    if seed not in REFERENCE:
        s = {"max_generations": 25, "derivative_tol": 0.0, "target_error": 0.0, "pop0": 40,
             "pop_min": 10}  # fmt: skip
        REFERENCE[seed] = run(make_optimizer("ga", BOX, settings=s, seed=seed), ackley)
    return REFERENCE[seed]


@settings(max_examples=15, deadline=None)
@given(seed=st.sampled_from([0, 7]), stop=st.integers(0, 24), after_ask=st.booleans())
def test_interrupted_and_resumed_run_is_bit_identical(seed, stop, after_ask):
    ref = _uninterrupted(seed)
    opt = make_optimizer("ga", BOX, settings=ref.settings.model_dump(), seed=seed)
    run(opt, ackley, stop)
    if after_ask and not opt.done:
        opt.ask()
    restored = GeneticAlgorithm.from_state(json.loads(opt.to_json()))
    run(restored, ackley)
    assert [vars(h) for h in restored.history] == [vars(h) for h in ref.history]
    np.testing.assert_array_equal(restored.codes, ref.codes)
    np.testing.assert_array_equal(restored.errors, ref.errors)
    assert restored.result().stop_reason == ref.result().stop_reason


def test_json_state_is_strict_json_with_missing_omc():
    obj = Objective.create(targets=np.zeros(3), names=("a", "b", "c"))
    space = DesignSpace.from_bounds(["p", "q", "r"], [0, 0, 0], [1, 1, 1])
    opt = make_optimizer("ga", space, obj, {"pop0": 8, "pop_min": 4}, seed=0)
    x = opt.ask()
    omc = x.copy()
    omc[0, 1] = np.nan  # a missing criterion: penalised, never the best
    opt.tell(omc=omc)
    text = opt.to_json()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    assert opt.result().best_error < 1e5 and opt.errors[-1] >= 1e6


# ---------------------------------------------------------------------------- search quality
@pytest.mark.parametrize("f", [rastrigin, ackley], ids=["rastrigin", "ackley"])
def test_beats_random_search_of_the_same_budget_on_every_seed(f):
    for seed in range(5):
        opt = run(make_optimizer("ga", BOX, settings={"derivative_tol": 0.0}, seed=seed), f)
        budget = opt.result().evaluations
        x = np.random.default_rng(100 + seed).uniform(BOX.lb, BOX.ub, (budget, D))
        assert opt.result().best_error < f(x).min(), f"seed {seed}"


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("settings_", "field"),
    [({"pop_min": 130}, "pop_min"), ({"bits": 0}, "bits"), ({"p_crossover": 1.5}, "p_crossover"),
     ({"p_mutation_min": 0.2}, "p_mutation_min"), ({"popsize": 3}, "popsize"),
     ({"coding": "octal"}, "coding")],
)  # fmt: skip
def test_bad_settings_are_rejected_by_name(settings_, field):
    with pytest.raises(SettingsError, match=f"settings.{field}"):
        make_optimizer("ga", BOX, settings=settings_)


def test_bad_problem_definitions_are_rejected_by_name():
    with pytest.raises(SettingsError, match=r"design_variables\.b: lb \(2\) must be < ub"):
        DesignSpace.from_bounds(["a", "b"], [0, 2], [1, 2])
    with pytest.raises(SettingsError, match=r"targets\.y: weight must be >= 0"):
        Objective.create(targets=[1, 2], weights=[1, -1], names=("x", "y"))
    with pytest.raises(SettingsError, match="strategy: unknown 'pso'"):
        make_optimizer("pso", BOX)
