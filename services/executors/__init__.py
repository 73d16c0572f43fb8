"""Executors run batches of individuals: :class:`LocalExecutor` (process pool, the default);
``CeleryExecutor`` (issue 6) implements the same :class:`Executor` interface."""

from services.executors.base import Executor
from services.executors.local import LocalExecutor

__all__ = ["Executor", "LocalExecutor", "make_executor"]


def make_executor(kind: str, workers: int) -> Executor:
    """The executor ``kind`` (``local``; ``celery`` once issue 6 lands) with ``workers`` slots."""
    if kind == "local":
        return LocalExecutor(workers)
    raise ValueError(f"TIREOPT_EXECUTOR: unknown or unavailable executor '{kind}' (known: local)")
