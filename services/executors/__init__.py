"""Executors run batches of individuals: :class:`LocalExecutor` (process pool, the default);
``CeleryExecutor`` (issue 6) implements the same :class:`Executor` interface."""

from services.executors.base import Executor
from services.executors.local import LocalExecutor

__all__ = ["Executor", "LocalExecutor", "make_executor"]


def make_executor(kind: str, workers: int) -> Executor:
    """The executor ``kind``: ``local`` (a pool of ``workers`` processes) or ``celery``
    (the live Celery workers; ``workers`` is the batch-size fallback when none answers)."""
    if kind == "local":
        return LocalExecutor(workers)
    if kind == "celery":
        # deferred: start-up: celery loads only with TIREOPT_EXECUTOR=celery
        from services.executors.celery import CeleryExecutor

        return CeleryExecutor(workers)
    raise ValueError(f"TIREOPT_EXECUTOR: unknown executor '{kind}' (known: local, celery)")
