"""The coordinator against the GA library run by hand, crash/resume, lost batches, cancel, quota.

Reference: :func:`library_run` drives ``ga.make_optimizer`` with ``sim.evaluate`` directly
(ask → simulate → tell(omc=…), the objective measuring its ranges on generation 0 itself),
with no database, executor or batching. The service must end with the same best individual.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sqlalchemy import func, select

from ga.base import Objective
from ga.factory import make_optimizer
from services.coordinator import Coordinator
from services.db.models import Generation, Individual, Job, JobEvent
from services.evaluation import BatchResult
from services.executors import LocalExecutor
from services.jobs import QuotaError, cancel_job, create_job
from services.spec import JobSpec, resolve_spec
from services.states import IndividualStatus, JobStatus
from tests.paths import MF61_TIR, MF62_TIR
from tests.services.doubles import DroppingExecutor

SPEC = {
    "base_tire": {"tir": MF62_TIR.read_text()},
    "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
    "targets_from_tire": {"tire": {"tir": MF61_TIR.read_text()}},
    "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}, {"cv": "alpha_peak_norm"}],
    "optimizer": {"strategy": "ga", "settings": {"pop0": 10, "pop_min": 6, "max_generations": 4}},
    "seed": 11,
}


def library_run(data: dict):
    """The same job through the ``ga``/``sim`` libraries only (the independent reference)."""
    from services.spec import normalisation_of
    from sim.evaluation import evaluate
    from sim.maneuvers.runner import resolve
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

    spec = JobSpec.model_validate(data)
    ctx = resolve_spec(spec, lambda _id: None)
    vehicle = VehicleParameters.model_validate(ctx["vehicle"])
    maneuvers = resolve([(n, s) for n, s in ctx["maneuvers"]])
    target = evaluate(
        MFParameterBatch.from_dict(ctx["target_tire"]["parameters"]), None, vehicle, maneuvers,
        ctx["omc"],
    )  # fmt: skip
    keep = np.isfinite(target.omc[0])
    names = [n for n, k in zip(ctx["omc"], keep, strict=True) if k]
    objective = Objective.create(target.omc[0][keep], names=names,
                                 **normalisation_of(names, target.omc[0][keep]))  # fmt: skip
    base = MFParameterBatch.from_dict(ctx["base_tire"]["parameters"])
    space = spec.design_space(ctx["base_tire"]["parameters"])
    opt = make_optimizer(spec.optimizer.strategy, space, objective,
                         spec.optimizer.settings, spec.seed)  # fmt: skip
    while not opt.done:
        x = opt.ask()
        ev = evaluate(x, base, vehicle, maneuvers, names, cv_names=ctx["cv_names"])
        opt.tell(omc=ev.omc)
    return opt.result(), names


@pytest.fixture(scope="module")
def reference():
    return library_run(SPEC)


def _submit(db, settings, data=SPEC) -> str:
    with db.transaction() as s:
        return create_job(s, 1, JobSpec.model_validate(data), settings).id


def _job(db, job_id) -> Job:
    with db.transaction() as s:
        return s.get(Job, job_id)


def _rows(db, job_id) -> list[Individual]:
    with db.transaction() as s:
        return list(s.scalars(select(Individual).where(Individual.job_id == job_id)))


def _events(db, job_id) -> list[JobEvent]:
    with db.transaction() as s:
        return list(
            s.scalars(select(JobEvent).where(JobEvent.job_id == job_id).order_by(JobEvent.seq))
        )


def _assert_same_result(result: dict, ref) -> None:
    opt_result, _names = ref
    assert result["best_error"] == pytest.approx(opt_result.best_error, rel=1e-12)
    found = np.array(list(result["cvs"].values()))
    np.testing.assert_allclose(found, opt_result.best_x, rtol=1e-12)
    assert result["generations"] == opt_result.generations
    assert result["evaluations"] == opt_result.evaluations
    assert result["stop_reason"] == opt_result.stop_reason


def test_job_reproduces_the_library_run(service, executor, reference):
    """Same seed, same spec: the service ends with the library's best individual, one final
    row per (generation, index), and a gap-free event log with each fitness exactly once."""
    db, settings = service
    job_id = _submit(db, settings)
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    assert status == JobStatus.COMPLETED
    job = _job(db, job_id)
    _assert_same_result(job.result, reference)
    assert job.objective["names"] == reference[1]  # critical_speed dropped (understeer)
    rows = _rows(db, job_id)
    keys = [(r.generation, r.index) for r in rows]
    assert len(keys) == len(set(keys)) == job.result["evaluations"]
    assert all(r.status in (IndividualStatus.DONE, IndividualStatus.INVALID) for r in rows)
    assert min(r.error for r in rows) == job.result["best_error"]
    terms = sum(row["error"] for row in job.result["omc_table"])
    assert terms == pytest.approx(job.result["best_error"], rel=1e-9)
    events = _events(db, job_id)
    assert [e.seq for e in events] == list(range(1, len(events) + 1))
    fitness = [
        (e.payload["generation"], e.payload["index"]) for e in events if e.kind == "individual"
    ]
    assert sorted(fitness) == sorted(keys)
    assert [e.payload["status"] for e in events if e.kind == "status"] == [
        "QUEUED", "RUNNING", "COMPLETED",
    ]  # fmt: skip


def test_the_live_optimizer_is_reused_between_generations(service, executor, monkeypatch):
    """An undisturbed CMA-ES job never restores its driver from the stored text (a restore
    replays the whole history: quadratic in the generations), and still ends with the
    library run's best individual; a new coordinator taking over mid-job restores once."""
    import services.coordinator.loop as loop

    db, settings = service
    data = {**SPEC, "optimizer": {"strategy": "cmaes",
                                  "settings": {"popsize": 6, "max_generations": 5}}}  # fmt: skip
    restores: list[int] = []
    real = loop.restored_driver
    monkeypatch.setattr(loop, "restored_driver", lambda *a: restores.append(1) or real(*a))
    job_id = _submit(db, settings, data)
    assert Coordinator(db, executor, settings).run_until_finished(job_id) == JobStatus.COMPLETED
    assert restores == []
    _assert_same_result(_job(db, job_id).result, library_run(data))
    # a second coordinator mid-job: its cache is empty, so it restores from the database
    job2 = _submit(db, settings, data)
    first = Coordinator(db, executor, settings)
    first.start()
    for _ in range(5000):  # until generation 2 is stored (generations 0 and 1 told)
        first.run_once()
        with db.transaction() as s:
            if s.scalar(select(func.count()).select_from(Generation)
                        .where(Generation.job_id == job2)) >= 3:  # fmt: skip
                break
        executor.wait(0.02)
    first.release()
    assert Coordinator(db, executor, settings).run_until_finished(job2) == JobStatus.COMPLETED
    assert restores == [1]
    assert _job(db, job2).result["best_error"] == _job(db, job_id).result["best_error"]


