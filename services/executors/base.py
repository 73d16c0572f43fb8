"""The executor interface between the coordinator and whatever runs the simulations.

Contract (the coordinator relies on nothing else):

* :meth:`Executor.submit` hands over one leased batch and returns at once. The rows are
  already LEASED to :attr:`Executor.owner` in the database (committed) before the call.
* Results come back either through :meth:`Executor.completed` (the coordinator stores them,
  first-writer-wins — the local pool, so SQLite has one writer) or are written to the database
  by the workers themselves (Celery: ``completed()`` then returns only failures to log).
* Nothing is lost if the executor dies: the coordinator reclaims expired leases (and, for
  executors whose work dies with the process, :attr:`Executor.lease_prefix` leases of a
  previous process at start-up) and dispatches those individuals again.
* Delivery may be at-least-once; storing is idempotent on (job, generation, index).
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod

from services.evaluation import BatchRequest, BatchResult


class Executor(ABC):
    """Runs :class:`BatchRequest` s somewhere; see the module docstring for the contract."""

    #: Lease owner written on the rows this executor runs (unique per process).
    owner: str
    #: Leases whose owner starts with this prefix die with their process (``None``: they
    #: survive it, e.g. queued in a broker, and are only reclaimed on expiry).
    lease_prefix: str | None = None
    #: True if the batch needs ``genomes`` and ``context`` in the request (no DB access).
    needs_payload: bool = True
    #: True if a batch starts when submitted (the coordinator counts the attempt and leases the
    #: rows to :attr:`owner`); False for queues, where the worker claims the rows when it starts
    #: (:func:`services.results_store.claim_rows`).
    attempts_at_dispatch: bool = True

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
