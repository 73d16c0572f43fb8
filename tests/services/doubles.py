"""Test doubles of the service: executors that lose batches on purpose (fault injection)."""

from __future__ import annotations

from datetime import timedelta

from services.evaluation import BatchResult
from services.executors.base import Executor
from services.results_store import QUEUE_OWNER


class DroppingExecutor(Executor):
    """Forwards batches to a real executor but silently loses every batch holding ``lost``."""

    def __init__(self, inner: Executor, lost: set[int]) -> None:
        self.inner, self.lost = inner, lost
        self.owner = inner.owner
        self.dropped = 0

    @property
    def slots(self) -> int:
        return self.inner.slots

    def lease(self, now, settings) -> dict:
        return self.inner.lease(now, settings)

    def take_over(self, session, coordinator_id: str) -> int:
        return self.inner.take_over(session, coordinator_id)

    def submit(self, request) -> None:
        if self.lost & set(request.ids):
            self.dropped += 1
            return
        self.inner.submit(request)

    def completed(self) -> list[BatchResult]:
        return self.inner.completed()

    def wait(self, timeout: float) -> None:
        self.inner.wait(timeout)

    def close(self) -> None:
        pass


class HoldingQueue(Executor):
    """A broker queue whose batches nobody takes: it records them (the test or benchmark plays
    the workers, :func:`services.results_store.claim_rows` and ``store_batch_results``)."""

    owner = "queue"

    def lease(self, now, settings) -> dict:
        """Queued: as the Celery executor's (the worker claims the rows)."""
        return {"lease_owner": QUEUE_OWNER,
                "lease_expires_at": now + timedelta(seconds=settings.queue_lease_s)}  # fmt: skip

    def __init__(self, slots: int = 2) -> None:
        self._slots = slots
        self.requests: list = []

    @property
    def slots(self) -> int:
        return self._slots

    def submit(self, request) -> None:
        self.requests.append(request)

    def completed(self) -> list[BatchResult]:
        return []

    def wait(self, timeout: float) -> None:
        pass

    def close(self) -> None:
        pass
