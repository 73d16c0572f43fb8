"""The GA coordinator: a long-lived loop whose only state is the database.

Per pass (:meth:`Coordinator.run_once`) it

1. stores the batches the executor finished (first-writer-wins on each individual row);
2. for every active job: starts QUEUED jobs (simulates the target tire if the targets come
   from one, asks generation 0), finishes CANCELLING ones, reclaims expired leases (attempts
   exhausted → ABANDONED, penalty error), and when a generation has no open individual left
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

import logging
import math
import threading
import time
import uuid
from collections.abc import Callable
from datetime import timedelta

import numpy as np
from sqlalchemy import func, select, update
from sqlalchemy.orm import Session

from ga.base import SettingsError
from ga.factory import make_optimizer, optimizer_from_json
from services.config import Settings
from services.db.engine import Database
from services.db.events import append_event, append_events
from services.db.models import Generation, Individual, Job, utcnow
from services.evaluation import BatchRequest, BatchResult, simulate_tire_omc
from services.executors.base import Executor
from services.objective import complete_ranges, objective_of, omc_matrix
from services.results import build_result
from services.spec import JobSpec, objective_from_spec
from services.states import (
    ACTIVE_JOB,
    FINAL_INDIVIDUAL,
    GenerationStatus,
    IndividualStatus,
    JobStatus,
)

log = logging.getLogger("tireopt.coordinator")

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
    """

    def __init__(
        self,
        db: Database,
        executor: Executor,
        settings: Settings,
        *,
        job_ids: list[str] | None = None,
        on_generation: Callable[[str, dict], None] | None = None,
    ) -> None:
        self.db = db
        self.executor = executor
        self.settings = settings
        self.job_ids = job_ids
        self.on_generation = on_generation
        self.id = f"coordinator-{uuid.uuid4().hex[:12]}"
        self._stop = threading.Event()

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Take over after a previous process: its local leases died with it."""
        prefix = self.executor.lease_prefix
        if prefix is None:
            return
        with self.db.transaction() as s:
            q = (
                update(Individual)
                .where(
                    Individual.status == IndividualStatus.LEASED,
                    Individual.lease_owner.like(f"{prefix}%"),
                    Individual.lease_owner != self.executor.owner,
                )
                .values(lease_expires_at=utcnow() - timedelta(seconds=1))
            )
            n = s.execute(q).rowcount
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

    def run_until_finished(self, job_id: str, timeout_s: float | None = None) -> str:
        """Run passes until ``job_id`` is terminal; return its status."""
        self.start()
        t0 = time.monotonic()
        while True:
            self.run_once()
            with self.db.transaction() as s:
                status = s.get(Job, job_id).status
            if status not in ACTIVE_JOB:
                return status
            if timeout_s is not None and time.monotonic() - t0 > timeout_s:
                raise TimeoutError(f"job {job_id} still {status} after {timeout_s:g} s")
            self.executor.wait(self.settings.poll_s)

    # ------------------------------------------------------------------ one pass
    def run_once(self) -> bool:
        """One pass over stored results and active jobs; True if anything happened."""
        busy = False
        for res in self.executor.completed():
            busy = True
            self.store_results(res)
        for job_id in self._active_jobs():
            busy |= self._step(job_id)
        return busy

    def _active_jobs(self) -> list[str]:
        with self.db.transaction() as s:
            q = select(Job.id).where(Job.status.in_(list(ACTIVE_JOB))).order_by(Job.created_at)
            if self.job_ids is not None:
                q = q.where(Job.id.in_(self.job_ids))
            return list(s.scalars(q))

    def _step(self, job_id: str) -> bool:
        with self.db.transaction() as s:
            job = s.get(Job, job_id)
            status = job.status
        try:
            if status == JobStatus.QUEUED:
                self._begin(job_id)
                return True
            if status == JobStatus.CANCELLING:
                self._cancel(job_id)
                return True
            if status == JobStatus.RUNNING:
                busy = self._reclaim(job_id)
                busy |= self._advance(job_id)
                busy |= self._dispatch(job_id)
                return busy
        except _JobFailedError as exc:
            self._fail(job_id, str(exc))
            return True
        return False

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
        try:
            opt = make_optimizer(
                spec.optimizer.strategy, spec.design_space(), None, spec.optimizer.settings,
                spec.seed,
            )  # fmt: skip
        except SettingsError as exc:
            raise _JobFailedError(f"optimizer.settings: {exc}") from None
        x = opt.ask()
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != JobStatus.QUEUED:  # cancelled meanwhile, or another coordinator
                return
            job.objective = objective
            job.context = context
            job.status = JobStatus.RUNNING
            job.started_at = utcnow()
            self._insert_generation(s, job, 0, x, opt.to_json())
            payload = {"status": JobStatus.RUNNING}
            if dropped:
                payload["dropped_omc"] = dropped
            append_event(s, job_id, "status", payload)
        log.info("job %s started", job_id)

    def _insert_generation(self, s: Session, job: Job, number: int, x: np.ndarray, state: str):
        s.add(Generation(
            job_id=job.id, number=number, status=GenerationStatus.EVALUATING, size=len(x),
            optimizer_state=state,
        ))  # fmt: skip
        names = job.context["cv_names"]
        s.add_all(
            Individual(
                job_id=job.id,
                generation=number,
                index=i,
                genome=[float(v) for v in row],
                cvs={n: float(v) for n, v in zip(names, row, strict=True)},
                status=IndividualStatus.PENDING,
                attempt=0,
            )
            for i, row in enumerate(x)
        )

    def _cancel(self, job_id: str) -> None:
        """CANCELLING → CANCELLED at once; results still in flight are dropped on arrival."""
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status != JobStatus.CANCELLING:
                return
            job.status = JobStatus.CANCELLED
            job.finished_at = utcnow()
            job.result = self._result(s, job, JobStatus.CANCELLED, "cancelled")
            append_event(s, job_id, "status", {"status": JobStatus.CANCELLED})
        log.info("job %s cancelled", job_id)

    def _fail(self, job_id: str, message: str) -> None:
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
            if job.status not in ACTIVE_JOB:
                return
            job.status = JobStatus.FAILED
            job.error_message = message
            job.finished_at = utcnow()
            append_event(s, job_id, "status", {"status": JobStatus.FAILED, "error": message})
        log.warning("job %s failed: %s", job_id, message)

    def _reclaim(self, job_id: str) -> bool:
        """Expired leases → PENDING, or ABANDONED once the attempts are used up."""
        now = utcnow()
        with self.db.transaction() as s:
            rows = list(s.scalars(
                select(Individual).where(
                    Individual.job_id == job_id, Individual.status == IndividualStatus.LEASED,
                    Individual.lease_expires_at < now,
                )
            ))  # fmt: skip
            if not rows:
                return False
            objective = s.get(Job, job_id).objective
            known = objective is not None and objective.get("ranges") is not None
            events = []
            for ind in rows:
                ind.lease_owner = None
                ind.lease_expires_at = None
                if ind.attempt >= self.settings.max_attempts:
                    ind.status = IndividualStatus.ABANDONED
                    ind.reason = f"abandoned after {ind.attempt} attempts"
                    ind.finished_at = now
                    if known:  # else its fitness is announced when generation 0 closes
                        k = len(objective["names"])
                        ind.error = float(objective_of(objective).error(np.full((1, k), np.nan))[0])
                        events.append(("individual", _individual_payload(ind)))
                else:
                    ind.status = IndividualStatus.PENDING
            append_events(s, job_id, events)
        return True

    def _advance(self, job_id: str) -> bool:
        """Tell the optimizer when the current generation has no open individual left."""
        with self.db.transaction() as s:
            job = s.get(Job, job_id, with_for_update=True)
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
            if gen.number == 0 and job.objective.get("ranges") is None:
                job.objective = complete_ranges(job.objective, omc)
            err = objective_of(job.objective).error(omc)
            for r, e in zip(rows, err, strict=True):
                if r.error is None:  # generation 0 (ranges were unknown) or abandoned
                    r.error = float(e)
                    events.append(("individual", _individual_payload(r)))
            opt = optimizer_from_json(gen.optimizer_state)
            # the wall-clock criterion (max_wall_s) counts the job's time, evaluations included
            opt._elapsed = (utcnow() - _aware(job.started_at or job.created_at)).total_seconds()
            opt.tell(fitness=err, omc=omc)
            rec = opt.history[-1] if getattr(opt, "history", None) else None
            gen.status = GenerationStatus.EVALUATED
            gen.evaluated_at = utcnow()
            gen.best_error = float(np.min(err))
            gen.median_error = float(np.median(err))
            gen.mutation_rate = None if rec is None else rec.mutation_rate
            summary = {
                "generation": gen.number, "size": gen.size, "best_error": gen.best_error,
                "median_error": gen.median_error, "mutation_rate": gen.mutation_rate,
                "best_so_far": None if rec is None else rec.best_error,
                "evaluations": job.evaluations,
            }  # fmt: skip
            events.append(("generation", summary))
            if opt.done:
                job.status = JobStatus.COMPLETED
                job.finished_at = utcnow()
                job.result = self._result(s, job, JobStatus.COMPLETED, opt.stop_reason)
                events.append(("status", {"status": JobStatus.COMPLETED,
                                          "best_error": job.result["best_error"]}))  # fmt: skip
            else:
                x = opt.ask()
                self._insert_generation(s, job, gen.number + 1, x, opt.to_json())
            append_events(s, job_id, events)
        if self.on_generation is not None:
            self.on_generation(job_id, summary)
        return True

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
        wall = (utcnow() - _aware(start)).total_seconds()
        best_d = None
        if best is not None and job.objective and job.objective.get("ranges") is not None:
            best_d = {
                "generation": best.generation, "index": best.index, "genome": best.genome,
                "omc": best.omc, "error": best.error,
            }  # fmt: skip
        return build_result(
            status=status, context=job.context, objective=job.objective, best=best_d,
            stop_reason=stop_reason, generations=int(gens or 0), evaluations=job.evaluations,
            wall_s=wall,
        )  # fmt: skip

    def _dispatch(self, job_id: str) -> bool:
        """Lease the PENDING individuals of the current generation in batches and submit."""
        now = utcnow()
        with self.db.transaction() as s:
            job = s.get(Job, job_id)
            if job.status != JobStatus.RUNNING:
                return False
            pending = list(s.scalars(
                select(Individual).where(
                    Individual.job_id == job_id, Individual.status == IndividualStatus.PENDING
                ).order_by(Individual.generation, Individual.index)
            ))  # fmt: skip
            if not pending:
                return False
            gen_size = s.scalar(
                select(Generation.size).where(
                    Generation.job_id == job_id, Generation.number == pending[0].generation
                )
            )  # fmt: skip
            per_batch = max(
                1,
                math.ceil(gen_size / (self.executor.slots * self.settings.batches_per_worker)),
            )
            expires = now + timedelta(seconds=self.settings.lease_s)
            for ind in pending:
                ind.status = IndividualStatus.LEASED
                ind.lease_owner = self.executor.owner
                ind.lease_expires_at = expires
                ind.attempt += 1
                ind.started_at = now
            batches = [pending[i : i + per_batch] for i in range(0, len(pending), per_batch)]
            requests = [
                BatchRequest(
                    job_id,
                    b[0].generation,
                    [r.id for r in b],
                    [list(r.genome) for r in b] if self.executor.needs_payload else [],
                    job.context if self.executor.needs_payload else None,
                )
                for b in batches
            ]
        for req in requests:
            self.executor.submit(req)
        return True

    # ------------------------------------------------------------------ results
    def store_results(self, res: BatchResult) -> int:
        """Write a batch's results first-writer-wins; return how many rows it wrote."""
        if res.error is not None:
            log.warning("batch of job %s gen %d failed: %s", res.job_id, res.generation, res.error)
            return 0
        now = utcnow()
        with self.db.transaction() as s:
            job = s.get(Job, res.job_id, with_for_update=True)
            if job is None or job.status not in ACTIVE_JOB or job.status == JobStatus.CANCELLING:
                return 0
            objective = job.objective
            known = objective is not None and objective.get("ranges") is not None
            errors = None
            if known:
                k = len(objective["names"])
                errors = objective_of(objective).error(omc_matrix(res.omc, k))
            rows = {
                r.id: r for r in s.scalars(select(Individual).where(Individual.id.in_(res.ids)))
            }
            events = []
            written = 0
            per = res.eval_s / max(1, len(res.ids))
            for j, iid in enumerate(res.ids):
                r = rows.get(iid)
                if r is None or r.status in FINAL_INDIVIDUAL:
                    continue  # first writer won
                r.omc = res.omc[j]
                r.status = res.statuses[j]
                r.reason = res.reasons[j]
                r.error = None if errors is None else float(errors[j])
                r.lease_owner = None
                r.lease_expires_at = None
                r.finished_at = now
                r.eval_s = per
                written += 1
                if errors is not None:
                    events.append(("individual", _individual_payload(r)))
            job.evaluations += written
            append_events(s, res.job_id, events)
            if written and not events:
                job.version += 1
        return written


class _JobFailedError(Exception):
    """A job-level error that ends the job as FAILED with this message."""


def _aware(t):
    from datetime import UTC

    return t if t.tzinfo is not None else t.replace(tzinfo=UTC)


def _individual_payload(r: Individual) -> dict:
    return {
        "generation": r.generation, "index": r.index, "id": r.id, "status": r.status,
        "error": r.error, "reason": r.reason,
    }  # fmt: skip


__all__ = ["Coordinator"]