def test_crash_mid_generation_resumes_to_the_same_result(service, reference):
    """A coordinator (and its process pool) dying mid-generation loses nothing: the next one
    reclaims the dead process's leases and finishes with the uninterrupted run's result."""
    db, settings = service
    job_id = _submit(db, settings)
    first = LocalExecutor(2)
    coord = Coordinator(db, first, settings)
    coord.start()
    for _ in range(2000):
        coord.run_once()
        with db.transaction() as s:
            gens = s.scalar(select(func.count()).select_from(Generation).where(
                Generation.job_id == job_id))  # fmt: skip
            leased = s.scalar(select(func.count()).select_from(Individual).where(
                Individual.job_id == job_id, Individual.generation == 1,
                Individual.status == IndividualStatus.LEASED))  # fmt: skip
        if gens >= 2 and leased:
            break
        first.wait(0.02)
    else:
        pytest.fail("generation 1 was never dispatched")
    first.close()  # the crash: in-flight batches and unstored results are gone
    assert _job(db, job_id).status == JobStatus.RUNNING
    second = LocalExecutor(2)
    try:
        status = Coordinator(db, second, settings).run_until_finished(job_id, timeout_s=300)
    finally:
        second.close()
    assert status == JobStatus.COMPLETED
    _assert_same_result(_job(db, job_id).result, reference)
    rows = _rows(db, job_id)
    keys = [(r.generation, r.index) for r in rows]
    assert len(keys) == len(set(keys))
    assert max(r.attempt for r in rows if r.generation == 1) == 2  # re-leased once


