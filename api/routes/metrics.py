"""``GET /metrics``: Prometheus exposition of the service, read from its sources at scrape time.

Not in the OpenAPI document, and not for everyone: a bearer token (``TIREOPT_METRICS_TOKEN``)
or, without one, clients on the loopback interface only (``TIREOPT_METRICS_PUBLIC`` opens it);
the numbers are aggregates over all users. Every number is read
when Prometheus scrapes, from the database (the one source of truth shared by the API,
coordinator and worker processes) and the broker, so any API replica reports the same values
and nothing is lost when a process restarts. Each app has its own
:class:`~prometheus_client.CollectorRegistry` with one :class:`ServiceCollector` (no global
registry).

Metrics:

``tireopt_jobs{state}`` (gauge)
    Jobs per state; every :class:`services.states.JobStatus` is present (0 if none).
``tireopt_individuals_evaluated_total`` (counter)
    ``SUM(jobs.evaluations)``: results stored, over all jobs.
``tireopt_batch_eval_seconds`` (summary)
    Simulation time of the batches stored in the last :data:`WINDOW_S` seconds, with the
    quantiles 0.5/0.9/0.99, ``_count`` and ``_sum`` over that window (like a Go-client
    summary's ``MaxAge``; ``_count``/``_sum`` are window values, not cumulative — use
    ``tireopt_individuals_evaluated_total`` for rates). Batches are reconstructed from the
    individuals: :func:`services.results_store.store_batch_results` writes a batch's rows in
    one transaction with one ``finished_at`` and ``eval_s`` = batch time / batch size, so the
    rows of a batch share ``(job_id, generation, finished_at)`` and the batch's simulation
    time is the sum of their ``eval_s``.
``tireopt_queue_depth`` (gauge)
    Executor ``celery`` only: tasks waiting in the broker queue ``settings.celery_queue``
    (Redis ``LLEN`` of the queue and of its kombu priority sub-queues). Absent for the local
    executor, whose queue lives inside the coordinator process.
``tireopt_workers`` (gauge)
    Live Celery worker processes (:func:`services.executors.celery.live_worker_processes`),
    or ``settings.workers`` for the local executor.
``tireopt_scrape_error{source}`` (gauge)
    1 if reading ``source`` (``database``, ``broker``, ``workers``) failed in this scrape,
    else 0; the metrics of a failed source are left out. A scrape never fails with 500.
``tireopt_scrape_duration_seconds{source}`` (gauge)
    Time spent reading each source (the worker inspection waits its whole timeout).

Every broker call has a timeout of at most ``timeout_s`` (1 s) and no connection retries.
"""

from __future__ import annotations

import hmac
import logging
import threading
import time
from collections.abc import Callable, Iterator
from datetime import timedelta
from typing import Any

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import JSONResponse, Response
from prometheus_client import CollectorRegistry
from prometheus_client.core import (
    CounterMetricFamily,
    GaugeMetricFamily,
    Metric,
    SummaryMetricFamily,
)
from prometheus_client.exposition import choose_encoder
from sqlalchemy import func, or_, select

from services.config import Settings, get_settings
from services.db.engine import Database
from services.db.models import Individual, Job, utcnow
from services.states import JobStatus

log = logging.getLogger("tireopt.api.metrics")

router = APIRouter(tags=["health"])

#: Seconds of finished batches ``tireopt_batch_eval_seconds`` summarises.
WINDOW_S = 600.0
#: Quantiles of ``tireopt_batch_eval_seconds``.
QUANTILES = (0.5, 0.9, 0.99)
#: Upper bound of every broker call (connect, command, worker inspection).
BROKER_TIMEOUT_S = 1.0
#: kombu's default Redis priority steps: messages of priority p > 0 wait in ``queue\\x06\\x16p``.
_PRIORITY_STEPS = (3, 6, 9)
_PRIORITY_SEP = "\x06\x16"

_REGISTRY_ATTR = "metrics_registry"
_registry_lock = threading.Lock()


