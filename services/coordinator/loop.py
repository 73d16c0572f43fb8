"""The coordinator: a generic executor of job drivers' plans over database rows, whose only
state is the database (ADR 0021).

Per pass (:meth:`Coordinator.run_once`) it

1. stores the batches the executor finished (first-writer-wins on each individual row);
2. for every job it holds (:mod:`services.job_leases`): starts QUEUED jobs (the driver of
   :mod:`services.drivers`, its first plan stored as generation 0), finishes CANCELLING
   ones, reclaims expired leases (attempts used up → the job FAILED: an exception or a lost
   batch is never a result), and when a generation has no open row left tells the driver —
   restored from the JSON state stored with that generation — and in the same transaction
   stores what it told (:func:`services.rows.store_told`) and its next plan (more rows of
   the same generation, the next generation) or the job's result;
3. leases the PENDING rows in batches sized to the executor's worker count and submits them.

A driver's slow preparation (a meta-model fit) runs on a background thread; the job waits,
the others go on. Crash safety: every step is one transaction; a generation's state is the
driver's right after the plan that created it, and a driver restored from it continues
bit-identically, so a coordinator restarted at any point redoes the interrupted step with
identical output.
"""

from __future__ import annotations

import json
import logging
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

from sqlalchemy import exc as sa_exc
from sqlalchemy import select
from sqlalchemy.orm import Session, defer

from analysis.drivers import DriverError, JobDriver, Plan
from services import rows as store
from services.config import Settings
from services.context import JobContext
from services.db.engine import Database
from services.db.events import append_event, append_events
from services.db.models import Job, utcnow
from services.drivers import job_driver, job_objective, restored_driver
from services.evaluation import BatchRequest, BatchResult, describe_exception
from services.executors.base import Executor
from services.job_leases import claim_jobs, release_jobs
from services.job_result import job_result
from services.objective import omc_matrix
from services.results_store import fail_job, record_batch_failure, store_batch_results
from services.spec import JobSpec
from services.states import ACTIVE_JOB, GenerationStatus, JobStatus, move

log = logging.getLogger("tireopt.coordinator")

#: Database errors of the connection, not of the job's data: a restarted or busy server, a
#: lock timeout, a dropped connection (a data error fails the job instead).
TRANSIENT_DB_ERRORS = (sa_exc.OperationalError, sa_exc.InterfaceError, sa_exc.TimeoutError,
                       sa_exc.DisconnectionError)  # fmt: skip
_WAIT = object()  #: a driver's preparation is still running


