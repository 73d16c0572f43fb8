"""``LocalExecutor``: a process pool on this machine (the embedded default).

Each worker process is spawned (not forked: numba's thread pool is not fork-safe) with
``NUMBA_NUM_THREADS=1`` and one BLAS thread, so N workers use N cores; ``sim.evaluate``
vectorises over the batch inside each process.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import threading
import uuid

from services.evaluation import BatchRequest, BatchResult, evaluate_batch
from services.executors.base import Executor

#: Environment of every worker process (set before ``sim`` is imported there).
WORKER_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


def _init_worker() -> None:
    os.environ.update(WORKER_ENV)


class LocalExecutor(Executor):
    """``concurrent.futures.ProcessPoolExecutor`` with ``workers`` spawned processes."""

    lease_prefix = "local-"
    needs_payload = True

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers: must be >= 1 (got {workers})")
        self._workers = workers
        self.owner = f"local-{uuid.uuid4().hex[:12]}"
        self._pool = cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=mp.get_context("spawn"), initializer=_init_worker
        )
        self._done: list[BatchResult] = []
        self._lock = threading.Lock()
        self._event = threading.Event()

    @property
    def slots(self) -> int:
        return self._workers

    def submit(self, request: BatchRequest) -> None:
        fut = self._pool.submit(evaluate_batch, request)
        fut.add_done_callback(lambda f, r=request: self._finished(f, r))

    def _finished(self, fut: cf.Future, request: BatchRequest) -> None:
        try:
            result = fut.result()
        except Exception as exc:  # a worker process died: report, leases expire and retry
            result = BatchResult(
                request.job_id, request.generation, list(request.ids), [], [], [], 0.0,
                "", f"{type(exc).__name__}: {exc}",
            )  # fmt: skip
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
