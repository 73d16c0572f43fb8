"""A meta-model-assisted least-squares job (``optimizer.surrogate`` with ``lsq``) against the
library run of :func:`analysis.surrogate_least_squares.surrogate_least_squares` with the same
DoE and model: the same phases, the same best design and counts; and a coordinator that dies
mid-job refits the model and ends the same.

The case is :mod:`tests.services.surrogate_case`'s: the gate accepts the ramp steer's criteria
(their Jacobian rows come from the model) and rejects ``braking_lateral_drift`` (braking is
simulated at every Jacobian design: the partial rows)."""

from __future__ import annotations

import numpy as np
import pytest
from sqlalchemy import select

from services.coordinator import Coordinator
from services.db.models import Generation, Individual, Job
from services.executors import LocalExecutor
from services.jobs import create_job
from services.spec import JobSpec, resolve_spec
from services.states import IndividualStatus, JobStatus
from tests.services.surrogate_case import BRAKING, RAMP, SPEC, SURROGATE

LSQ_SPEC = {
    **SPEC,
    "optimizer": {
        "strategy": "lsq",
        "surrogate": SURROGATE,
        "settings": {"max_generations": 8, "target_error": 0.0},
    },
}


@pytest.fixture(scope="module")
def reference():
    """The library run: the DoE simulated by ``sim.evaluate``, the model fitted on it."""
    from analysis.metamodel import fit_metamodel
    from analysis.studies import sample
    from analysis.surrogate_least_squares import surrogate_least_squares
    from analysis.surrogate_optimization import SimulatorEvaluator
    from ga.base import Objective
    from sim.evaluation import evaluate
    from sim.maneuvers.runner import resolve
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

    spec = JobSpec.model_validate(LSQ_SPEC)
    ctx = resolve_spec(spec, lambda _id: None)
    vehicle = VehicleParameters.model_validate(ctx["vehicle"])
    maneuvers = resolve([(n, s) for n, s in ctx["maneuvers"]])
    names = ctx["omc"]
    target = evaluate(MFParameterBatch.from_dict(ctx["target_tire"]["parameters"]), None,
                      vehicle, maneuvers, names)  # fmt: skip
    base = MFParameterBatch.from_dict(ctx["base_tire"]["parameters"])
    X = sample("metamodel", ctx["lb"], ctx["ub"], SURROGATE["doe_size"], spec.seed)
    Y = evaluate(X, base, vehicle, maneuvers, names, cv_names=ctx["cv_names"]).omc
    model = fit_metamodel(X, Y, ctx["cv_names"], names, kind="gp", lb=ctx["lb"], ub=ctx["ub"],
                          k=5, seed=spec.seed)  # fmt: skip
    return surrogate_least_squares(
        Objective.create(target.omc[0], names=names), spec.design_space(), model,
        SimulatorEvaluator(base, ctx["cv_names"], ctx["maneuvers"], vehicle),
        spec.optimizer.settings, spec.seed,
    )  # fmt: skip


def _submit(db, settings) -> str:
    with db.transaction() as s:
        return create_job(s, 1, JobSpec.model_validate(LSQ_SPEC), settings).id


def _load(db, job_id):
    with db.transaction() as s:
        job = s.get(Job, job_id)
        rows = list(s.scalars(select(Individual).where(Individual.job_id == job_id)
                              .order_by(Individual.generation, Individual.index)))  # fmt: skip
        gens = list(s.scalars(select(Generation).where(Generation.job_id == job_id)
                              .order_by(Generation.number)))  # fmt: skip
        s.expunge_all()
    return job, rows, gens


def _assert_matches_library(job, rows, gens, ref) -> None:
    sur = job.result["surrogate"]
    assert sur["surrogate_omc"] == RAMP and sur["real_omc"] == BRAKING
    assert list(ref.surrogate_omc) == RAMP
    modes = [g.surrogate.get("mode", g.surrogate["phase"]) for g in gens[1:]]
    lib = [h.mode for h in ref.history]
    assert [m if m != "jacobian" else "jacobian-real" for m in modes] == lib
    assert "jacobian-model" in modes
    assert job.result["best_error"] == pytest.approx(ref.actual_error, rel=1e-9)
    np.testing.assert_allclose(list(job.result["cvs"].values()), ref.best_x, rtol=1e-9)
    # full simulations: the DoE + the library's (whose final confirmation is one more)
    assert sur["real_evaluations"] == SURROGATE["doe_size"] + ref.real_evaluations - 1
    assert sur["partial_evaluations"] == ref.partial_evaluations
    assert sur["fallbacks"] == ref.fallbacks
    # the model's Jacobian rows: simulated braking, modelled ramp steer, no error of their own
    for g in gens[1:]:
        mine = [r for r in rows if r.generation == g.number]
        if g.surrogate["phase"] == "partial":
            assert all(r.status == IndividualStatus.MODELED and r.error is None for r in mine)
            assert all(r.scope == "partial" and r.meta_omc is not None for r in mine)
        else:
            assert all(r.error is not None for r in mine)
    best = min((r for r in rows if r.error is not None), key=lambda r: r.error)
    assert best.status == IndividualStatus.DONE and best.scope is None


def test_lsq_surrogate_job_takes_the_library_decisions(service, executor, reference):
    db, settings = service
    job_id = _submit(db, settings)
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    job, rows, gens = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    _assert_matches_library(job, rows, gens, reference)


def test_crash_mid_job_refits_the_model_and_ends_the_same(service, reference):
    """The coordinator dies while a model-assisted Jacobian's partial rows are out: the next
    one refits the model from the stored DoE, restores the optimizer and the chain from the
    rows, and takes the same decisions."""
    db, settings = service
    job_id = _submit(db, settings)
    first = LocalExecutor(2)
    coord = Coordinator(db, first, settings)
    coord.start()
    for _ in range(4000):
        coord.run_once()
        with db.transaction() as s:
            gen = s.scalars(select(Generation).where(
                Generation.job_id == job_id, Generation.number == 3)).first()  # fmt: skip
            leased = s.scalars(select(Individual).where(
                Individual.job_id == job_id, Individual.generation == 3,
                Individual.status == IndividualStatus.LEASED)).first()  # fmt: skip
        if gen is not None and leased is not None:
            break
        first.wait(0.02)
    else:
        pytest.fail("generation 3 was never dispatched")
    first.close()
    second = LocalExecutor(2)
    try:
        status = Coordinator(db, second, settings).run_until_finished(job_id, timeout_s=300)
    finally:
        second.close()
    job, rows, gens = _load(db, job_id)
    assert status == JobStatus.COMPLETED, job.error_message
    _assert_matches_library(job, rows, gens, reference)
