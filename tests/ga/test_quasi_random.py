"""The quasi-random search (strategy ``sobol``, ga.quasi_random): a low-discrepancy sample
of the box, generation by generation, with the best kept; exact resume; and the whole service
path (spec, cost cap, coordinator, stored generations) with no change outside its module and
its registry line. References: scipy's discrepancy of i.i.d. samples, the problem's own
error, the library run of the same job."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.stats import qmc

from ga.base import DesignSpace, Objective
from ga.factory import make_optimizer, optimizer_from_json
from services.coordinator import Coordinator
from services.spec import JobSpec
from services.states import JobStatus
from tests.services.conftest import executor, service  # noqa: F401 (fixtures)
from tests.services.test_coordinator import SPEC, _assert_same_result, _submit, library_run

SPACE = DesignSpace.from_bounds(["a", "b", "c"], [0.0, -1.0, 10.0], [1.0, 1.0, 20.0])


def _sphere(x: np.ndarray) -> np.ndarray:
    return (x - np.array([0.3, 0.25, 17.0])) / (SPACE.ub - SPACE.lb)


def test_every_prefix_is_a_low_discrepancy_sample_of_the_box():
    """After 1, 2 and 4 generations of 64 the told designs fill the box more evenly than
    the median of 20 i.i.d. uniform samples of the same size (centred L2 discrepancy)."""
    opt = make_optimizer("sobol", SPACE, Objective.create([0.0, 0.0, 0.0]),
                         {"target_error": 0.0}, 5)  # fmt: skip
    u, rng = [], np.random.default_rng(0)
    for g in range(4):
        x = opt.ask()
        assert x.shape == (64, 3) and np.all(x >= SPACE.lb) and np.all(x <= SPACE.ub)
        opt.tell(omc=_sphere(x))
        u.append(SPACE.to_unit(x))
        if g in (0, 1, 3):
            sample = np.vstack(u)
            iid = np.median([qmc.discrepancy(rng.random(sample.shape)) for _ in range(20)])
            assert qmc.discrepancy(sample) < 0.5 * iid, (g, qmc.discrepancy(sample), iid)
    assert len({tuple(r) for r in np.vstack(u)}) == 256  # no point asked twice


def test_keeps_the_best_stops_at_the_target_and_resumes_exactly():
    """The result is the best of every told design (its error recomputed here); the run
    stops at the first generation with a design below ``target_error``; a run restored from
    JSON after every ask and every tell asks the same points and ends the same."""
    obj = Objective.create([0.0, 0.0, 0.0], ranges=[1.0, 1.0, 1.0])
    s = {"target_error": 15.0, "popsize": 16, "max_generations": 50}

    def run(restore: bool):
        opt, asked = make_optimizer("sobol", SPACE, obj, s, 2), []
        while not opt.done:
            if restore:
                opt = optimizer_from_json(json.loads(opt.to_json()))
            x = opt.ask()
            if restore:
                opt = optimizer_from_json(json.loads(opt.to_json()))
                np.testing.assert_array_equal(opt.ask(), x)
            asked.append(x)
            opt.tell(omc=_sphere(x))
        return opt, np.vstack(asked)

    opt, x = run(False)
    err = np.sum(np.abs(_sphere(x)), axis=1) * 100.0
    r = opt.result()
    assert r.stop_reason == "fitness" and r.best_error == pytest.approx(err.min(), rel=1e-12)
    np.testing.assert_array_equal(r.best_x, x[np.argmin(err)])
    assert np.all(err[:-16] >= 15.0) and err[-16:].min() < 15.0  # the first generation below
    again, x2 = run(True)
    np.testing.assert_array_equal(x2, x)
    assert again.result().to_dict() == r.to_dict()


def test_a_service_job_ends_as_the_library_run_and_the_cap_names_its_setting(service, executor):  # noqa: F811
    """The coordinator runs a ``sobol`` job to the library's result (same seed: the same
    best individual, generations and evaluations); the server's cost cap names
    ``optimizer.settings.popsize``."""
    db, settings = service
    data = {**SPEC, "optimizer": {"strategy": "sobol",
                                  "settings": {"popsize": 8, "max_generations": 3}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    assert Coordinator(db, executor, settings).run_until_finished(job_id) == JobStatus.COMPLETED
    with db.transaction() as s:
        from services.db.models import Job

        result = s.get(Job, job_id).result
    _assert_same_result(result, library_run(data))
    assert result["evaluations"] == 24
    huge = {"popsize": 10_000, "max_generations": 10_000}
    big = {**data, "optimizer": {"strategy": "sobol", "settings": huge}}
    with pytest.raises(ValueError, match=r"optimizer\.settings\.popsize"):
        JobSpec.model_validate(big)
