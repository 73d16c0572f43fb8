"""``CeleryExecutor``: batches as Celery tasks over Redis; workers write results to the database.

The coordinator leases a batch's rows to the queue (:data:`services.results_store.QUEUE_OWNER`,
``queue_lease_s``) and publishes ``tireopt.evaluate_batch(job_id, generation, ids)`` with a
deterministic task id (the same batch published twice has the same id). The worker claims the
rows when it starts and stores the results itself, so :meth:`completed` has nothing to return.
"""

from __future__ import annotations

import hashlib
import time

from services.evaluation import BatchRequest, BatchResult
from services.executors.base import Executor


def task_id(request: BatchRequest) -> str:
    """Deterministic id of a batch: job, generation and its individual ids."""
    digest = hashlib.sha256(",".join(map(str, request.ids)).encode()).hexdigest()[:16]
    return f"eval-{request.job_id}-g{request.generation}-{digest}"


class CeleryExecutor(Executor):
    """Publishes batches to the broker; ``slots`` = live worker processes (inspected)."""

    lease_prefix = None
    needs_payload = False
    attempts_at_dispatch = False
    owner = "celery"

    def __init__(self, fallback_slots: int, inspect_every_s: float = 15.0) -> None:
        from worker.app import app

        self.app = app
        self._fallback = max(1, fallback_slots)
        self._every = inspect_every_s
        self._slots: tuple[float, int] | None = None

    @property
    def slots(self) -> int:
        now = time.monotonic()
        if self._slots is None or now - self._slots[0] > self._every:
            n = live_worker_processes(self.app)
            self._slots = (now, n or self._fallback)
        return self._slots[1]

    def submit(self, request: BatchRequest) -> None:
        self.app.send_task(
            "tireopt.evaluate_batch",
            args=[request.job_id, request.generation, list(request.ids)],
            task_id=task_id(request),
        )

    def completed(self) -> list[BatchResult]:
        return []

    def in_flight(self) -> int:
        return 0

    def close(self) -> None:
        pass


def worker_stats(app, timeout: float = 1.0) -> dict[str, dict]:
    """``{worker name: stats}`` of the live workers (Celery remote control)."""
    try:
        return app.control.inspect(timeout=timeout).stats() or {}
    except Exception:  # broker down: no worker is reachable
        return {}


def live_worker_processes(app, timeout: float = 1.0) -> int:
    """Sum of the pool sizes of the live workers (0 if none answers)."""
    total = 0
    for stats in worker_stats(app, timeout).values():
        pool = stats.get("pool", {})
        total += int(pool.get("max-concurrency") or len(pool.get("processes", [])) or 1)
    return total