class Coordinator:
    """Drives every active job of the database with one executor.

    ``job_ids`` restricts it to these jobs (``tireopt optimize`` runs one); ``on_generation``
    is called ``(job_id, summary)`` after each told generation, ``on_failure`` ``(job_id,
    {generation, error, retry})`` when a batch of this executor raised.
    """

    def __init__(self, db: Database, executor: Executor, settings: Settings, *,
                 job_ids: list[str] | None = None,
                 on_generation: Callable[[str, dict], None] | None = None,
                 on_failure: Callable[[str, dict], None] | None = None) -> None:  # fmt: skip
        self.db, self.executor, self.settings, self.job_ids = db, executor, settings, job_ids
        self.on_generation, self.on_failure = on_generation, on_failure
        self.id = f"coordinator-{uuid.uuid4().hex[:12]}"
        self._stop = threading.Event()
        #: job id -> (the state text it stored last, that driver): the next tell reuses the
        #: live object (and its fitted model) while the stored generation holds that text.
        self._live: dict[str, tuple[str, JobDriver]] = {}
        #: job id -> ((status, version) an idle pass saw, monotonic time a full pass is due).
        self._idle: dict[str, tuple[tuple, float]] = {}
        #: job id -> (the state it prepares, the running preparation).
        self._work: dict[str, tuple[str, Future]] = {}
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="driver-prepare")

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Take over after a previous process (:meth:`Executor.take_over`)."""
        with self.db.transaction() as s:
            n = self.executor.take_over(s, self.id)
        if n:
            log.info("reclaiming %d individuals leased by a previous process", n)

    def stop(self) -> None:
        self._stop.set()

    def release(self) -> None:
        release_jobs(self.db, self.id)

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
        """One pass over stored results and held jobs; True if anything happened. Jobs are
        isolated: what one raises fails that job with the cause (:meth:`_isolated`)."""
        busy = False
        for res in self.executor.completed():
            busy = True
            self._isolated(res.job_id, lambda res=res: self.store_results(res) > 0)
        for job_id in claim_jobs(self.db, self.id, self.settings.job_lease_s, self.job_ids):
            busy |= self._isolated(job_id, lambda job_id=job_id: self._step(job_id))
        return busy

    def _isolated(self, job_id: str, step: Callable[[], bool]) -> bool:
        """``step()`` of one job. A lost or busy database connection is nobody's fault: the
        job is retried at the next pass (every step is one transaction). Anything else ends
        the job FAILED with the exception and where it was raised."""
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

    def _step(self, job_id: str) -> bool:
        with self.db.transaction() as s:
            status, version = s.execute(
                select(Job.status, Job.version).where(Job.id == job_id)).one()  # fmt: skip
        work = self._work.get(job_id)
        if status == JobStatus.RUNNING and work is not None and not work[1].done():
            return False  # its driver's preparation runs on the background thread
        fingerprint = (status, version)
        if status == JobStatus.RUNNING and work is None and self._unchanged(job_id, fingerprint):
            return False
        self._idle.pop(job_id, None)
        try:
            if status == JobStatus.QUEUED:
                self._begin(job_id)
                return True
            if status == JobStatus.CANCELLING:
                self._end(job_id, JobStatus.CANCELLING, JobStatus.CANCELLED, "cancelled")
                return True
            if status == JobStatus.RUNNING:
                busy = self._reclaim(job_id) | self._advance(job_id) | self._dispatch(job_id)
                if not busy:  # nothing to do until a result, a status change or an expiry
                    self._idle[job_id] = (fingerprint, self._recheck_due(job_id))
                return busy
        except DriverError as exc:
            self._fail(job_id, str(exc))
            return True
        return False

    def _unchanged(self, job_id: str, fingerprint: tuple) -> bool:
        """True if the job's (status, version) is what the last idle pass saw and no lease
        of it has expired since (every stored result and status change bumps the version)."""
        seen = self._idle.get(job_id)
        return seen is not None and seen[0] == fingerprint and time.monotonic() < seen[1]

    def _recheck_due(self, job_id: str) -> float:
        with self.db.transaction() as s:
            return time.monotonic() + store.idle_until(s, job_id, self.settings.idle_recheck_s)

    # ------------------------------------------------------------------ job steps
    def _begin(self, job_id: str) -> None:
        """QUEUED → RUNNING: targets (simulated if from a tire), the driver's first plan."""
        with self.db.transaction() as s:
            job = s.get(Job, job_id)
            spec, ctx = JobSpec.model_validate(job.spec), JobContext.from_stored(job.context)
        ctx, objective, dropped = job_objective(spec, ctx)
        driver = job_driver(spec, ctx, objective)
        plan, state = driver.plan(), json.dumps(driver.state())
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != JobStatus.QUEUED:  # cancelled meanwhile, or another coordinator
                return
            job.objective, job.context = objective, ctx.stored()
            move(job, JobStatus.RUNNING)
            job.started_at = utcnow()
            store.insert_generation(s, job, 0, plan, state)
            append_event(
                s,
                job_id,
                "status",
                {"status": JobStatus.RUNNING, **({"dropped_omc": dropped} if dropped else {})},
            )
        self._live[job_id] = (state, driver)
        log.info("job %s started", job_id)

    def _advance(self, job_id: str) -> bool:
        """Tell the driver when the current generation has no open row left; store what it
        told and its next plan, or the job's result."""
        summary = None
        with self.db.transaction() as s:
            job = _job(s, job_id, lock=True)
            gen = store.latest_generation(s, job_id)
            if (job.status != JobStatus.RUNNING or gen.status != GenerationStatus.EVALUATING
                    or store.open_rows(s, job_id, gen.number)):  # fmt: skip
                return False
            driver = self._restore(job, gen.optimizer_state)
            plan = driver.plan()
            rows = store.generation_rows(s, job_id, gen.number)
            omc = omc_matrix([rows[i].omc for i in plan.selected()], len(job.objective["names"]))
            events: list = []
            store.complete_objective(job, gen.number, rows, events)
            prepared = self._prepared(job_id, gen.optimizer_state, driver, omc)
            if prepared is _WAIT:
                append_events(s, job_id, events)
                return bool(events)
            driver.set_elapsed((utcnow() - (job.started_at or job.created_at)).total_seconds())
            told = driver.tell(omc, prepared)
            store.store_told(rows, told, events)
            if told.closed:
                summary = store.close_generation(job, gen, told)
                events.append(("generation", summary))
            state = self._next(s, job, gen, rows, driver, events)
            append_events(s, job_id, events)
        if state is not None:
            self._live[job_id] = (state, driver)
        if summary is not None and self.on_generation is not None:
            self.on_generation(job_id, summary)
        return True

    def _next(self, s: Session, job: Job, gen, rows: list, driver: JobDriver,
              events: list) -> str | None:  # fmt: skip
        """After a tell: the driver's next plan stored (re-opened rows, or a new generation)
        or the job completed; the driver's new state (None once done)."""
        if driver.done:
            self._complete(s, job, driver, events)
            return None
        plan: Plan = driver.plan()
        state = json.dumps(driver.state())
        if plan.new_generation:
            store.insert_generation(s, job, gen.number + 1, plan, state)
        else:
            store.reopen(job, gen, rows, plan)
            gen.optimizer_state = state
        return state

    def _complete(self, s: Session, job: Job, driver: JobDriver, events: list) -> None:
        move(job, JobStatus.COMPLETED)
        job.finished_at = utcnow()
        job.result = job_result(s, job, JobStatus.COMPLETED, driver.stop_reason, driver)
        events.append(("status", {"status": JobStatus.COMPLETED,
                                  "best_error": job.result["best_error"]}))  # fmt: skip
        self._forget(job.id)

    def _restore(self, job: Job, state: str) -> JobDriver:
        """The driver of a stored generation: the live object if it wrote exactly ``state``
        (restoring it would give the same, ADR 0006's exact resume), else restored from the
        text. Taken out of the cache: a failed tell cannot leave a told object behind."""
        hit = self._live.pop(job.id, None)
        if hit is not None and hit[0] == state:
            return hit[1]
        return restored_driver(state, job.objective, JobContext.from_stored(job.context))

    def _prepared(self, job_id: str, state: str, driver: JobDriver, omc):
        """The value of the driver's preparation for ``omc``, :data:`_WAIT` while it runs on
        the background thread (the live driver is kept meanwhile), None if it needs none."""
        work = driver.prepare(omc)
        if work is None:
            return None
        running = self._work.get(job_id)
        self._live[job_id] = (state, driver)
        if running is None or running[0] != state:
            self._work[job_id] = (state, self._pool.submit(work))
            return _WAIT
        if not running[1].done():
            return _WAIT
        del self._work[job_id]
        self._live.pop(job_id, None)
        return running[1].result()  # raises what the preparation raised

    def _end(self, job_id: str, was: JobStatus, status: JobStatus, reason: str) -> None:
        """CANCELLING → CANCELLED at once; results still in flight are dropped on arrival."""
        self._forget(job_id)
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != was:
                return
            move(job, status)
            job.finished_at = utcnow()
            job.result = job_result(s, job, status, reason, None)
            append_event(s, job_id, "status", {"status": status})
        log.info("job %s %s", job_id, status.lower())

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
        with self.db.transaction() as s:
            busy, failed = store.reclaim_expired(s, job_id, self.settings.max_attempts)
        if failed is not None:
            self._forget(job_id)
            log.warning("job %s failed: %s", job_id, failed)
        return busy

    def _dispatch(self, job_id: str) -> bool:
        """Lease the PENDING rows in batches and submit them."""
        with self.db.transaction() as s:
            job = _job(s, job_id, lock=True)
            if job.status != JobStatus.RUNNING:
                return False
            batches = store.lease_pending(
                s, job, self.executor.lease(utcnow(), self.settings),
                self.executor.slots * self.settings.batches_per_worker)  # fmt: skip
            requests = [BatchRequest(job_id, g, [r.id for r in b], [list(r.genome) for r in b],
                                     job.context, scope) for g, scope, b in batches]  # fmt: skip
        for req in requests:
            self.executor.submit(req)
        return bool(requests)

    # ------------------------------------------------------------------ results
    def store_results(self, res: BatchResult) -> int:
        """Write a batch's results first-writer-wins; how many rows it wrote. A batch that
        raised is recorded at once: its rows are dispatched again, or, at the attempt cap,
        the job ends FAILED with the exception."""
        if res.error is None:
            return store_batch_results(self.db, res)
        outcome = record_batch_failure(self.db, res, self.settings.max_attempts,
                                       self.executor.owner)  # fmt: skip
        log.warning("batch failed (%s): %s", outcome, res.error,
                    extra={"job_id": res.job_id, "generation": res.generation})  # fmt: skip
        if outcome == "failed":
            self._forget(res.job_id)
        if self.on_failure is not None and outcome != "ignored":
            self.on_failure(res.job_id, {"generation": res.generation, "error": res.error,
                                         "retry": outcome == "retry"})  # fmt: skip
        return 0

    def _forget(self, job_id: str) -> None:
        """Drop what this coordinator keeps in memory for a job that ended."""
        self._live.pop(job_id, None)
        self._idle.pop(job_id, None)
        self._work.pop(job_id, None)


def _job(s: Session, job_id: str, lock: bool = False) -> Job:
    """The job row without its heavy columns (the spec holds the tires' .tir texts, the
    result), locked ``FOR UPDATE`` when ``lock``; a deferred column loads on first read."""
    return s.get(Job, job_id, with_for_update=lock, options=(defer(Job.spec), defer(Job.result)))


__all__ = ["Coordinator"]
