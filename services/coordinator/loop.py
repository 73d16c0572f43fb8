"""The GA coordinator: a long-lived loop whose only state is the database.

Per pass (:meth:`Coordinator.run_once`) it

1. stores the batches the executor finished (first-writer-wins on each individual row);
2. for every active job: starts QUEUED jobs (simulates the target tire if the targets come
   from one, asks generation 0), finishes CANCELLING ones, reclaims expired leases (attempts
   exhausted → the job FAILED: an exception or a lost batch is never a result), and when a
   generation has no open individual left
   (a count of rows) tells the optimizer — restored from the JSON state stored with that
   generation — and in the same transaction stores the next generation or the job's result;
3. leases the PENDING individuals of each running generation in batches sized to the
   executor's worker count and submits them.

Crash safety: every step is one transaction; a generation's optimizer state is the state
right after the ``ask`` that created it, and generation g's randomness derives from
(seed, g) (``ga``), so a coordinator restarted at any point redoes the interrupted step with
identical output. Individuals evaluate independently of their batch (per-individual
integration), so the same seed gives the same best individual however batches were cut.
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
import uuid
from collections.abc import Callable
from datetime import timedelta

import numpy as np
from sqlalchemy import exc as sa_exc
from sqlalchemy import func, insert, or_, select, update
from sqlalchemy.orm import Session, defer

from analysis.drivers import StudyDriver
from ga.base import Optimizer, SettingsError
from ga.factory import make_optimizer, needs_objective, optimizer_from_json
from services.config import Settings
from services.coordinator import surrogate as sg
from services.coordinator import surrogate_lsq as sgl
from services.db.engine import Database
from services.db.events import append_event, append_events
from services.db.models import Generation, Individual, Job, utcnow
from services.evaluation import BatchRequest, BatchResult, describe_exception, simulate_tire_omc
from services.executors.base import Executor
from services.objective import complete_ranges, objective_of, omc_matrix
from services.results import build_result
from services.results_store import (
    fail_job,
    fail_lost_rows,
    individual_payload,
    record_batch_failure,
    store_batch_results,
)
from services.spec import STUDY_KINDS, JobSpec, objective_from_spec
from services.states import (
    ACTIVE_JOB,
    GenerationStatus,
    IndividualStatus,
    JobStatus,
    move,
    moving,
)

log = logging.getLogger("tireopt.coordinator")

#: Database errors of the connection, not of the job's data: a restarted or busy server, a
#: lock timeout, a dropped connection (a data error, e.g. a value a column refuses, fails
#: the job instead).
TRANSIENT_DB_ERRORS = (sa_exc.OperationalError, sa_exc.InterfaceError, sa_exc.TimeoutError,
                       sa_exc.DisconnectionError)  # fmt: skip

_OPEN = (IndividualStatus.PENDING, IndividualStatus.LEASED)


class Coordinator:
    """Drives every active job of the database with one executor.

    Parameters
    ----------
    db:
        The service database.
    executor:
        Where batches run (:class:`services.executors.LocalExecutor` by default).
    settings:
        Lease time, attempt cap, poll interval, batches per worker.
    job_ids:
        Restrict to these jobs (``tireopt optimize`` runs one job); default: all.
    on_generation:
        Callback ``(job_id, summary dict)`` after each generation is told (progress bars).
    on_failure:
        Callback ``(job_id, {generation, error, retry})`` when a batch of this executor
        raised, at once (the CLI prints it).
    """

    def __init__(
        self,
        db: Database,
        executor: Executor,
        settings: Settings,
        *,
        job_ids: list[str] | None = None,
        on_generation: Callable[[str, dict], None] | None = None,
        on_failure: Callable[[str, dict], None] | None = None,
    ) -> None:
        self.db = db
        self.executor = executor
        self.settings = settings
        self.job_ids = job_ids
        self.on_generation = on_generation
        self.on_failure = on_failure
        self.id = f"coordinator-{uuid.uuid4().hex[:12]}"
        self._stop = threading.Event()
        self.models = sg.ModelCache()  #: meta-models of surrogate-assisted jobs
        #: job id -> (the optimizer state text it stored last, that optimizer): the next tell
        #: reuses the live object when the stored generation still holds that exact text
        #: (CMA-ES restores by replaying its whole history: O(generations) per restore).
        self._live: dict[str, tuple[str, Optimizer]] = {}
        #: job id -> ((status, version) an idle pass saw, monotonic time a full pass is due):
        #: the passes in between read two columns instead of the job's rows.
        self._idle: dict[str, tuple[tuple, float]] = {}
        self._assisted_jobs: dict[str, bool] = {}

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Take over after a previous process (:meth:`Executor.take_over`: the local pool's
        leases died with it; a queue's survive, and other replicas may be alive)."""
        with self.db.transaction() as s:
            n = self.executor.take_over(s, self.id)
        if n:
            log.info("reclaiming %d individuals leased by a previous process", n)

    def stop(self) -> None:
        self._stop.set()

    def run_forever(self) -> None:
        """Loop until :meth:`stop`; a pass that finds nothing to do waits ``poll_s``."""
        self.start()
        while not self._stop.is_set():
            try:
                busy = self.run_once()
            except Exception:  # keep serving other jobs; the failed step is retried
                log.exception("coordinator pass failed")
                busy = False
            if not busy:
                self.executor.wait(self.settings.poll_s)
        self.release()

    def run_until_finished(self, job_id: str, timeout_s: float | None = None) -> str:
        """Run passes until ``job_id`` is terminal; return its status."""
        self.start()
        t0 = time.monotonic()
        try:
            while True:
                self.run_once()
                with self.db.transaction() as s:
                    status = s.get(Job, job_id).status
                if status not in ACTIVE_JOB:
                    return status
                if timeout_s is not None and time.monotonic() - t0 > timeout_s:
                    raise TimeoutError(f"job {job_id} still {status} after {timeout_s:g} s")
                self.executor.wait(self.settings.poll_s)
        finally:
            self.release()

    # ------------------------------------------------------------------ one pass
    def run_once(self) -> bool:
        """One pass over stored results and active jobs; True if anything happened.

        Jobs are isolated (issue 21): an exception while starting, advancing or finishing one
        job fails that job with the cause (:meth:`_isolated`); the others go on.
        """
        busy = False
        for res in self.executor.completed():
            busy = True
            self._isolated(res.job_id, lambda res=res: self.store_results(res) > 0)
        for job_id in self._active_jobs():
            busy |= self._isolated(job_id, lambda job_id=job_id: self._step(job_id))
        return busy

    def _isolated(self, job_id: str, step: Callable[[], bool]) -> bool:
        """``step()`` of one job (its :meth:`_step`, or storing one of its batches), with
        what it raises kept to this job.

        A lost or busy database connection (:data:`TRANSIENT_DB_ERRORS`) is nobody's fault:
        the job is left as it is and retried at the next pass (every step is one
        transaction, so nothing half-done remains). Anything else ends the job FAILED with
        the exception and where it was raised (:func:`services.evaluation.describe_exception`).
        """
        try:
            return step()
        except TRANSIENT_DB_ERRORS:
            log.warning("job %s: database unavailable; retried at the next pass", job_id,
                        exc_info=True, extra={"job_id": job_id})  # fmt: skip
            return False
        except Exception as exc:
            log.exception("job %s failed in the coordinator", job_id, extra={"job_id": job_id})
            try:
                self._fail(job_id, f"coordinator: {describe_exception(exc)}")
            except TRANSIENT_DB_ERRORS:
                log.warning("job %s: could not store its failure; retried", job_id)
            return True

    def _active_jobs(self) -> list[str]:
        """Active jobs this coordinator holds (claims free or expired job leases, renews its own).

        The job lease is a compare-and-set on the job row, so several coordinator replicas
        share the jobs of one database without stepping the same job twice. A pass only reads
        unless a lease is to be taken or its own is past half its time: a write to the job row
        every pass would queue behind the workers' locks on it.
        """
        now = utcnow()
        lease = timedelta(seconds=self.settings.job_lease_s)
        cond = [Job.status.in_(list(ACTIVE_JOB))]
        if self.job_ids is not None:
            cond.append(Job.id.in_(self.job_ids))
        with self.db.transaction() as s:
            rows = s.execute(
                select(Job.id, Job.created_at, Job.lease_owner, Job.lease_expires_at).where(*cond)
            ).all()  # fmt: skip
            fresh = now + lease / 2
            held = [(r.id, r.created_at) for r in rows
                    if r.lease_owner == self.id and r.lease_expires_at > fresh]  # fmt: skip
            mine = {jid for jid, _ in held}
            free = [r.id for r in rows if r.lease_owner in (None, self.id)
                    or r.lease_expires_at < now]  # fmt: skip
            wanted = [jid for jid in free if jid not in mine]
            if wanted:
                held += s.execute(
                    update(Job)
                    .where(*cond, Job.id.in_(wanted), or_(
                        Job.lease_owner.is_(None), Job.lease_owner == self.id,
                        Job.lease_expires_at < now))
                    .values(lease_owner=self.id, lease_expires_at=now + lease)
                    .returning(Job.id, Job.created_at)
                ).all()  # fmt: skip
        return [jid for jid, _ in sorted(held, key=lambda r: r[1])]

    def release(self) -> None:
        """Give up this coordinator's job leases (graceful stop)."""
        with self.db.transaction() as s:
            s.execute(
                update(Job).where(Job.lease_owner == self.id)
                .values(lease_owner=None, lease_expires_at=None)
            )  # fmt: skip

    def _step(self, job_id: str) -> bool:
        with self.db.transaction() as s:
            status, version = s.execute(
                select(Job.status, Job.version).where(Job.id == job_id)
            ).one()  # fmt: skip
            assisted = status == JobStatus.RUNNING and self._assisted(s, job_id)
        fingerprint = (status, version)
        if status == JobStatus.RUNNING and not assisted and self._unchanged(job_id, fingerprint):
            return False
        if status == JobStatus.RUNNING and assisted and self.models.fitting(job_id):
            return False  # the meta-model's fit (seconds to minutes) runs on its own thread
        self._idle.pop(job_id, None)
        try:
            if status == JobStatus.QUEUED:
                self._begin(job_id)
                return True
            if status == JobStatus.CANCELLING:
                self._cancel(job_id)
                return True
            if status == JobStatus.RUNNING:
                busy = self._reclaim(job_id)
                model = self.models.ensure(self.db, job_id) if assisted else None
                busy |= self._advance(job_id, model)
                busy |= self._dispatch(job_id)
                if not busy:  # nothing to do until a result, a status change or an expiry
                    self._idle[job_id] = (fingerprint, self._recheck_due(job_id))
                return busy
        except (_JobFailedError, sg.FitError) as exc:
            self._fail(job_id, str(exc))
            return True
        return False

    def _assisted(self, s: Session, job_id: str) -> bool:
        """Whether the job is surrogate-assisted (fixed at submission; cached)."""
        hit = self._assisted_jobs.get(job_id)
        if hit is None:
            context = s.execute(select(Job.context).where(Job.id == job_id)).scalar_one()
            hit = self._assisted_jobs[job_id] = (context or {}).get("surrogate") is not None
        return hit

    def _unchanged(self, job_id: str, fingerprint: tuple) -> bool:
        """True if the job's (status, version) is what the last idle pass saw and no lease
        of it has expired since: a full pass would find nothing to do (every stored result
        and status change bumps the version, see :mod:`services.results_store`)."""
        seen = self._idle.get(job_id)
        return seen is not None and seen[0] == fingerprint and time.monotonic() < seen[1]

    def _recheck_due(self, job_id: str) -> float:
        """Monotonic time of the next full pass of an idle job: its earliest lease expiry,
        and at most ``idle_recheck_s`` from now (a worker's claim shortens a queue lease
        without a version bump)."""
        with self.db.transaction() as s:
            expiry = s.scalar(
                select(func.min(Individual.lease_expires_at)).where(
                    Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED
                )
            )
        wait = self.settings.idle_recheck_s
        if expiry is not None:
            wait = min(wait, max(0.0, (expiry - utcnow()).total_seconds()))
        return time.monotonic() + wait

    # ------------------------------------------------------------------ job steps
    def _begin(self, job_id: str) -> None:
        """QUEUED → RUNNING: targets (simulated if from a tire), generation 0."""
        with self.db.transaction() as s:
            job = s.get(Job, job_id)
            spec = JobSpec.model_validate(job.spec)
            context = job.context
        values, dropped = None, []
        if spec.targets_from_tire is not None:
            values, missing = simulate_tire_omc(context)
            if missing and spec.targets_from_tire.omc is not None:  # named explicitly
                raise _JobFailedError(f"targets_from_tire: the target tire misses {missing[0]}")
            # default set: criteria the target tire does not have (e.g. the critical speed of
            # an understeering car) are not targets
            keep = [j for j, v in enumerate(values) if v is not None]
            dropped = [context["omc"][j] for j, v in enumerate(values) if v is None]
            if not keep:
                raise _JobFailedError("targets_from_tire: the target tire has none of the OMC")
            context = {**context, "omc": [context["omc"][j] for j in keep]}
            values = [values[j] for j in keep]
        objective = objective_from_spec(spec, values, context["omc"])
        if spec.kind in STUDY_KINDS:  # one generation: the study driver's one plan
            driver = _study_driver(spec, context)
            x, state, phase = driver.plan().designs, json.dumps(driver.state()), None
        else:
            try:
                strategy = spec.optimizer.strategy
                opt = make_optimizer(
                    strategy, spec.design_space(context["base_tire"]["parameters"]),
                    objective_of(objective) if needs_objective(strategy) else None,
                    spec.optimizer.settings, spec.seed,
                )  # fmt: skip
            except SettingsError as exc:
                raise _JobFailedError(f"optimizer.settings: {exc}") from None
            if context.get("surrogate") is not None:  # generation 0: the DoE, not asked
                x, phase = sg.doe_designs(context, spec.seed), sg.DOE
            else:
                x, phase = opt.ask(), None
            state = opt.to_json()
            self._live[job_id] = (state, opt)
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != JobStatus.QUEUED:  # cancelled meanwhile, or another coordinator
                return
            job.objective = objective
            job.context = context
            move(job, JobStatus.RUNNING)
            job.started_at = utcnow()
            self._insert_generation(
                s, job, 0, x, state, phase, asked=None if spec.kind in STUDY_KINDS else opt.asking()
            )
            payload = {"status": JobStatus.RUNNING}
            if dropped:
                payload["dropped_omc"] = dropped
            append_event(s, job_id, "status", payload)
        log.info("job %s started", job_id)

    def _insert_generation(
        self, s: Session, job: Job, number: int, x: np.ndarray, state: str,
        phase: str | None = None, extra: dict | None = None,
        asked: tuple[str | None, int | None] | None = None,
    ) -> None:  # fmt: skip
        """Generation ``number`` with its rows; ``phase``: a surrogate job's (sg module),
        ``extra``: more of its ``surrogate`` dict (an assisted lsq job's chain, sgl module),
        ``asked``: a composite strategy's phase and least-squares start
        (:meth:`ga.base.Optimizer.asking`)."""
        n = len(x)
        opt_phase, lsq_start = asked or (None, None)
        s.add(Generation(
            job_id=job.id, number=number, status=GenerationStatus.EVALUATING, size=n,
            optimizer_state=state, phase=opt_phase, lsq_start=lsq_start,
            surrogate=None if phase is None else {
                **(extra or {}), "phase": phase,
                "full": n if phase in (sg.DOE, sg.REAL, sg.JACOBIAN) else 0,
                "partial": n if phase == sg.PARTIAL else 0,
            },
        ))  # fmt: skip
        names = job.context["cv_names"]
        status = IndividualStatus.MODELED if phase == sg.MODELED else IndividualStatus.PENDING
        scope = "partial" if phase == sg.PARTIAL else None
        s.execute(  # one executemany, not n ORM objects: this is the generation's serial path
            insert(Individual.__table__),
            [
                {
                    "job_id": job.id,
                    "generation": number,
                    "index": i,
                    "genome": [float(v) for v in row],
                    "cvs": {n: float(v) for n, v in zip(names, row, strict=True)},
                    "status": status,
                    "attempt": 0,
                    "scope": scope,
                }
                for i, row in enumerate(x)
            ],
        )

    def _cancel(self, job_id: str) -> None:
        """CANCELLING → CANCELLED at once; results still in flight are dropped on arrival."""
        self._forget(job_id)
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != JobStatus.CANCELLING:
                return
            move(job, JobStatus.CANCELLED)
            job.finished_at = utcnow()
            job.result = self._result(s, job, JobStatus.CANCELLED, "cancelled")
            append_event(s, job_id, "status", {"status": JobStatus.CANCELLED})
        log.info("job %s cancelled", job_id)

    def _fail(self, job_id: str, message: str) -> None:
        """End the job FAILED with ``message`` (its open rows ABANDONED, ``fail_job``)."""
        self._forget(job_id)
        with self.db.transaction() as s:
            job = _job(s, job_id, lock=True)
            if job is None or job.status not in ACTIVE_JOB:
                return
            fail_job(s, job_id, message, utcnow())
        log.warning("job %s failed: %s", job_id, message)

    def _reclaim(self, job_id: str) -> bool:
        """Expired leases → PENDING; rows whose attempts are used up fail the job."""
        now = utcnow()
        with self.db.transaction() as s:
            expired = s.scalar(select(func.count()).select_from(Individual).where(
                Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED,
                Individual.lease_expires_at < now,
            ))  # fmt: skip
            if not expired:
                return False
        with self.db.transaction() as s:
            _job(s, job_id, lock=True)  # job row first
            rows = s.execute(
                select(Individual.id, Individual.generation, Individual.index,
                       Individual.attempt)
                .where(
                    Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED,
                    Individual.lease_expires_at < now,
                ).with_for_update(skip_locked=True)
            ).all()  # fmt: skip
            used_up = [r for r in rows if r.attempt >= self.settings.max_attempts]
            if used_up:
                message = fail_lost_rows(s, job_id, used_up, now)
                self._forget(job_id)
                log.warning("job %s failed: %s", job_id, message)
                return True
            if rows:
                s.execute(
                    update(Individual)
                    .where(Individual.id.in_([r.id for r in rows]),
                           moving(Individual.status, [IndividualStatus.LEASED],
                                  IndividualStatus.PENDING))
                    .values(status=IndividualStatus.PENDING, lease_owner=None,
                            lease_expires_at=None)
                    .execution_options(synchronize_session=False)
                )  # fmt: skip
        return True

    def _advance(self, job_id: str, model=None) -> bool:
        """Tell the optimizer when the current generation has no open individual left.

        ``model``: a surrogate-assisted job's meta-model when its phase needs it
        (:meth:`services.coordinator.surrogate.ModelCache.ensure`).
        """
        with self.db.transaction() as s:
            job = _job(s, job_id, lock=True)
            if job.status != JobStatus.RUNNING:
                return False
            gen = s.scalars(
                select(Generation).where(Generation.job_id == job_id)
                .order_by(Generation.number.desc()).limit(1)
            ).one()  # fmt: skip
            if gen.status != GenerationStatus.EVALUATING:
                return False
            open_rows = s.scalar(
                select(func.count()).select_from(Individual).where(
                    Individual.job_id == job_id, Individual.generation == gen.number,
                    Individual.status.in_(list(_OPEN)),
                )
            )  # fmt: skip
            if open_rows:
                return False
            rows = list(s.scalars(
                select(Individual).where(
                    Individual.job_id == job_id, Individual.generation == gen.number
                ).order_by(Individual.index)
            ))  # fmt: skip
            k = len(job.objective["names"])
            omc = omc_matrix([r.omc for r in rows], k)
            events = []
            if job.objective.get("study"):
                summary = self._finish_study(s, job, gen, rows, omc, events)
                append_events(s, job_id, events)
                if self.on_generation is not None:
                    self.on_generation(job_id, summary)
                return True
            if gen.number == 0 and job.objective.get("ranges") is None:
                job.objective = complete_ranges(job.objective, omc)
            phase = (gen.surrogate or {}).get("phase")
            if phase in (sg.PARTIAL, sg.MODELED, sg.JACOBIAN) and model is None:
                return False  # being fitted outside this transaction (after a restart)
            if phase in (sg.PARTIAL, sg.MODELED):
                if not sgl.assisted(job):
                    sg.rank_generation(job, gen, rows, omc, model)
                    return True
                opt = self._restore(job.id, gen.optimizer_state)
                told = sgl.modeled_jacobian(job, gen, rows, omc, model, opt)
                summary = self._tell(s, job, gen, np.full(len(rows), opt.best_error), told,
                                     events, rows=rows, model=model, opt=opt)  # fmt: skip
                append_events(s, job_id, events)
                if self.on_generation is not None:
                    self.on_generation(job_id, summary)
                return True
            if phase in (sg.CHECK, sg.FALLBACK):
                summary = self._tell_checked(s, job, gen, rows, omc, events)
                append_events(s, job_id, events)
                if summary is not None and self.on_generation is not None:
                    self.on_generation(job_id, summary)
                return True
            err = objective_of(job.objective).error(omc)
            for r, e in zip(rows, err, strict=True):
                if r.error is None:  # generation 0 (ranges were unknown) or abandoned
                    r.error = float(e)
                    events.append(("individual", individual_payload(r)))
            if phase == sg.DOE:
                if model is None:  # the DoE's errors are stored; its model is being fitted
                    append_events(s, job_id, events)
                    return bool(events)
                summary = self._finish_doe(s, job, gen, err, model, events, rows, omc)
            else:
                summary = self._tell(s, job, gen, err, omc, events, rows=rows, model=model)
            append_events(s, job_id, events)
        if self.on_generation is not None:
            self.on_generation(job_id, summary)
        return True

    def _tell(self, s: Session, job: Job, gen: Generation, err: np.ndarray, omc: np.ndarray,
              events: list, best_error: float | None = None, *, rows: list | None = None,
              model=None, opt: Optimizer | None = None) -> dict:  # fmt: skip
        """Tell the optimizer generation ``gen``'s errors; store the next generation or the
        result. ``best_error``: the generation's best simulated error (default min ``err``);
        ``rows``, ``model``: the generation's rows and the meta-model (an assisted lsq job
        decides the next generation's phase from them); ``opt``: the restored optimizer."""
        if opt is None:
            opt = self._restore(job.id, gen.optimizer_state)
        assist = sgl.Assist.before(gen, opt) if sgl.assisted(job) else None
        # the wall-clock criterion (max_wall_s) counts the job's time, evaluations included
        opt.set_elapsed((utcnow() - (job.started_at or job.created_at)).total_seconds())
        opt.tell(fitness=err, omc=omc)
        rec = opt.history[-1] if getattr(opt, "history", None) else None
        summary = self._close_generation(
            job, gen, err, float(np.min(err)) if best_error is None else best_error,
            None if rec is None else rec.mutation_rate, None if rec is None else rec.best_error,
        )  # fmt: skip
        events.append(("generation", summary))
        if opt.done:
            move(job, JobStatus.COMPLETED)
            job.finished_at = utcnow()
            job.result = self._result(s, job, JobStatus.COMPLETED, opt.stop_reason)
            events.append(("status", {"status": JobStatus.COMPLETED,
                                      "best_error": job.result["best_error"]}))  # fmt: skip
        else:
            extra = None if assist is None else assist.after(job, opt, rows, omc, model)
            asked = opt.asking()
            x = opt.ask()
            if extra is not None:
                phase = extra.pop("phase")
            else:
                phase = None if job.context.get("surrogate") is None else sg.first_phase(
                    job.context)  # fmt: skip
            state = opt.to_json()
            self._insert_generation(s, job, gen.number + 1, x, state, phase, extra, asked)
            self._live[job.id] = (state, opt)
        return summary

    def _restore(self, job_id: str, state: str) -> Optimizer:
        """The optimizer of a stored generation: the live object if it wrote exactly
        ``state`` (so restoring it would give the same, ADR 0006's exact resume), else
        restored from the text. Taken out of the cache: a failed tell cannot leave a told
        object behind."""
        hit = self._live.pop(job_id, None)
        if hit is not None and hit[0] == state:
            return hit[1]
        return optimizer_from_json(state)

    @staticmethod
    def _close_generation(
        job: Job, gen: Generation, err: np.ndarray, best_error: float,
        mutation_rate: float | None, best_so_far: float | None,
    ) -> dict:  # fmt: skip
        """Mark ``gen`` EVALUATED with its figures; its ``generation`` event payload."""
        move(gen, GenerationStatus.EVALUATED)
        gen.evaluated_at = utcnow()
        gen.best_error = best_error
        gen.median_error = float(np.median(err))
        gen.mutation_rate = mutation_rate
        return {
            "generation": gen.number, "size": gen.size, "best_error": gen.best_error,
            "median_error": gen.median_error, "mutation_rate": gen.mutation_rate,
            "best_so_far": best_so_far, "evaluations": job.evaluations,
        }  # fmt: skip

    def _finish_doe(self, s: Session, job: Job, gen: Generation, err: np.ndarray, model,
                    events: list, rows: list, omc: np.ndarray) -> dict:  # fmt: skip
        """A surrogate job's DoE is simulated: split the OMC by the gate, ask generation 1.

        A population optimizer is not told the DoE (it starts as in a plain run of the same
        seed); least squares starts from it (its generation 0, sgl module).
        """
        sg.store_split(job, model)
        best = float(np.min(err))
        summary = self._close_generation(job, gen, err, best, None, best)
        events.append(("generation", summary))
        opt = self._restore(job.id, gen.optimizer_state)
        extra = None
        if sgl.assisted(job):
            sgl.start(opt, rows, omc)
            extra = sgl.next_generation(job.context, opt, trusted=True)
        x = opt.ask()
        state = opt.to_json()
        phase = sg.first_phase(job.context) if extra is None else extra.pop("phase")
        self._insert_generation(s, job, 1, x, state, phase, extra)
        self._live[job.id] = (state, opt)
        return summary

    def _tell_checked(self, s: Session, job: Job, gen: Generation, rows: list,
                      omc: np.ndarray, events: list) -> dict | None:  # fmt: skip
        """``check``/``fallback`` complete: τ decides (module docstring of the sg module)."""
        if gen.surrogate["phase"] == sg.CHECK:
            passed = sg.close_check(gen, rows, omc, job.context["surrogate"])
            if passed is None:  # fallback: the rest are re-opened for a full run
                return None
            told, told_omc, best = passed
            return self._tell(s, job, gen, told, told_omc, events, best_error=best)
        err = np.array([r.error for r in rows], dtype=float)  # all simulated in full
        gen.surrogate = {**gen.surrogate, "mode": sg.FALLBACK}
        return self._tell(s, job, gen, err, omc, events)

    def _finish_study(self, s: Session, job: Job, gen: Generation, rows: list, omc: np.ndarray,
                      events: list) -> dict:  # fmt: skip
        """A study's only generation is stored: compute the analysis, complete the job.

        Individuals get error 0 (a study has no objective; the OMC are what it reports). An
        analysis that cannot be computed (too many missing OMC) fails the job with the reason.
        """

        spec = JobSpec.model_validate(job.spec)
        for r in rows:
            if r.error is None:
                r.error = 0.0
                events.append(("individual", individual_payload(r)))
        driver = _study_driver(spec, job.context)  # the library's (analysis.drivers)
        designs = np.array([r.genome for r in rows], dtype=float)
        if not np.array_equal(designs, driver.plan().designs):
            raise _JobFailedError(f"{spec.kind}: the stored designs are not the study's sample")
        try:
            driver.tell(omc)
        except ValueError as exc:
            raise _JobFailedError(f"{spec.kind}: {exc}") from None
        analysis = driver.result()["analysis"]
        move(gen, GenerationStatus.EVALUATED)
        gen.evaluated_at = utcnow()
        gen.best_error = gen.median_error = 0.0
        summary = {
            "generation": gen.number, "size": gen.size, "best_error": 0.0,
            "median_error": 0.0, "mutation_rate": None, "best_so_far": None,
            "evaluations": job.evaluations,
        }  # fmt: skip
        events.append(("generation", summary))
        move(job, JobStatus.COMPLETED)
        job.finished_at = utcnow()
        result = self._result(s, job, JobStatus.COMPLETED, f"{spec.kind} study complete")
        result.update(kind=spec.kind, best_error=None, cvs={}, omc_table=[], best_individual=None,
                      mf_parameters={}, analysis=analysis)  # fmt: skip
        job.result = result
        events.append(("status", {"status": JobStatus.COMPLETED, "best_error": None}))
        return summary

    def _result(self, s: Session, job: Job, status: str, stop_reason: str | None) -> dict:
        best = s.scalars(
            select(Individual).where(Individual.job_id == job.id, Individual.error.is_not(None))
            .order_by(Individual.error, Individual.generation, Individual.index).limit(1)
        ).first()  # fmt: skip
        gens = s.scalar(
            select(func.count()).select_from(Generation).where(
                Generation.job_id == job.id, Generation.status == GenerationStatus.EVALUATED
            )
        )  # fmt: skip
        start = job.started_at or job.created_at
        wall = (utcnow() - start).total_seconds()
        best_d = None
        if best is not None and job.objective and job.objective.get("ranges") is not None:
            best_d = {
                "generation": best.generation, "index": best.index, "genome": best.genome,
                "omc": best.omc, "error": best.error,
            }  # fmt: skip
        result = build_result(
            status=status, context=job.context, objective=job.objective, best=best_d,
            stop_reason=stop_reason, generations=int(gens or 0), evaluations=job.evaluations,
            wall_s=wall,
        )  # fmt: skip
        if job.context and job.context.get("surrogate") is not None:
            result["surrogate"] = sg.summary(s, job, best, self.models.get(job.id))
        return result

    def _dispatch(self, job_id: str) -> bool:
        """Lease the PENDING individuals of the current generation in batches and submit."""
        now = utcnow()
        ex = self.executor
        with self.db.transaction() as s:
            job = _job(s, job_id, lock=True)
            if job.status != JobStatus.RUNNING:
                return False
            pending = s.execute(
                select(Individual.id, Individual.generation, Individual.genome, Individual.scope)
                .where(Individual.job_id == job_id, Individual.status == IndividualStatus.PENDING)
                .order_by(Individual.generation, Individual.index)
                .with_for_update(skip_locked=True)
            ).all()  # fmt: skip
            if not pending:
                return False
            per_batch = max(  # what is pending: a new generation, re-opened or reclaimed rows
                1,
                math.ceil(len(pending) / (self.executor.slots * self.settings.batches_per_worker)),
            )
            lease = {"status": IndividualStatus.LEASED, **ex.lease(now, self.settings)}
            s.execute(  # one statement for the batch's rows (locked above)
                update(Individual)
                .where(
                    Individual.id.in_([r.id for r in pending]),
                    moving(Individual.status, [IndividualStatus.PENDING], IndividualStatus.LEASED),
                )
                .values(**lease)
                .execution_options(synchronize_session=False)
            )
            groups: dict[tuple[int, str | None], list] = {}
            for ind in pending:  # a batch has one generation and one scope
                groups.setdefault((ind.generation, ind.scope), []).append(ind)
            batches = [
                rows[i : i + per_batch]
                for rows in groups.values()
                for i in range(0, len(rows), per_batch)
            ]
            requests = [
                BatchRequest(
                    job_id,
                    b[0].generation,
                    [r.id for r in b],
                    [list(r.genome) for r in b],
                    job.context,
                    b[0].scope,
                )
                for b in batches
            ]
        for req in requests:
            self.executor.submit(req)
        return True

    # ------------------------------------------------------------------ results
    def store_results(self, res: BatchResult) -> int:
        """Write a batch's results first-writer-wins; return how many rows it wrote.

        A batch that raised is recorded at once (:func:`record_batch_failure`): its rows are
        dispatched again, or, at the attempt cap, the job ends FAILED with the exception.
        """
        if res.error is not None:
            outcome = record_batch_failure(self.db, res, self.settings.max_attempts,
                                           self.executor.owner)  # fmt: skip
            log.warning(
                "batch failed (%s): %s", outcome, res.error,
                extra={"job_id": res.job_id, "generation": res.generation},
            )  # fmt: skip
            if outcome == "failed":
                self._forget(res.job_id)
            if self.on_failure is not None and outcome != "ignored":
                self.on_failure(res.job_id, {"generation": res.generation, "error": res.error,
                                             "retry": outcome == "retry"})  # fmt: skip
            return 0
        return store_batch_results(self.db, res)

    def _forget(self, job_id: str) -> None:
        """Drop what this coordinator keeps in memory for a job that ended."""
        self._live.pop(job_id, None)
        self._idle.pop(job_id, None)
        self._assisted_jobs.pop(job_id, None)


#: The job row's columns the loop's every pass does not need (loaded on first access).
_HEAVY_COLUMNS = (defer(Job.spec), defer(Job.result))


def _study_driver(spec: JobSpec, context: dict) -> StudyDriver:
    """The study job's driver: the same object the library loop runs."""
    st = spec.study
    return StudyDriver(spec.kind, context["cv_names"], context["lb"], context["ub"],
                       context["omc"], n=st.n, seed=spec.seed, n_bootstrap=st.n_bootstrap,
                       conf=st.conf, threshold=st.threshold, model=st.model,
                       folds=st.folds)  # fmt: skip


def _job(s: Session, job_id: str, lock: bool = False) -> Job:
    """The job row without its heavy columns (the spec holds the tires' .tir texts), locked
    ``FOR UPDATE`` when ``lock``; a deferred column loads when first read in ``s``."""
    return s.get(Job, job_id, with_for_update=lock, options=_HEAVY_COLUMNS)


class _JobFailedError(Exception):
    """A job-level error that ends the job as FAILED with this message."""


__all__ = ["Coordinator"]
