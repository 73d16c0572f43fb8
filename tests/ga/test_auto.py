"""The composite strategies ``auto`` and ``ga+lsq`` (ga.auto): phases and hand-over, the
multi-start from distinct designs, exact resume in every phase, stop rules and bad settings.
References are the problems' known solutions and the phase rules of the module docstring."""

from __future__ import annotations

import numpy as np
import pytest

from ga.auto import ARCHIVE_SIZE, distinct_designs
from ga.base import DesignSpace, Objective, SettingsError
from ga.factory import STRATEGIES, make_optimizer, needs_objective

# the reachable 4-CV problem, and driving an optimizer to its end (with or without restores)
from tests.ga.test_least_squares import SPACE, X_STAR, _objective, _run, curved


def wells(x: np.ndarray) -> np.ndarray:
    """Two criteria of one variable in [0, 1] with a deep minimum at 0.8 (zero residual) and
    a shallow local one at 0.2: ``r = (x − 0.8)(x − 0.2)² · s`` twice, scaled."""
    u = x[:, 0]
    r = (u - 0.8) * ((u - 0.2) ** 2 + 0.002)
    return np.stack([r, 2.0 * r], axis=1)


def test_the_composites_are_strategies_that_need_the_objective():
    assert {"auto", "ga+lsq"} <= set(STRATEGIES)
    assert needs_objective("auto") and needs_objective("ga+lsq")


@pytest.mark.parametrize("global_generations", [0, 4])
def test_auto_recovers_the_solution_and_names_every_phase(global_generations):
    """Start sample, (CMA-ES generations,) least squares: the zero-residual solution to 1e-6
    of each box width; the phases follow each other in the documented order."""
    width = SPACE.ub - SPACE.lb
    for seed in range(3):
        opt = _run(make_optimizer("auto", SPACE, _objective(), {
            "target_error": 1e-6, "global_generations": global_generations,
            "handover_tol": 0.0}, seed))  # fmt: skip
        r = opt.result()
        assert r.stop_reason == "fitness" and np.all(np.abs(r.best_x - X_STAR) < 1e-6 * width)
        phases = [h.phase for h in r.history]
        assert phases[0] == "start" and r.history[0].population == 24
        n_global = phases.count("global")
        assert n_global == global_generations
        n_local = len(phases) - 1 - n_global
        assert phases == ["start"] + ["global"] * n_global + ["local"] * n_local
        assert all(h.start is not None for h in r.history if h.phase == "local")
        assert opt.handover["generation"] == 1 + global_generations
        assert r.evaluations == sum(h.population for h in r.history)
        best = [h.best_error for h in r.history]
        assert best == sorted(best, reverse=True)


def test_ga_lsq_is_the_method_s_ga_then_least_squares():
    """ga+lsq's generation 0 is the GA's Sobol' start of 120, the GA runs until its own stop
    criterion (the method's derivative rule here) and least squares takes over from there."""
    opt = _run(make_optimizer("ga+lsq", SPACE, _objective(), {"target_error": 1e-6}, 1))
    r = opt.result()
    assert r.stop_reason == "fitness" and r.best_error < 1e-6
    assert r.history[0].phase == "global" and r.history[0].population == 120
    assert opt.handover["reason"].startswith("global:")
    n_global = sum(h.phase == "global" for h in r.history)
    assert 1 <= n_global <= 100
    assert all(h.phase == "local" for h in r.history[n_global:])


def test_the_local_phase_starts_from_distinct_designs_best_first():
    """The starts are the archive's best designs at least ``distinct`` apart (max-norm in
    u), the first being the best design of the earlier phases."""
    opt = make_optimizer("auto", SPACE, _objective(), {"starts": 4, "distinct": 0.2}, 0)
    x = opt.ask()
    opt.tell(omc=curved(x))
    starts = SPACE.to_unit(np.array(opt.handover["starts"]))
    assert len(starts) == 4
    np.testing.assert_allclose(SPACE.from_unit(starts[:1])[0], opt.result().best_x)
    for i in range(4):
        for j in range(i):
            assert np.max(np.abs(starts[i] - starts[j])) >= 0.2
    err = opt.objective.error(curved(SPACE.from_unit(starts)))
    assert list(err) == sorted(err)


