"""The executor interface between the coordinator and whatever runs the simulations.

Contract (the coordinator relies on nothing else):

* :meth:`Executor.submit` hands over one leased batch and returns at once. The rows are
  already LEASED to :attr:`Executor.owner` in the database (committed) before the call.
* Results come back either through :meth:`Executor.completed` (the coordinator stores them,
  first-writer-wins — the local pool, so SQLite has one writer) or are written to the database
  by the workers themselves (Celery: ``completed()`` then returns only failures to log).
* :meth:`Executor.lease` says what the dispatch writes on the rows (owner, expiry, whether
  the attempt counts now); :meth:`Executor.take_over` runs when a coordinator starts. The
  coordinator reads no other property of the backend.
* Nothing is lost if the executor dies: the coordinator reclaims expired leases (and an
  executor whose work dies with its process reclaims a previous process's leases in
  :meth:`Executor.take_over`) and dispatches those individuals again.
* Delivery may be at-least-once; storing is idempotent on (job, generation, index).
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from datetime import datetime, timedelta
from typing import TYPE_CHECKING

from services.config import Settings
from services.evaluation import BatchRequest, BatchResult

if TYPE_CHECKING:
    from sqlalchemy.orm import Session


class Executor(ABC):
    """Runs :class:`BatchRequest` s somewhere; see the module docstring for the contract."""

    #: Lease owner written on the rows this executor runs (unique per process).
    owner: str

    def lease(self, now: datetime, settings: Settings) -> dict:
        """The lease columns the coordinator writes (with status LEASED, in one statement) on
        a batch's rows when it dispatches them. Default: the batch starts when submitted
        (the local pool), so the rows are leased to :attr:`owner` for ``lease_s`` and the
        attempt counts now. A queue overrides it: there the worker claims the rows and
        counts the attempt when it starts (:func:`services.results_store.claim_rows`)."""
        # deferred: start-up: the pool's children import this package and never touch the DB
        from services.db.models import Individual

        return {"lease_owner": self.owner,
                "lease_expires_at": now + timedelta(seconds=settings.lease_s),
                "attempt": Individual.attempt + 1, "started_at": now}  # fmt: skip

    def take_over(self, session: Session, coordinator_id: str) -> int:
        """When a coordinator starts: make what a previous process of this executor left
        leased dispatchable again; the rows reclaimed. Default: nothing (work queued in a
        broker survives its coordinator, and its leases are reclaimed on expiry)."""
        return 0

    @property
    @abstractmethod
    def slots(self) -> int:
        """Worker processes available (the coordinator sizes batches by it)."""

    @abstractmethod
    def submit(self, request: BatchRequest) -> None:
        """Start one batch; returns immediately."""

    @abstractmethod
    def completed(self) -> list[BatchResult]:
        """Batches finished since the last call whose results the coordinator must store."""

    def wait(self, timeout: float) -> None:
        """Block up to ``timeout`` s or until a batch completes (default: sleep)."""

        time.sleep(timeout)

    @abstractmethod
    def close(self) -> None:
        """Stop the workers (running batches are abandoned; their leases expire)."""
