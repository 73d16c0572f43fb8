"""``evaluate_batch(job_id, generation, individual_ids)``: the one Celery task.

It re-reads everything from the database (the message carries ids only), claims the rows
(:func:`services.results_store.claim_rows`: skips rows another live worker holds or that are
final, counts the attempt; rows past the cap fail the job), renews the lease from a heartbeat
thread while ``sim.evaluate`` runs once for the whole batch, and stores all results in one
transaction, first-writer-wins. A batch that raised is recorded at once
(:func:`services.results_store.record_batch_failure`): retried, or the job FAILED at the cap.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time

from sqlalchemy import select

from services.config import get_settings
from services.db.engine import Database
from services.db.models import Job
from services.evaluation import BatchRequest, evaluate_batch
from services.results_store import (
    claim_rows,
    record_batch_failure,
    renew_lease,
    store_batch_results,
)
from worker.app import DONE_CHANNEL, app

log = logging.getLogger("tireopt.worker")

_DB: tuple[int, Database] | None = None


def database() -> Database:
    """This process's database handle (a forked pool child makes its own)."""
    global _DB
    if _DB is None or _DB[0] != os.getpid():
        _DB = (os.getpid(), Database(get_settings().database_url))
    return _DB[1]


def worker_id() -> str:
    return f"celery-{socket.gethostname()}-{os.getpid()}"


_REDIS: tuple[int, object] | None = None


def notify_done(job_id: str) -> None:
    """Tell coordinators a batch was stored (best effort: they also poll)."""
    global _REDIS
    try:
        if _REDIS is None or _REDIS[0] != os.getpid():
            # deferred: start-up: the redis client only when a batch is announced
            import redis

            _REDIS = (os.getpid(), redis.Redis.from_url(
                get_settings().broker_url, socket_timeout=1, socket_connect_timeout=1))  # fmt: skip
        _REDIS[1].publish(DONE_CHANNEL, job_id)
    except Exception:  # the broker is down: the coordinator's poll finds the rows anyway
        log.debug("notify failed", exc_info=True)


class _Heartbeat(threading.Thread):
    """Renews the batch's lease every ``lease_s / 3`` until stopped."""

    def __init__(self, db: Database, ids: list[int], owner: str, lease_s: float) -> None:
        super().__init__(daemon=True, name="lease-heartbeat")
        self.db, self.ids, self.owner, self.lease_s = db, ids, owner, lease_s
        self.halt = threading.Event()

    def run(self) -> None:
        while not self.halt.wait(self.lease_s / 3):
            try:
                renew_lease(self.db, self.ids, self.owner, self.lease_s)
            except Exception:  # the lease may lapse; the result is still accepted if first
                log.exception("lease renewal failed")


@app.task(name="tireopt.evaluate_batch", acks_late=True, reject_on_worker_lost=True)
def evaluate_batch_task(job_id: str, generation: int, individual_ids: list[int]) -> int:
    """Evaluate a batch; return how many results were stored (0 for a duplicate delivery)."""
    settings = get_settings()
    db = database()
    owner = worker_id()
    rows = claim_rows(db, job_id, individual_ids, owner, settings.lease_s, settings.max_attempts)
    if not rows:
        return 0
    with db.transaction() as s:  # the context column only (not the whole job row)
        context = s.execute(select(Job.context).where(Job.id == job_id)).scalar_one()
    scopes: dict[str | None, list] = {}
    for r in rows:  # what each row needs now (a surrogate job re-opens rows for a full run)
        scopes.setdefault(r.scope, []).append(r)
    beat = _Heartbeat(db, [r.id for r in rows], owner, settings.lease_s)
    beat.start()
    try:
        delay = float(os.environ.get("TIREOPT_TEST_BATCH_DELAY_S", "0") or 0)
        if delay > 0:  # fault-injection tests: a batch that takes long enough to be killed
            time.sleep(delay)
        results = [
            evaluate_batch(BatchRequest(job_id, generation, [r.id for r in part],
                                        [list(r.genome) for r in part], context, scope))
            for scope, part in scopes.items()
        ]  # fmt: skip
    finally:
        beat.halt.set()
        beat.join(timeout=5)
    written = 0
    for result in results:
        if result.error is not None:  # retried at once, or the job FAILED at the cap
            outcome = record_batch_failure(db, result, settings.max_attempts, owner)
            log.warning("batch failed (%s): %s", outcome, result.error,
                        extra={"job_id": job_id, "generation": generation})  # fmt: skip
            continue
        written += store_batch_results(db, result)
    notify_done(job_id)
    log.info("stored %d of %d results", written, len(rows),
             extra={"job_id": job_id, "generation": generation})  # fmt: skip
    return written
