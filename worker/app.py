"""The Celery app: JSON only, late acks, requeue on a lost worker, prefetch 1, time limits.

Settings come from :class:`services.config.Settings` (``TIREOPT_BROKER_URL`` …). Why each:

* ``task_acks_late`` + ``task_reject_on_worker_lost``: a task whose worker process dies is
  delivered again (at-least-once); results are idempotent (first writer wins) and the attempt
  cap lives in the database (:func:`services.results_store.claim_rows`), because Redis gives no
  redelivery count and Celery has no requeue limit.
* ``worker_prefetch_multiplier = 1``: a worker reserves only as many batches as it has
  processes, so long batches do not queue behind a busy one.
* ``visibility_timeout`` (broker, result backend and top level) above the longest batch, or a
  running batch would be redelivered while it runs.
* ``task_ignore_result``: results go to the database, not to a result backend.
* ``worker_cancel_long_running_tasks_on_connection_loss``: otherwise a late-ack task whose
  broker connection died runs twice.
* soft/hard time limits bound a batch; JSON serializer only (no pickle from the broker).
"""

from __future__ import annotations

from celery import Celery
from celery.signals import worker_process_init

from services.config import get_settings


def make_app() -> Celery:
    s = get_settings()
    vt = {"visibility_timeout": s.visibility_timeout_s}
    app = Celery("tireopt", broker=s.broker_url, include=["worker.tasks"])
    app.conf.update(
        task_serializer="json",
        accept_content=["json"],
        result_serializer="json",
        task_ignore_result=True,
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        worker_prefetch_multiplier=1,
        worker_cancel_long_running_tasks_on_connection_loss=True,
        broker_connection_retry_on_startup=True,
        broker_transport_options={
            **vt,
            "unacked_restore_interval": 1,
            "unacked_restore_throttle": 1,
        },
        result_backend_transport_options=vt,
        visibility_timeout=s.visibility_timeout_s,
        task_soft_time_limit=s.task_soft_time_limit_s,
        task_time_limit=s.task_time_limit_s,
        task_default_queue=s.celery_queue,
        worker_hijack_root_logger=False,
    )
    return app


#: Redis pub/sub channel on which workers announce stored batches (wakes the coordinator).
DONE_CHANNEL = "tireopt:batch-done"


@worker_process_init.connect
def _one_thread_per_process(**_kwargs) -> None:
    """Each pool process computes on one core and ends with its parent (the worker's main
    process): :func:`services.executors.process_setup.init_simulation_process`. numba was
    imported by the parent (the CLI imports ``sim``), so the thread count is applied with
    ``numba.set_num_threads``, never through the environment (issue 20)."""
    import os

    from services.executors.process_setup import init_simulation_process

    init_simulation_process(os.getppid(), death_signal=False)


app = make_app()
