"""``LocalExecutor``: a process pool on this machine (the embedded default).

Each worker process is spawned (not forked: numba's OpenMP thread pool is not fork-safe) and
starts with :func:`services.executors.process_setup.init_simulation_process`: one compute
thread (so N workers use N cores; ``sim.evaluate`` vectorises over the batch inside each
process), and it dies with this process. ``ProcessPoolExecutor`` spawns its processes from
the thread that submits, and the parent-death signal is tied to that thread, so every submit
goes through one thread of the executor's own that lives as long as the pool.

A batch that raises in the worker comes back as a :class:`BatchResult` with ``error`` (see
:func:`services.evaluation.evaluate_batch`); a worker process that dies (killed, out of
memory) breaks the whole pool: every batch in flight comes back failed, and the next
:meth:`LocalExecutor.submit` starts a new pool. Failures are the coordinator's to count
(:func:`services.results_store.record_batch_failure`).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import queue
import threading
import uuid
from concurrent.futures.process import BrokenProcessPool
from datetime import timedelta
from typing import TYPE_CHECKING

from services.evaluation import BatchRequest, BatchResult, evaluate_batch
from services.executors.base import Executor
from services.executors.process_setup import init_simulation_process

if TYPE_CHECKING:
    from sqlalchemy.orm import Session

#: Lease owners of local pools start with this (a pool's work dies with its process).
OWNER_PREFIX = "local-"


class LocalExecutor(Executor):
    """``concurrent.futures.ProcessPoolExecutor`` with ``workers`` spawned processes."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers: must be >= 1 (got {workers})")
        self._workers = workers
        self.owner = f"{OWNER_PREFIX}{uuid.uuid4().hex[:12]}"
        self._pool = self._new_pool()
        self._done: list[BatchResult] = []
        self._lock = threading.Lock()
        self._event = threading.Event()
        self._requests: queue.SimpleQueue[BatchRequest | None] = queue.SimpleQueue()
        self._submitter = threading.Thread(target=self._submit_loop, name="local-pool",
                                           daemon=True)  # fmt: skip
        self._submitter.start()

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(
            max_workers=self._workers, mp_context=mp.get_context("spawn"),
            initializer=init_simulation_process, initargs=(os.getpid(),),
        )  # fmt: skip

    @property
    def slots(self) -> int:
        return self._workers

    def take_over(self, session: Session, coordinator_id: str) -> int:
        """A previous process's pool died with it: its batches' leases expire now. There is
        one coordinator per database with the local pool, so the job leases of a previous
        coordinator are taken over at once too."""
        # deferred: start-up: the pool's children import this module and never touch the DB
        from sqlalchemy import update

        from services.db.models import Individual, Job, utcnow
        from services.states import IndividualStatus

        past = utcnow() - timedelta(seconds=1)
        session.execute(
            update(Job).where(Job.lease_owner.is_not(None), Job.lease_owner != coordinator_id)
            .values(lease_expires_at=past)
        )  # fmt: skip
        return session.execute(
            update(Individual)
            .where(
                Individual.status == IndividualStatus.LEASED,
                Individual.lease_owner.like(f"{OWNER_PREFIX}%"),
                Individual.lease_owner != self.owner,
            )
            .values(lease_expires_at=past)
        ).rowcount

    def submit(self, request: BatchRequest) -> None:
        self._requests.put(request)

    def _submit_loop(self) -> None:
        """The pool's one submitting thread (the processes are spawned from it)."""
        while (request := self._requests.get()) is not None:
            try:
                try:
                    fut = self._pool.submit(evaluate_batch, request)
                except BrokenProcessPool:  # a worker died earlier: its batches came back failed
                    self._pool.shutdown(wait=False, cancel_futures=True)
                    self._pool = self._new_pool()
                    fut = self._pool.submit(evaluate_batch, request)
            except Exception as exc:  # e.g. the pool could not start a process
                self._store(_failed(request, f"{type(exc).__name__}: {exc} (starting the "
                                             f"local pool)"))  # fmt: skip
                continue
            fut.add_done_callback(lambda f, r=request: self._finished(f, r))

    def _finished(self, fut: cf.Future, request: BatchRequest) -> None:
        try:
            result = fut.result()
        except BrokenProcessPool as exc:
            result = _failed(request, f"BrokenProcessPool: a worker process died (killed by a "
                             f"signal or out of memory): {exc}")  # fmt: skip
        except Exception as exc:  # e.g. the request or the result could not be pickled
            result = _failed(request, f"{type(exc).__name__}: {exc} (in the local pool)")
        self._store(result)

    def _store(self, result: BatchResult) -> None:
        with self._lock:
            self._done.append(result)
        self._event.set()

    def completed(self) -> list[BatchResult]:
        with self._lock:
            out, self._done = self._done, []
            self._event.clear()
        return out

    def wait(self, timeout: float) -> None:
        self._event.wait(timeout)

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._requests.put(None)
        self._submitter.join(timeout=5)


def _failed(request: BatchRequest, error: str) -> BatchResult:
    return BatchResult(request.job_id, request.generation, list(request.ids), [], [], [], 0.0,
                       "local-pool", error, request.scope)  # fmt: skip
