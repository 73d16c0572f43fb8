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