def quantile(sorted_values: list[float], q: float) -> float:
    """Linear-interpolated quantile ``q`` of non-empty ascending ``sorted_values``."""
    pos = q * (len(sorted_values) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (pos - lo)


class ServiceCollector:
    """A ``prometheus_client`` collector (``collect()``) reading the database and the broker.

    Parameters
    ----------
    db:
        The service database.
    settings:
        ``executor``, ``workers``, ``broker_url`` and ``celery_queue`` are read.
    timeout_s:
        Bound of each broker call (Redis connect/command, Celery inspection).
    """

    def __init__(self, db: Database, settings: Settings, timeout_s: float = BROKER_TIMEOUT_S):
        self.db = db
        self.settings = settings
        self.timeout_s = min(timeout_s, BROKER_TIMEOUT_S)
        self._celery: Any = None
        self._lock = threading.Lock()  # one scrape at a time (the broker connections)

    # ------------------------------------------------------------------ collector protocol
    def describe(self) -> list[Metric]:
        """Nothing: registering must not read the sources (the app may not be started)."""
        return []

    def collect(self) -> Iterator[Metric]:
        """Read every source; a failing one is reported in ``tireopt_scrape_error``."""
        with self._lock:
            errors = GaugeMetricFamily(
                "tireopt_scrape_error", "1 if reading the source failed in this scrape",
                labels=["source"],
            )  # fmt: skip
            durations = GaugeMetricFamily(
                "tireopt_scrape_duration_seconds", "Seconds spent reading the source",
                labels=["source"],
            )  # fmt: skip
            out: list[Metric] = []
            sources: list[tuple[str, Callable[[], list[Metric]]]] = [("database", self._database)]
            if self.settings.executor == "celery":
                sources += [("broker", self._queue_depth), ("workers", self._celery_workers)]
            else:
                out.append(self._gauge("tireopt_workers", WORKERS_DOC, self.settings.workers))
            broker_down = False
            for name, read in sources:
                t0 = time.perf_counter()
                failed = 0
                if name == "workers" and broker_down:
                    failed = 1  # no worker is reachable; inspecting would only wait
                else:
                    try:
                        out.extend(read())
                    except Exception as exc:
                        failed = 1
                        broker_down |= name == "broker"
                        log.warning("metrics: reading %s failed: %s: %s",
                                    name, type(exc).__name__, exc)  # fmt: skip
                errors.add_metric([name], failed)
                durations.add_metric([name], time.perf_counter() - t0)
            out += [errors, durations]
        return iter(out)

    # ------------------------------------------------------------------ sources
    @staticmethod
    def _gauge(name: str, doc: str, value: float) -> GaugeMetricFamily:
        return GaugeMetricFamily(name, doc, value=value)

    def _database(self) -> list[Metric]:
        """Jobs per state, evaluations, batch times of the window (one read transaction)."""
        cutoff = utcnow() - timedelta(seconds=WINDOW_S)
        with self.db.read() as s:
            counts = dict(s.execute(select(Job.status, func.count()).group_by(Job.status)).all())
            evaluated = s.scalar(select(func.coalesce(func.sum(Job.evaluations), 0)))
            # only jobs still running or finished within the window can have fresh batches
            # (narrows the scan to the (job_id, generation, status) index)
            recent_jobs = select(Job.id).where(
                or_(Job.finished_at.is_(None), Job.finished_at >= cutoff)
            )
            batches = s.execute(
                select(func.sum(Individual.eval_s))
                .where(
                    Individual.job_id.in_(recent_jobs),
                    Individual.finished_at >= cutoff,
                    Individual.eval_s.is_not(None),
                )
                .group_by(Individual.job_id, Individual.generation, Individual.finished_at)
            ).scalars()
            times = sorted(float(t) for t in batches)
        jobs = GaugeMetricFamily("tireopt_jobs", "Jobs per state", labels=["state"])
        for state in JobStatus:
            jobs.add_metric([state.value], int(counts.get(state.value, 0)))
        known = {state.value for state in JobStatus}
        for state, n in sorted(counts.items()):  # a state this code does not know
            if state not in known:
                jobs.add_metric([str(state)], int(n))
        total = CounterMetricFamily(
            "tireopt_individuals_evaluated",
            "Individuals whose simulation result was stored (sum of jobs.evaluations)",
            value=int(evaluated or 0),
        )
        return [jobs, total, _batch_summary(times)]

    def _queue_depth(self) -> list[Metric]:
        """``LLEN`` of the Celery queue (and its priority sub-queues) in Redis."""
        url = self.settings.broker_url
        if not url.startswith(("redis://", "rediss://", "unix://")):
            raise ValueError(f"queue depth: only a Redis broker is supported (got {url!r})")
        # deferred: start-up: the broker is probed only when metrics are asked for
        import redis
        from redis.backoff import NoBackoff
        from redis.retry import Retry

        client = redis.Redis.from_url(
            url, socket_timeout=self.timeout_s, socket_connect_timeout=self.timeout_s,
            retry=Retry(NoBackoff(), 0), retry_on_timeout=False, health_check_interval=0,
        )  # fmt: skip
        try:
            queue = self.settings.celery_queue
            keys = [queue, *(f"{queue}{_PRIORITY_SEP}{p}" for p in _PRIORITY_STEPS)]
            pipe = client.pipeline(transaction=False)
            for k in keys:
                pipe.llen(k)
            depth = sum(int(n) for n in pipe.execute())
        finally:
            client.close()
        return [self._gauge("tireopt_queue_depth", "Tasks waiting in the broker queue", depth)]

    def _celery_workers(self) -> list[Metric]:
        """Live worker processes; a Celery app of our own with bounded connection attempts."""
        # deferred: start-up: celery loads only when metrics are asked for
        from services.executors.celery import live_worker_processes

        n = live_worker_processes(self._celery_app(), self.timeout_s)
        return [self._gauge("tireopt_workers", WORKERS_DOC, n)]

    def _celery_app(self) -> Any:
        if self._celery is None:
            # deferred: start-up: the broker is probed only when metrics are asked for
            from celery import Celery

            app = Celery("tireopt-metrics", broker=self.settings.broker_url, set_as_current=False)
            app.conf.update(
                broker_connection_timeout=self.timeout_s,
                broker_connection_retry=False,
                broker_transport_options={
                    "max_retries": 0,
                    "socket_timeout": self.timeout_s,
                    "socket_connect_timeout": self.timeout_s,
                },
            )
            self._celery = app
        return self._celery


WORKERS_DOC = "Worker processes evaluating batches (live Celery pool processes, or local pool)"


def _batch_summary(times: list[float]) -> SummaryMetricFamily:
    """``tireopt_batch_eval_seconds`` of ascending batch ``times`` (quantiles when any)."""
    name = "tireopt_batch_eval_seconds"
    summary = SummaryMetricFamily(
        name,
        f"Simulation seconds per batch, batches stored in the last {WINDOW_S:g} s",
        count_value=len(times),
        sum_value=float(sum(times)),
    )
    for q in QUANTILES:
        value = quantile(times, q) if times else float("nan")
        summary.add_sample(name, {"quantile": f"{q:g}"}, value)
    return summary


def registry_for(app: FastAPI) -> CollectorRegistry:
    """The app's registry with one :class:`ServiceCollector`, made on first use (the lifespan
    has opened the database by then) and again if the lifespan ran anew (a new handle)."""
    db = getattr(app.state, "db", None)
    settings = getattr(app.state, "settings", None)
    if db is None or settings is None:  # lifespan not run: report it, do not fail
        registry = CollectorRegistry(auto_describe=False)
        registry.register(_NotStartedCollector())
        return registry
    with _registry_lock:
        cached = getattr(app.state, _REGISTRY_ATTR, None)
        if cached is None or cached[0] is not db:
            registry = CollectorRegistry(auto_describe=False)
            registry.register(ServiceCollector(db, settings))
            cached = (db, registry)
            setattr(app.state, _REGISTRY_ATTR, cached)
    return cached[1]


class _NotStartedCollector:
    """``tireopt_scrape_error{source="database"} 1`` only (an app whose lifespan did not run)."""

    def collect(self) -> Iterator[Metric]:
        errors = GaugeMetricFamily(
            "tireopt_scrape_error", "1 if reading the source failed in this scrape",
            labels=["source"],
        )  # fmt: skip
        errors.add_metric(["database"], 1)
        yield errors


def render(registry: CollectorRegistry, accept: str | None) -> tuple[bytes, str]:
    """The exposition (text format, or OpenMetrics if ``accept`` asks for it)."""
    encoder, content_type = choose_encoder(accept or "")
    return encoder(registry), content_type


#: Client addresses answered without a token when ``metrics_public`` is off.
LOOPBACK = frozenset({"127.0.0.1", "::1"})


def _refusal(request: Request) -> JSONResponse | None:
    """Who may scrape (issue 21): with ``TIREOPT_METRICS_TOKEN`` set, a client sending it as
    a bearer token; else, unless ``TIREOPT_METRICS_PUBLIC``, clients on the loopback
    interface only. The metrics are aggregates over all users (no user appears in them)."""
    settings = getattr(request.app.state, "settings", None) or get_settings()
    if settings.metrics_token:
        sent = request.headers.get("authorization", "")
        if not hmac.compare_digest(sent.encode(), f"Bearer {settings.metrics_token}".encode()):
            return JSONResponse(
                {"detail": "metrics: send 'Authorization: Bearer <TIREOPT_METRICS_TOKEN>'"}, 401,
                headers={"WWW-Authenticate": "Bearer"},
            )  # fmt: skip
        return None
    host = request.client.host if request.client is not None else None
    if settings.metrics_public or host in LOOPBACK:
        return None
    return JSONResponse({"detail": "metrics: answered on the loopback interface only; set "
                         "TIREOPT_METRICS_TOKEN (or TIREOPT_METRICS_PUBLIC=1) to scrape "
                         "from elsewhere"}, 403)  # fmt: skip


@router.get("/metrics", include_in_schema=False)
def metrics_route(request: Request) -> Response:
    """Prometheus metrics (:func:`_refusal` says who may read them); never 500 for a failing
    source."""
    refused = _refusal(request)
    if refused is not None:
        return refused
    body, content_type = render(registry_for(request.app), request.headers.get("accept"))
    return Response(content=body, media_type=content_type)


__all__ = ["WINDOW_S", "ServiceCollector", "registry_for", "router"]