def test_distinct_designs_is_greedy_in_order():
    u = np.array([[0.0], [0.01], [0.5], [0.52], [1.0]])
    assert distinct_designs(u, 5, 0.1).tolist() == [0, 2, 4]
    assert distinct_designs(u, 2, 0.1).tolist() == [0, 2]
    assert distinct_designs(u, 5, 0.0).tolist() == [0, 1, 2, 3, 4]


def test_a_later_start_finds_the_minimum_the_first_start_misses():
    """|r| has a shallow local minimum near 0.2017 (dr/du = 0, r ≈ −0.0012) and the zero at
    0.8. The best start design (0.21) lies in the shallow well and stays there; with two
    starts the second one (0.7, the next best at least 0.1 away) reaches the zero."""
    space = DesignSpace.from_bounds(["x"], [0.0], [1.0])
    obj = Objective.create(targets=[0.0, 0.0], ranges=[1.0, 1.0])
    # a start sample whose best design lies in the shallow well
    x0 = np.array([[0.21], [0.7], [0.0]])

    def run(starts: int):
        opt = make_optimizer("auto", space, obj, {"starts": starts, "target_error": 1e-4,
                                                  "distinct": 0.1}, 0)  # fmt: skip
        opt.use_initial_designs(x0)
        return _run(opt, wells).result()

    one, two = run(1), run(2)
    assert abs(one.best_x[0] - 0.2) < 0.05 and one.best_error > 1e-3
    assert one.stop_reason.startswith("lsq:")
    assert two.stop_reason == "fitness" and abs(two.best_x[0] - 0.8) < 1e-3
    assert {h.start for h in two.history if h.phase == "local"} == {0, 1}


@pytest.mark.parametrize("strategy, settings", [
    ("auto", {"global_generations": 3, "handover_tol": 0.0}),
    ("ga+lsq", {"global_settings": {"pop0": 20, "pop_min": 10}, "global_generations": 4}),
])  # fmt: skip
def test_resume_from_any_generation_is_bit_identical(strategy, settings):
    """Saving and restoring before and after every ask (start, global and local phases)
    gives exactly the designs and result of an undisturbed run."""
    s = {"target_error": 1e-6, "max_generations": 40, **settings}
    asked_a, asked_b = [], []
    a = _run(make_optimizer(strategy, SPACE, _objective(), s, 3), asked=asked_a)
    b = _run(make_optimizer(strategy, SPACE, _objective(), s, 3), restore=True, asked=asked_b)
    assert len(asked_a) == len(asked_b)
    for xa, xb in zip(asked_a, asked_b, strict=True):
        np.testing.assert_array_equal(xa, xb)
    ra, rb = a.result(), b.result()
    assert ra.best_error == rb.best_error and ra.stop_reason == rb.stop_reason
    assert {h.phase for h in ra.history} >= {"global", "local"}
    assert [vars(h) for h in ra.history] == [vars(h) for h in rb.history]


def test_the_archive_keeps_the_best_complete_designs_only():
    """Designs with a missing criterion never become a start; the archive is bounded."""
    opt = make_optimizer("auto", SPACE, _objective(), {"init_samples": 100,
                                                       "global_generations": 2}, 0)  # fmt: skip
    x = opt.ask()
    omc = curved(x)
    omc[::2, 1] = np.nan
    opt.tell(omc=omc)
    assert opt.archive_u.shape[0] == min(ARCHIVE_SIZE, 50)
    assert np.all(np.isfinite(opt.archive_o))
    assert list(opt.archive_e) == sorted(opt.archive_e)


@pytest.mark.parametrize("settings, field", [
    ({"global_settings": {"popsiz": 8}}, "global_settings.popsiz"),
    ({"global_settings": {"max_generations": 8}}, "global_settings.max_generations"),
    ({"lsq_settings": {"restarts": 2}}, "lsq_settings.restarts"),
    ({"lsq_settings": {"fd_step": -1}}, "lsq_settings.fd_step"),
    ({"starts": 0}, "starts"),
])  # fmt: skip
def test_bad_settings_name_the_field(settings, field):
    with pytest.raises(SettingsError, match=field.replace(".", r"\.")):
        make_optimizer("auto", SPACE, _objective(), settings, 0)


def test_tell_needs_the_omc():
    opt = make_optimizer("auto", SPACE, _objective(), {}, 0)
    opt.ask()
    with pytest.raises(ValueError, match="OMC"):
        opt.tell(fitness=np.zeros(24))
