"""The Celery app object that the executor sends to and the workers run: JSON only, late
acks, requeue on a lost worker, prefetch 1, time limits. It lives with the executor
(:mod:`services.executors.celery`), and ``worker/`` imports it from here, never the other
way round (issue 24's layers).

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

from functools import cache

from celery import Celery

from services.config import get_settings

#: Redis pub/sub channel on which workers announce stored batches (wakes the coordinator).
DONE_CHANNEL = "tireopt:batch-done"
#: The module of the task the workers run (named, not imported: the service sends by name).
TASK_MODULE = "worker.tasks"


def make_app() -> Celery:
    s = get_settings()
    vt = {"visibility_timeout": s.visibility_timeout_s}
    app = Celery("tireopt", broker=s.broker_url, include=[TASK_MODULE])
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


@cache
def celery_app() -> Celery:
    """This process's app (made once, from the settings of the first call)."""
    return make_app()
