"""The Celery workers' app: :func:`services.executors.celery_app.celery_app` (its settings and
why each is there are documented there), with the pool processes' start-up hook.

``celery -A worker.app worker`` runs it.
"""

from __future__ import annotations

import os

from celery.signals import worker_process_init

from services.executors.celery_app import DONE_CHANNEL, celery_app
from services.executors.process_setup import init_simulation_process


@worker_process_init.connect
def _one_thread_per_process(**_kwargs) -> None:
    """Each pool process computes on one core and ends with its parent (the worker's main
    process): :func:`services.executors.process_setup.init_simulation_process`. numba was
    imported by the parent (the CLI imports ``sim``), so the thread count is applied with
    ``numba.set_num_threads``, never through the environment (issue 20)."""

    init_simulation_process(os.getppid(), death_signal=False)


app = celery_app()
__all__ = ["DONE_CHANNEL", "app"]
