"""``CeleryExecutor``: batches as Celery tasks over Redis; workers write results to the database.

The coordinator leases a batch's rows to the queue (:data:`services.results_store.QUEUE_OWNER`,
``queue_lease_s``) and publishes ``tireopt.evaluate_batch(job_id, generation, ids)`` with a
deterministic task id (the same batch published twice has the same id). The worker claims the
rows when it starts and stores the results itself, so :meth:`completed` has nothing to return.
"""

from __future__ import annotations

import contextlib
import hashlib
import threading
import time
from datetime import datetime, timedelta

from services.config import Settings, get_settings
from services.evaluation import BatchRequest, BatchResult
from services.executors.base import Executor
from services.executors.celery_app import DONE_CHANNEL, celery_app
from services.results_store import QUEUE_OWNER


def task_id(request: BatchRequest) -> str:
    """Deterministic id of a batch: job, generation, its individual ids and scope (a surrogate
    job evaluates the same rows partially, then in full: two distinct batches)."""
    digest = hashlib.sha256(",".join(map(str, request.ids)).encode()).hexdigest()[:16]
    scope = "" if request.scope is None else f"-{request.scope}"
    return f"eval-{request.job_id}-g{request.generation}{scope}-{digest}"


class CeleryExecutor(Executor):
    """Publishes batches to the broker; ``slots`` = live worker processes.

    The worker count is refreshed by a background thread (Celery's remote-control inspection
    waits its whole timeout), and :meth:`wait` wakes as soon as a worker announces a stored
    batch on :data:`~services.executors.celery_app.DONE_CHANNEL` (Redis pub/sub), so the
    coordinator does not lose a poll interval per generation; without the broker it falls
    back to sleeping.
    """

    owner = "celery"

    def lease(self, now: datetime, settings: Settings) -> dict:
        """Queued, not started: leased to the queue for ``queue_lease_s``; the worker claims
        the rows and counts the attempt when it starts."""
        return {"lease_owner": QUEUE_OWNER,
                "lease_expires_at": now + timedelta(seconds=settings.queue_lease_s)}  # fmt: skip

    def __init__(self, fallback_slots: int, inspect_every_s: float = 15.0) -> None:
        self.app = celery_app()
        self._fallback = max(1, fallback_slots)
        self._every = inspect_every_s
        self._slots = self._fallback
        self._closed = threading.Event()
        self._inspected = threading.Event()
        self._thread = threading.Thread(target=self._inspect_loop, daemon=True,
                                        name="celery-inspect")  # fmt: skip
        self._thread.start()
        self._inspected.wait(3.0)  # the first answer, if the workers reply quickly
        self._pubsub = None

    def _inspect_loop(self) -> None:
        while not self._closed.is_set():
            n = live_worker_processes(self.app)
            self._slots = n or self._fallback
            self._inspected.set()
            self._closed.wait(self._every)

    @property
    def slots(self) -> int:
        return self._slots

    def submit(self, request: BatchRequest) -> None:
        self.app.send_task(
            "tireopt.evaluate_batch",
            args=[request.job_id, request.generation, list(request.ids)],
            task_id=task_id(request),
        )

    def completed(self) -> list[BatchResult]:
        return []

    def wait(self, timeout: float) -> None:
        """Until a worker announces a stored batch, or ``timeout`` seconds."""
        try:
            if self._pubsub is None:
                # deferred: start-up: the redis client only when the executor first waits
                import redis

                client = redis.Redis.from_url(get_settings().broker_url, socket_timeout=2,
                                              socket_connect_timeout=1)  # fmt: skip
                self._pubsub = client.pubsub(ignore_subscribe_messages=True)
                self._pubsub.subscribe(DONE_CHANNEL)
            t_end = time.monotonic() + timeout
            msg = self._pubsub.get_message(timeout=timeout)
            while msg is not None and time.monotonic() < t_end:  # drain the burst
                msg = self._pubsub.get_message(timeout=0.0)
        except Exception:
            self._pubsub = None
            time.sleep(timeout)

    def close(self) -> None:
        self._closed.set()
        if self._pubsub is not None:
            with contextlib.suppress(Exception):
                self._pubsub.close()


def worker_stats(app, timeout: float = 1.0) -> dict[str, dict]:
    """``{worker name: stats}`` of the live workers (Celery remote control).

    The broker is probed first with one connection attempt bounded by ``timeout``: without
    it a dead broker costs kombu's connection retries (about 6 s) on every call.
    """
    try:
        with app.connection_for_read() as conn:
            conn.ensure_connection(max_retries=1, interval_start=0, interval_step=0,
                                   timeout=timeout)  # fmt: skip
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
