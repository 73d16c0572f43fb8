"""Test doubles of the service: executors that lose batches on purpose (fault injection)."""

from __future__ import annotations

from services.evaluation import BatchResult
from services.executors.base import Executor


class DroppingExecutor(Executor):
    """Forwards batches to a real executor but silently loses every batch holding ``lost``."""

    def __init__(self, inner: Executor, lost: set[int]) -> None:
        self.inner, self.lost = inner, lost
        self.owner = inner.owner
        self.dropped = 0

    @property
    def slots(self) -> int:
        return self.inner.slots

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
    lease_prefix = None
    needs_payload = False
    attempts_at_dispatch = False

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