def test_lost_batches_are_retried_then_fail_the_job(service, executor):
    """A batch that never returns is re-dispatched after its lease expires; after
    ``max_attempts`` the job ends FAILED naming the lost individual. A lost batch is never a
    result: its row is ABANDONED without an error value and no generation is told."""
    db, settings = service
    # the lease outlasts a real batch (the others return in time), not the lost one
    settings = settings.model_copy(update={"lease_s": 2.5, "max_attempts": 2,
                                           "batches_per_worker": 16})  # fmt: skip
    data = {**SPEC, "optimizer": {"strategy": "ga", "settings": {
        "pop0": 6, "pop_min": 4, "max_generations": 2}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    coord = Coordinator(db, DroppingExecutor(executor, set()), settings)
    coord.run_once()  # starts the job: generation 0 exists, nothing dispatched yet
    assert all(r.status == IndividualStatus.PENDING for r in _rows(db, job_id))
    lost_row = min(_rows(db, job_id), key=lambda r: r.index)
    coord.executor.lost = {lost_row.id}
    status = coord.run_until_finished(job_id, timeout_s=120)
    assert status == JobStatus.FAILED
    job = _job(db, job_id)
    assert job.error_message.startswith(
        "generation 0: 1 individual(s) (index 0 first) got no result in 2 attempts"
    ), job.error_message
    row = next(r for r in _rows(db, job_id) if r.id == lost_row.id)
    assert row.status == IndividualStatus.ABANDONED and row.error is None
    assert row.attempt == 2 and coord.executor.dropped == 2
    others = [r for r in _rows(db, job_id) if r.id != lost_row.id]
    assert all(r.status in (IndividualStatus.DONE, IndividualStatus.INVALID) for r in others)
    assert all(r.error is None for r in others)  # generation 0 was never told
    with db.transaction() as s:
        told = s.scalar(select(func.count()).select_from(Generation).where(
            Generation.job_id == job_id, Generation.status == "EVALUATED"))  # fmt: skip
    assert told == 0 and job.objective.get("ranges") is None and job.result is None
    statuses = [e.payload["status"] for e in _events(db, job_id) if e.kind == "status"]
    assert statuses == ["QUEUED", "RUNNING", "FAILED"]


def test_cancel_stops_dispatch(service, executor):
    """Cancelling a running job ends it CANCELLED at the next pass; no generation follows."""
    db, settings = service
    data = {**SPEC, "optimizer": {"strategy": "ga", "settings": {
        "pop0": 6, "pop_min": 4, "max_generations": 50}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    coord = Coordinator(db, executor, settings)
    for _ in range(2000):
        coord.run_once()
        with db.transaction() as s:
            evaluated = s.scalar(select(func.count()).select_from(Generation).where(
                Generation.job_id == job_id, Generation.status == "EVALUATED"))  # fmt: skip
        if evaluated:
            break
        executor.wait(0.02)
    with db.transaction() as s:
        assert cancel_job(s, s.get(Job, job_id))
        n_gen = s.scalar(select(func.count()).select_from(Generation).where(
            Generation.job_id == job_id))  # fmt: skip
    coord.run_once()
    assert _job(db, job_id).status == JobStatus.CANCELLED
    for _ in range(20):  # late results are dropped, nothing advances
        coord.run_once()
        executor.wait(0.05)
    with db.transaction() as s:
        assert s.scalar(select(func.count()).select_from(Generation).where(
            Generation.job_id == job_id)) == n_gen  # fmt: skip
        assert not cancel_job(s, s.get(Job, job_id))  # terminal: nothing to cancel
    kinds = [e.payload.get("status") for e in _events(db, job_id) if e.kind == "status"]
    assert kinds[-2:] == ["CANCELLING", "CANCELLED"]


def test_running_job_quota_leaves_the_database_unchanged(service):
    db, settings = service
    settings = settings.model_copy(update={"max_running_jobs_per_user": 1})
    _submit(db, settings)
    with pytest.raises(QuotaError, match="limit 1"):
        _submit(db, settings)
    with db.transaction() as s:
        assert s.scalar(select(func.count()).select_from(Job)) == 1
        assert s.scalar(select(func.count()).select_from(JobEvent)) == 1


def test_results_are_first_writer_wins(service, executor):
    """A batch delivered twice (with different numbers) is stored once: the first result."""
    db, settings = service
    job_id = _submit(db, settings)
    coord = Coordinator(db, executor, settings)
    coord._begin(job_id)
    rows = sorted(_rows(db, job_id), key=lambda r: r.index)[:2]
    k = len(_job(db, job_id).objective["names"])
    first = BatchResult(job_id, 0, [r.id for r in rows], [[1.0] * k, [2.0] * k],
                        ["DONE", "DONE"], [None, None], 0.1)  # fmt: skip
    second = BatchResult(job_id, 0, [r.id for r in rows], [[9.0] * k, [9.0] * k],
                         ["DONE", "DONE"], [None, None], 0.1)  # fmt: skip
    assert coord.store_results(first) == 2
    assert coord.store_results(second) == 0
    stored = sorted(_rows(db, job_id), key=lambda r: r.index)[:2]
    assert [r.omc[0] for r in stored] == [1.0, 2.0]
    assert _job(db, job_id).evaluations == 2
    assert math.isfinite(stored[0].eval_s)


def test_idle_passes_read_the_version_only_and_still_see_every_change(service):
    """While a batch runs, the loop's passes read the job's (status, version) and nothing
    else; a stored result, a lease that expires without a version change (a worker's claim
    shortens the queue lease) and a cancel are each acted on at the next due pass."""
    import time

    from sqlalchemy import event

    from services.results_store import claim_rows, store_batch_results
    from tests.services.doubles import HoldingQueue

    db, settings = service
    settings = settings.model_copy(update={"idle_recheck_s": 0.5})
    data = {**SPEC, "optimizer": {"strategy": "ga", "settings": {
        "pop0": 6, "pop_min": 6, "max_generations": 3}}}  # fmt: skip
    job_id = _submit(db, settings, data)
    queue = HoldingQueue(slots=2)
    coord = Coordinator(db, queue, settings)
    for _ in range(5):
        coord.run_once()
    first, second = queue.requests
    statements: list[str] = []
    listener = lambda *a: statements.append(a[2])  # noqa: E731 (conn, cursor, statement, …)
    event.listen(db.engine, "before_cursor_execute", listener)
    try:
        coord.run_once()  # the first idle pass checks in full, the next ones do not
        statements.clear()
        coord.run_once()
        assert statements and not any("individuals" in q for q in statements), statements
        assert len([q for q in statements if "FROM jobs" in q]) == 2  # held jobs; (status, version)

        k = len(_job(db, job_id).objective["names"])
        claimed = claim_rows(db, job_id, first.ids, "w1", 600.0, 3)
        rows = [[1.0] * k for _ in claimed]
        assert store_batch_results(db, BatchResult(job_id, 0, first.ids, rows,
                                                   ["DONE"] * len(rows), [None] * len(rows),
                                                   0.1)) == len(rows)  # fmt: skip
        statements.clear()
        coord.run_once()  # the stored result bumped the version: a full pass
        assert any("individuals" in q for q in statements)
    finally:
        event.remove(db.engine, "before_cursor_execute", listener)

    assert claim_rows(db, job_id, second.ids, "w2", 0.2, 3)  # a short lease, no version bump
    coord.run_once()
    time.sleep(0.6)  # the lease expired and idle_recheck_s passed
    queue.requests.clear()
    coord.run_once()
    assert {r.status for r in _rows(db, job_id) if r.id in second.ids} == {"LEASED"}
    assert sorted(i for r in queue.requests for i in r.ids) == sorted(second.ids)  # re-sent
    assert {r.attempt for r in _rows(db, job_id) if r.id in second.ids} == {1}

    with db.transaction() as s:
        assert cancel_job(s, s.get(Job, job_id))
    coord.run_once()
    assert _job(db, job_id).status == JobStatus.CANCELLED


AUTO_SPEC = {**SPEC, "optimizer": {"strategy": "auto", "settings": {
    "init_samples": 8, "global_generations": 2, "handover_tol": 0.0,
    "global_settings": {"popsize": 6}, "starts": 2, "max_generations": 9,
    "target_error": 0.0}}}  # fmt: skip


def _stored_generations(db, job_id) -> list[Generation]:
    with db.transaction() as s:
        return list(s.scalars(select(Generation).where(Generation.job_id == job_id)
                              .order_by(Generation.number)))  # fmt: skip


@pytest.mark.parametrize("take_over_at", [2, 5])  # stored generations: global / local phase
def test_an_auto_job_taken_over_in_either_phase_ends_as_the_library_run(
    service, executor, take_over_at
):
    """``auto`` through the service: the library run's result; every generation row names
    the phase that asked it (start, global, local) and the least-squares start; a second
    coordinator taking over in the global or the local phase restores the composite from
    the database and ends with the same result."""
    db, settings = service
    ref = library_run(AUTO_SPEC)
    job_id = _submit(db, settings, AUTO_SPEC)
    first = Coordinator(db, executor, settings)
    first.start()
    for _ in range(5000):
        first.run_once()
        if len(_stored_generations(db, job_id)) >= take_over_at + 1:
            break
        executor.wait(0.02)
    first.release()
    assert _job(db, job_id).status == JobStatus.RUNNING
    assert Coordinator(db, executor, settings).run_until_finished(job_id) == JobStatus.COMPLETED
    _assert_same_result(_job(db, job_id).result, ref)
    gens = _stored_generations(db, job_id)
    phases = [(g.phase, g.lsq_start) for g in gens]
    assert phases == [(h.phase, h.start) for h in ref[0].history]
    assert phases[:3] == [("start", None), ("global", None), ("global", None)]
    assert all(p == "local" and k in (0, 1) for p, k in phases[3:])


def test_a_generation_stored_before_drivers_resumes_to_the_same_result(service, reference):
    """A database written by the version before job drivers holds the optimizer's own JSON
    in ``generations.optimizer_state``: a coordinator of this version wraps it (with the job's
    objective) and ends with the uninterrupted run's result."""
    import json

    db, settings = service
    job_id = _submit(db, settings)
    first = LocalExecutor(2)
    coord = Coordinator(db, first, settings)
    coord.start()
    for _ in range(5000):  # until generation 2 is stored
        coord.run_once()
        with db.transaction() as s:
            gen = s.scalars(select(Generation).where(
                Generation.job_id == job_id, Generation.number == 2)).first()  # fmt: skip
            if gen is not None:
                state = json.loads(gen.optimizer_state)
                assert state["kind"] == "optimize"
                gen.optimizer_state = json.dumps(state["optimizer"])  # the old format
                break
        first.wait(0.02)
    else:
        pytest.fail("generation 2 was never stored")
    coord.release()
    first.close()
    second = LocalExecutor(2)
    try:
        status = Coordinator(db, second, settings).run_until_finished(job_id, timeout_s=300)
    finally:
        second.close()
    assert status == JobStatus.COMPLETED, _job(db, job_id).error_message
    _assert_same_result(_job(db, job_id).result, reference)
