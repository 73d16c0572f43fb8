"""Surrogate-assisted jobs (``optimizer.surrogate``) through the real coordinator and executors.

Reference: :func:`tests.services.surrogate_case.library_run`, the same case with the analysis
library only. The service must take the same decisions (per-generation mode and Kendall τ) and
end with the same best design.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sqlalchemy import select

from services.coordinator import Coordinator
from services.db.models import Generation, Individual, Job
from services.evaluation import BatchResult
from services.states import IndividualStatus, JobStatus
from tests.services.surrogate_case import (
    BRAKING,
    RAMP,
    SPEC,
    SURROGATE,
    assert_matches_library,
    crash_and_resume,
    library_run,
    submit,
)
from tests.services.surrogate_case import load as _load


@pytest.fixture(scope="module")
def reference():
    return library_run(SPEC)


def _submit(db, settings, data=SPEC) -> str:
    return submit(db, settings, data)


def test_surrogate_job_takes_the_library_decisions(service, executor, reference):
    """Same seed, same spec: the service ranks, checks and falls back as the library does, and
    its best individual is a design the simulator gave that error for."""
    from ga.base import Objective
    from sim.evaluation import evaluate
    from sim.maneuvers.runner import resolve
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

    db, settings = service
    job_id = _submit(db, settings)
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    job, rows, gens, events = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    assert_matches_library(job, gens, reference)
    assert {"surrogate", "fallback"} >= {g.surrogate.get("mode") for g in gens[1:]}
    assert any(g.surrogate.get("mode") == "surrogate" for g in gens)

    n, k = SPEC["optimizer"]["settings"]["popsize"], SURROGATE["min_top_k"]
    for g in gens[1:]:
        mine = [r for r in rows if r.generation == g.number]
        assert len(mine) == n and g.surrogate["partial"] == n
        simulated = [r for r in mine if r.error is not None]
        modeled = [r for r in mine if r.status == IndividualStatus.MODELED]
        assert all(r.meta_error is not None for r in mine)
        # re-opened for the ramp steer (braking simulated before): every criterion stored
        assert all(r.scope in ("check", "fallback") for r in simulated)
        assert all(v is not None for r in simulated for v in r.omc)
        assert all(r.scope == "partial" for r in modeled)  # braking only
        if g.surrogate["mode"] == "surrogate":
            assert len(simulated) == k and len(modeled) == n - k
            assert sorted(r.index for r in simulated) == sorted(g.surrogate["top"])
            # the model ranked them first
            cut = max(r.meta_error for r in simulated)
            assert all(r.meta_error >= cut for r in modeled)
        else:
            assert len(simulated) == n and not modeled
        for r in modeled:  # the simulator gave braking, the model the ramp steer
            assert r.error is None
            assert all(r.omc[j] is None for j in range(len(RAMP)))
            assert all(v is not None for v in r.omc[len(RAMP) :])
            assert r.meta_omc[len(RAMP) :] == r.omc[len(RAMP) :]

    # the best individual is simulated in full; re-simulated here, the same error
    best = min((r for r in rows if r.error is not None), key=lambda r: r.error)
    assert best.status == IndividualStatus.DONE and best.scope in (None, "check", "fallback")
    assert job.result["best_error"] == best.error
    ctx = job.context
    again = evaluate(np.array([best.genome]), MFParameterBatch.from_dict(
        ctx["base_tire"]["parameters"]), VehicleParameters.model_validate(ctx["vehicle"]),
        resolve([(m, s) for m, s in ctx["maneuvers"]]), ctx["omc"],
        cv_names=ctx["cv_names"]).omc  # fmt: skip
    objective = Objective.create(
        job.objective["targets"], job.objective["weights"], job.objective["ranges"], ctx["omc"]
    )
    assert objective.error(again)[0] == pytest.approx(best.error, rel=1e-9)
    assert job.result["surrogate"]["actual_error"] == best.error
    assert math.isfinite(job.result["surrogate"]["metamodel_error"])

    # each simulated fitness is announced exactly once; model-only rows are not
    assert [e.seq for e in events] == list(range(1, len(events) + 1))
    announced = [(e.payload["generation"], e.payload["index"])
                 for e in events if e.kind == "individual"]  # fmt: skip
    assert sorted(announced) == sorted((r.generation, r.index) for r in rows
                                       if r.error is not None)  # fmt: skip
    # fewer full simulations than a plain run of the same generations (DoE included here)
    full = job.result["surrogate"]["real_evaluations"]
    assert full < SURROGATE["doe_size"] + n * (len(gens) - 1)
    assert full == sum(1 for r in rows if r.error is not None)


def test_crash_mid_check_refits_the_model_and_ends_the_same(service, reference):
    """A coordinator dying while the best k are re-simulated loses nothing: the next one, with
    no model in memory, refits it from the stored DoE and takes the same decisions."""
    db, settings = service
    job_id = _submit(db, settings)
    status = crash_and_resume(db, settings, job_id, generation=2, phase="check")
    job, rows, gens, _events = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    assert_matches_library(job, gens, reference)
    keys = [(r.generation, r.index) for r in rows]
    assert len(keys) == len(set(keys))


def test_late_partial_result_does_not_overwrite_a_full_one(service, executor):
    """A partial batch delivered again after its rows were re-opened for a full run is not
    stored: a row is written only by a batch of the scope it still needs."""
    db, settings = service
    job_id = _submit(db, settings)
    coord = Coordinator(db, executor, settings)
    coord.start()
    for _ in range(4000):
        coord.run_once()
        with db.transaction() as s:
            reopened = s.scalars(select(Individual).where(
                Individual.job_id == job_id, Individual.generation == 1,
                Individual.scope == "check", Individual.meta_error.is_not(None))).all()  # fmt: skip
        if reopened:
            break
        executor.wait(0.02)
    else:
        pytest.fail("no row of generation 1 was re-opened")
    ids = [r.id for r in reopened]
    k = len(RAMP + BRAKING)
    late = BatchResult(job_id, 1, ids, [[1.0] * k] * len(ids), ["DONE"] * len(ids),
                       [None] * len(ids), 0.1, scope="partial")  # fmt: skip
    assert coord.store_results(late) == 0
    with db.transaction() as s:
        for r in s.scalars(select(Individual).where(Individual.id.in_(ids))):
            assert r.omc is None or r.omc[0] != 1.0
    assert coord.run_until_finished(job_id, timeout_s=300) == JobStatus.COMPLETED


def test_a_gate_that_accepts_nothing_leaves_a_plain_run(service, executor):
    """A gate no model can pass (NRMSE <= 1e-9 of the range): nothing is modelled, every
    design is simulated in full, and the result says why, per OMC."""
    db, settings = service
    data = {**SPEC, "optimizer": {**SPEC["optimizer"], "settings": {
        "popsize": 12, "max_generations": 3, "derivative_tol": 0.0},
        "surrogate": {**SURROGATE, "gate": {"max_nrmse": 1e-9}}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    job, rows, gens, _events = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    sur = job.result["surrogate"]
    assert sur["surrogate_omc"] == [] and sur["real_omc"] == RAMP + BRAKING
    quality = sur["gate"]["quality"]
    assert all(not q["accepted"] for q in quality.values())
    assert all(any(x.startswith("NRMSE") for x in q["reasons"]) for q in quality.values())
    assert sur["settings"]["gate"]["max_nrmse"] == 1e-9
    assert [g.surrogate["phase"] for g in gens] == ["doe"] + ["real"] * (len(gens) - 1)
    assert all(r.scope is None and r.error is not None for r in rows)
    assert not any(r.status == IndividualStatus.MODELED for r in rows)
    assert sur["real_evaluations"] == len(rows) and sur["modeled"] == 0


def test_a_running_fit_does_not_hold_up_other_jobs(service, executor, monkeypatch):
    """While a surrogate job's meta-model is being fitted (here: held until released), the
    coordinator keeps stepping another job to its end; then the surrogate job goes on."""
    import threading

    from analysis.drivers import surrogate as sg

    release = threading.Event()
    real_fit = sg.fit_model

    def held_fit(*args, **kwargs):
        assert release.wait(120), "never released"
        return real_fit(*args, **kwargs)

    monkeypatch.setattr(sg, "fit_model", held_fit)
    db, settings = service
    sur_id = _submit(db, settings)
    plain = {**SPEC, "optimizer": {"strategy": "cmaes", "settings": {
        "popsize": 6, "max_generations": 2, "derivative_tol": 0.0}}}  # fmt: skip
    plain_id = _submit(db, settings, plain)
    coord = Coordinator(db, executor, settings)
    assert coord.run_until_finished(plain_id, timeout_s=300) == JobStatus.COMPLETED
    with db.transaction() as s:
        gens = s.scalars(select(Generation).where(Generation.job_id == sur_id)).all()
        assert [g.surrogate["phase"] for g in gens] == ["doe"]  # waiting for its model
        assert s.get(Job, sur_id).status == JobStatus.RUNNING
    release.set()
    assert coord.run_until_finished(sur_id, timeout_s=300) == JobStatus.COMPLETED


def test_a_failed_fit_fails_the_job_with_the_reason(service, executor, monkeypatch):
    """A meta-model that cannot be fitted ends the job FAILED, naming the option and the
    cause; nothing of the DoE is lost."""
    from analysis.drivers import surrogate as sg

    def broken_fit(*_args, **_kwargs):
        raise ValueError("singular kernel matrix")

    monkeypatch.setattr(sg, "fit_model", broken_fit)
    db, settings = service
    job_id = _submit(db, settings)
    assert Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300) == (
        JobStatus.FAILED
    )
    job, rows, _gens, _events = _load(db, job_id)
    assert job.error_message == (
        "optimizer.surrogate: the meta-model fit failed: singular kernel matrix"
    )
    assert len(rows) == SURROGATE["doe_size"] and all(r.error is not None for r in rows)


def test_a_lost_partial_batch_fails_the_job(service, executor):
    """Rows whose partial evaluation never returns are retried up to ``max_attempts``, then
    the job ends FAILED naming them: a lost batch is never a penalty the meta-model ranks."""
    from tests.services.doubles import DroppingExecutor

    class LosePartialBatch(DroppingExecutor):
        """Loses generation 1's first partial batch, and every re-dispatch of its rows."""

        def submit(self, request) -> None:
            if not self.lost and request.generation == 1 and request.scope == "partial":
                self.lost = set(request.ids)
            super().submit(request)

    db, settings = service
    settings = settings.model_copy(update={"lease_s": 3.0, "max_attempts": 2})
    data = {**SPEC, "optimizer": {**SPEC["optimizer"], "settings": {
        "popsize": 12, "max_generations": 2, "derivative_tol": 0.0}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    coord = Coordinator(db, LosePartialBatch(executor, set()), settings)
    assert coord.run_until_finished(job_id, timeout_s=300) == JobStatus.FAILED
    job, rows, gens, events = _load(db, job_id)
    assert job.error_message.startswith("generation 1: "), job.error_message
    assert "got no result in 2 attempts" in job.error_message
    lost = [r for r in rows if r.id in coord.executor.lost]
    assert lost and all(r.status == IndividualStatus.ABANDONED for r in lost)
    assert all(r.scope == "partial" and r.attempt == 2 and r.error is None for r in lost)
    assert all(r.error is None for r in rows if r.generation == 1)  # generation 1 never told
    assert gens[1].status == "EVALUATING" and len(gens) == 2
    assert [e.payload["status"] for e in events if e.kind == "status"][-1] == "FAILED"


def test_a_per_axle_surrogate_job_takes_the_library_decisions(service, executor):
    """Per-axle variables (ADR 0015) in a surrogate-assisted job: the labels go through the
    DoE, the meta-model, the ranking and the checks like any CV, and the service takes the
    library's decisions for the same per-axle spec; the result holds both tires."""
    import copy

    db, settings = service
    data = copy.deepcopy(SPEC)
    ky, *rest = data["design_variables"]
    data["design_variables"] = [{**ky, "axle": "front"}, {**ky, "axle": "rear"}, *rest]
    reference = library_run(data)
    job_id = _submit(db, settings, data)
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    job, _rows, gens, _events = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    assert_matches_library(job, gens, reference)
    assert list(job.result["cvs"])[:2] == ["ky_nom@front", "ky_nom@rear"]
    assert set(job.result["mf_parameters_by_axle"]) == {"front", "rear"}
