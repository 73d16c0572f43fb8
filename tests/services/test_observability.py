"""Observability: ``GET /metrics`` against the database and the broker, JSON logs, ``workers``.

* ``/metrics`` over :class:`fastapi.testclient.TestClient` on a temporary SQLite database with
  jobs in several states (``create_job`` + direct status updates): the ``tireopt_jobs``
  gauges equal the rows, the counter equals ``SUM(jobs.evaluations)``, the batch summary
  reconstructs the batches :func:`services.results_store.store_batch_results` wrote and
  leaves out batches older than the window;
* a dead broker (``executor=celery``, ``redis://127.0.0.1:1/0``) is a
  ``tireopt_scrape_error{source=...} 1``, not a 500, and costs no retries; a live Redis gives
  the queue depth and, with a real ``tireopt worker -c 1`` (JSON logs), ``tireopt_workers 1``;
* :func:`services.logging_config.configure_logging`: JSON lines parse and carry
  ``job_id``/``generation`` (also from the coordinator's own log call), text lines show them;
  the Celery hook keeps Celery from installing its handlers; ``tireopt serve`` with
  ``TIREOPT_LOG_FORMAT=json`` logs uvicorn's lines as JSON too;
* ``tireopt workers --json`` against a dead broker prints ``[]`` and exits 0 (the chosen
  behaviour: "no live worker"; it takes ~7 s, kombu's connection retries of ``worker.app``).
"""

from __future__ import annotations

import io
import json
import logging
import math
import os
import signal
import subprocess
import sys
import time
from datetime import timedelta
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient
from prometheus_client.parser import text_string_to_metric_families
from sqlalchemy import update

from api.main import create_app
from services.config import Settings
from services.coordinator import Coordinator
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.db.models import Individual, Job, utcnow
from services.evaluation import BatchResult
from services.jobs import create_job
from services.logging_config import (
    JsonFormatter,
    TextFormatter,
    configure_logging,
    install_celery_hook,
)
from services.results_store import store_batch_results
from services.security import create_key
from services.spec import JobSpec
from services.states import IndividualStatus, JobStatus
from tests.api.server import TIREOPT, free_port
from tests.infra.redis_server import RedisServer, ServiceError
from tests.paths import MF61_TIR, REPO_ROOT

DEAD_BROKER = "redis://127.0.0.1:1/0"

SPEC = {
    "base_tire": {"tir": MF61_TIR.read_text()},
    "maneuvers": [{"name": "step_steer"}],
    "targets": [
        {"omc": "step_yaw_gain", "value": 0.45, "weight": 1.0, "range": 0.1},
        {"omc": "step_yaw_response_time", "value": 0.2, "weight": 1.0},
    ],
    "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}],
    "optimizer": {"strategy": "ga", "settings": {"pop0": 6, "pop_min": 4, "max_generations": 2}},
    "seed": 3,
}

#: (state, evaluations) of the jobs the database fixture inserts.
JOBS = [
    (JobStatus.QUEUED, 0),
    (JobStatus.QUEUED, 0),
    (JobStatus.RUNNING, 40),
    (JobStatus.COMPLETED, 120),
    (JobStatus.COMPLETED, 96),
    (JobStatus.FAILED, 7),
    (JobStatus.CANCELLED, 12),
]


# ---------------------------------------------------------------------- helpers
Samples = dict[tuple[str, tuple[tuple[str, str], ...]], float]


def parse(text: str) -> Samples:
    """``{(sample name, sorted labels): value}`` of a Prometheus text exposition."""
    return {
        (s.name, tuple(sorted(s.labels.items()))): s.value
        for family in text_string_to_metric_families(text)
        for s in family.samples
    }


def scrape(client: TestClient) -> Samples:
    r = client.get("/metrics")
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("text/plain"), r.headers
    return parse(r.text)


def value(samples: Samples, name: str, **labels: str) -> float:
    return samples[(name, tuple(sorted(labels.items())))]


def names(samples: Samples) -> set[str]:
    return {name for name, _ in samples}


@pytest.fixture
def database(tmp_path):
    """A migrated SQLite file with the :data:`JOBS` (created QUEUED, then set directly)."""
    url = f"sqlite:///{tmp_path / 'obs.db'}"
    ensure_schema(url)
    db = Database(url)
    settings = Settings(database_url=url, max_running_jobs_per_user=100)
    with db.transaction() as s:
        create_key(s, "alice")
    ids = []
    for state, evaluations in JOBS:
        with db.transaction() as s:
            job = create_job(s, 1, JobSpec.model_validate(SPEC), settings)
            ids.append(job.id)
        with db.transaction() as s:
            s.execute(
                update(Job).where(Job.id == job.id)
                .values(status=state, evaluations=evaluations,
                        finished_at=utcnow() if state not in (JobStatus.QUEUED,
                                                              JobStatus.RUNNING) else None)
            )  # fmt: skip
    yield url, db, ids
    db.dispose()


def app_client(url: str, **settings) -> TestClient:
    """A client of the app; TestClient's peer is ``testclient``, not a loopback address, so
    the metrics are public unless the test says otherwise."""
    settings.setdefault("metrics_public", True)
    app = create_app(Settings(database_url=url, **settings), run_coordinator=False)
    return TestClient(app)


# ---------------------------------------------------------------------- /metrics: database
def test_job_gauges_and_counter_match_the_database(database):
    """Every state has a gauge (0 if none) equal to its rows; the counter is the sum."""
    url, _db, _ids = database
    with app_client(url, workers=3) as client:
        samples = scrape(client)
    for state in JobStatus:
        expected = sum(1 for s, _ in JOBS if s == state)
        assert value(samples, "tireopt_jobs", state=state.value) == expected, state
    assert value(samples, "tireopt_individuals_evaluated_total") == sum(e for _, e in JOBS)
    assert value(samples, "tireopt_workers") == 3  # local executor: settings.workers
    assert "tireopt_queue_depth" not in names(samples)  # no broker queue with local
    assert value(samples, "tireopt_scrape_error", source="database") == 0


def test_metrics_follow_changes_across_processes(database):
    """Values are read at scrape time: a change written by another handle shows up."""
    url, db, ids = database
    with app_client(url) as client:
        before = scrape(client)
        with db.transaction() as s:  # another process's write (a separate engine)
            s.execute(update(Job).where(Job.id == ids[0]).values(status=JobStatus.RUNNING))
            s.execute(update(Job).where(Job.id == ids[2]).values(evaluations=Job.evaluations + 5))
        after = scrape(client)
    assert value(after, "tireopt_jobs", state="QUEUED") == value(
        before, "tireopt_jobs", state="QUEUED") - 1  # fmt: skip
    assert value(after, "tireopt_jobs", state="RUNNING") == 2
    assert value(after, "tireopt_individuals_evaluated_total") == (
        value(before, "tireopt_individuals_evaluated_total") + 5
    )


def _leased_rows(db: Database, job_id: str, generation: int, n: int, start: int) -> list[int]:
    with db.transaction() as s:
        rows = [
            Individual(
                job_id=job_id, generation=generation, index=start + i, genome=[1.0, 1.0],
                cvs={"ky_nom": 1.0, "mu_y_nom": 1.0}, status=IndividualStatus.LEASED,
                attempt=1, lease_owner="local-test", lease_expires_at=utcnow(),
            )
            for i in range(n)
        ]  # fmt: skip
        s.add_all(rows)
        s.flush()
        return [r.id for r in rows]


def _batch(job_id: str, ids: list[int], eval_s: float) -> BatchResult:
    return BatchResult(
        job_id, 0, ids, [[0.4, 0.2]] * len(ids), [IndividualStatus.DONE] * len(ids),
        [None] * len(ids), eval_s, "test:1",
    )  # fmt: skip


def test_batch_summary_reconstructs_stored_batches(database):
    """Two batches stored by ``store_batch_results`` (3 rows in 1.5 s, 2 rows in 2.0 s) are
    two observations 1.5 and 2.0; a batch older than the window and rows without eval_s are
    left out."""
    url, db, ids = database
    running = ids[2]
    with db.transaction() as s:
        s.execute(update(Job).where(Job.id == running).values(objective=None))
    a = _leased_rows(db, running, 0, 3, 0)
    b = _leased_rows(db, running, 0, 2, 3)
    old = _leased_rows(db, running, 0, 2, 5)
    abandoned = _leased_rows(db, running, 0, 1, 7)
    assert store_batch_results(db, _batch(running, a, 1.5)) == 3
    assert store_batch_results(db, _batch(running, b, 2.0)) == 2
    assert store_batch_results(db, _batch(running, old, 9.0)) == 2
    with db.transaction() as s:
        s.execute(
            update(Individual).where(Individual.id.in_(old))
            .values(finished_at=utcnow() - timedelta(minutes=20))
        )  # fmt: skip
        s.execute(
            update(Individual).where(Individual.id.in_(abandoned))
            .values(status=IndividualStatus.ABANDONED, finished_at=utcnow(), eval_s=None)
        )  # fmt: skip
    with app_client(url) as client:
        samples = scrape(client)
    assert value(samples, "tireopt_batch_eval_seconds_count") == 2
    assert value(samples, "tireopt_batch_eval_seconds_sum") == pytest.approx(3.5)
    assert value(samples, "tireopt_batch_eval_seconds", quantile="0.5") == pytest.approx(1.75)
    assert value(samples, "tireopt_batch_eval_seconds", quantile="0.99") == pytest.approx(1.995)
    # the counter saw all 7 stored results (the old batch included)
    assert value(samples, "tireopt_individuals_evaluated_total") == sum(e for _, e in JOBS) + 7


def test_empty_window_summary_is_nan(tmp_path):
    url = f"sqlite:///{tmp_path / 'empty.db'}"
    with app_client(url) as client:
        samples = scrape(client)
    assert value(samples, "tireopt_batch_eval_seconds_count") == 0
    assert math.isnan(value(samples, "tireopt_batch_eval_seconds", quantile="0.5"))
    assert all(value(samples, "tireopt_jobs", state=s.value) == 0 for s in JobStatus)


def test_metrics_are_public_only_when_configured_and_stay_out_of_the_schema(tmp_path):
    """With ``metrics_public`` no key is needed; /metrics is not in the OpenAPI document."""
    url = f"sqlite:///{tmp_path / 'schema.db'}"
    with app_client(url) as client:
        assert client.get("/metrics").status_code == 200
        assert "/metrics" not in client.app.openapi()["paths"]


def test_metrics_need_the_token_or_a_loopback_client(tmp_path):
    """Without ``metrics_public``: a client that is not on the loopback interface gets 403
    (TestClient's peer is ``testclient``); with ``metrics_token`` set, only that bearer token
    is answered (401 otherwise), from anywhere. A user's API key is not a metrics token."""
    url = f"sqlite:///{tmp_path / 'auth.db'}"
    with app_client(url, metrics_public=False) as client:
        r = client.get("/metrics")
        assert r.status_code == 403 and "TIREOPT_METRICS_TOKEN" in r.json()["detail"]
    token = "s3cret-metrics-token-0123"
    with app_client(url, metrics_public=False, metrics_token=token) as client:
        assert client.get("/metrics").status_code == 401
        bad = client.get("/metrics", headers={"Authorization": "Bearer nope"})
        assert bad.status_code == 401 and bad.headers["WWW-Authenticate"] == "Bearer"
        ok = client.get("/metrics", headers={"Authorization": f"Bearer {token}"})
        assert ok.status_code == 200 and "tireopt_jobs" in ok.text


def test_openmetrics_when_asked(tmp_path):
    """Prometheus asks for OpenMetrics (``Accept``); the same families come back in it."""
    from prometheus_client.openmetrics.parser import text_string_to_metric_families as om

    url = f"sqlite:///{tmp_path / 'om.db'}"
    accept = "application/openmetrics-text; version=1.0.0"
    with app_client(url) as client:
        r = client.get("/metrics", headers={"Accept": accept})
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("application/openmetrics-text")
    assert r.text.endswith("# EOF\n")
    families = {f.name for f in om(r.text)}
    expected = {"tireopt_jobs", "tireopt_individuals_evaluated", "tireopt_batch_eval_seconds"}
    assert expected <= families


def test_registry_per_app(tmp_path):
    """Two apps on two databases report their own numbers (no shared global registry)."""
    one, two = (f"sqlite:///{tmp_path / n}" for n in ("one.db", "two.db"))
    ensure_schema(two)
    db = Database(two)
    with db.transaction() as s:
        create_key(s, "bob")
        create_job(s, 1, JobSpec.model_validate(SPEC), Settings(database_url=two))
    db.dispose()
    with app_client(one) as c1, app_client(two) as c2:
        assert value(scrape(c1), "tireopt_jobs", state="QUEUED") == 0
        assert value(scrape(c2), "tireopt_jobs", state="QUEUED") == 1
        assert c1.app.state.metrics_registry[1] is not c2.app.state.metrics_registry[1]


def test_without_lifespan_reports_the_database_error(tmp_path):
    """An app whose lifespan never ran (no database handle) answers 200 with the error."""
    app = create_app(Settings(database_url=f"sqlite:///{tmp_path / 'x.db'}",
                              metrics_public=True), run_coordinator=False)  # fmt: skip
    client = TestClient(app)  # no ``with``: the lifespan does not run
    samples = scrape(client)
    assert value(samples, "tireopt_scrape_error", source="database") == 1


def test_database_failure_is_a_scrape_error(database):
    """The database going away during the app's life is reported, not raised: the file is
    renamed, so SQLite opens a new, empty one without the tables."""
    url, _db, _ids = database
    path = Path(url.removeprefix("sqlite:///"))
    with app_client(url) as client:
        client.app.state.db.engine.dispose()
        path.rename(path.with_suffix(".gone"))
        samples = scrape(client)
    assert value(samples, "tireopt_scrape_error", source="database") == 1
    assert "tireopt_jobs" not in names(samples)


# ---------------------------------------------------------------------- /metrics: broker
def test_dead_broker_is_a_scrape_error_not_a_500(database):
    """executor=celery with nothing listening on the broker port: 200 within a second or
    two, ``scrape_error`` 1 for broker and workers, the database metrics still there."""
    url, _db, _ids = database
    with app_client(url, executor="celery", broker_url=DEAD_BROKER) as client:
        t0 = time.monotonic()
        samples = scrape(client)
        elapsed = time.monotonic() - t0
    assert elapsed < 3.0, f"a dead broker must not stall the scrape ({elapsed:.1f} s)"
    assert value(samples, "tireopt_scrape_error", source="broker") == 1
    assert value(samples, "tireopt_scrape_error", source="workers") == 1
    assert value(samples, "tireopt_scrape_error", source="database") == 0
    assert value(samples, "tireopt_jobs", state="COMPLETED") == 2
    assert not {"tireopt_queue_depth", "tireopt_workers"} & names(samples)


@pytest.fixture(scope="module")
def own_redis():
    """A private redis-server (the workers inspection sees every worker of a broker)."""
    try:
        server = RedisServer().start()
    except ServiceError as exc:
        pytest.fail(f"redis-server unavailable: {exc}", pytrace=False)
    yield server
    server.close()


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("TIREOPT_")}
    env["PYTHONUNBUFFERED"] = "1"
    env.update(extra)
    return env


def _stop(proc: subprocess.Popen) -> None:
    """SIGTERM the process group we started (SIGKILL after 15 s) and reap it."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def _json_lines(text: str) -> list[dict]:
    """Every non-empty line parsed as JSON (fails on the first line that is not)."""
    out = []
    for line in text.splitlines():
        if line.strip():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pytest.fail(f"not a JSON log line: {line!r}\n---\n{text[-3000:]}")
    return out


def test_live_broker_queue_depth_and_worker_json_logs(database, own_redis, tmp_path):
    """A live Redis: the queue depth is the LLEN of the queue; a real ``tireopt worker -c 1``
    with ``TIREOPT_LOG_FORMAT=json`` logs JSON only (carrying ``worker``) and is counted."""
    import redis

    url, _db, _ids = database
    queue = "obs.depth"
    client = redis.Redis.from_url(own_redis.url)
    client.delete(queue)
    client.lpush(queue, "a", "b", "c")
    err_path = tmp_path / "worker.err"
    env = _env(
        TIREOPT_BROKER_URL=own_redis.url, TIREOPT_DATABASE_URL=url, TIREOPT_LOG_FORMAT="json",
        TIREOPT_CELERY_QUEUE="obs.work",
    )  # fmt: skip
    with err_path.open("wb") as err:
        proc = subprocess.Popen(
            [*TIREOPT, "worker", "-c", "1", "--name", "obs@%h"], cwd=REPO_ROOT, env=env,
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err,
            start_new_session=True,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while "ready." not in err_path.read_text(errors="replace"):
            assert proc.poll() is None, err_path.read_text(errors="replace")
            assert time.monotonic() < deadline, err_path.read_text(errors="replace")
            time.sleep(0.1)
        settings = {"executor": "celery", "broker_url": own_redis.url, "celery_queue": queue}
        with app_client(url, **settings) as app:
            samples = scrape(app)
    finally:
        _stop(proc)
        client.delete(queue)
        client.close()
    assert value(samples, "tireopt_scrape_error", source="broker") == 0
    assert value(samples, "tireopt_scrape_error", source="workers") == 0
    assert value(samples, "tireopt_queue_depth") == 3
    assert value(samples, "tireopt_workers") == 1
    lines = _json_lines(err_path.read_text(errors="replace"))
    ready = [d for d in lines if "ready." in d["message"]]
    assert ready, lines
    assert {"ts", "level", "logger", "message"} <= set(ready[0])
    assert ready[0]["worker"].startswith("celery-")


# ---------------------------------------------------------------------- logging
@pytest.fixture
def restore_logging():
    """Put the root logger's handlers and level back after the test."""
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    yield
    for h in list(root.handlers):
        root.removeHandler(h)
    for h in handlers:
        root.addHandler(h)
    root.setLevel(level)
    logging.captureWarnings(False)


def test_json_lines_parse_and_carry_the_context(restore_logging):
    buf = io.StringIO()
    configure_logging("info", True, stream=buf)
    log = logging.getLogger("tireopt.test")
    log.info("generation %d told", 0, extra={"job_id": "j-1", "generation": 0})
    log.debug("hidden")  # below the level
    try:
        raise RuntimeError("boom\nsecond line")
    except RuntimeError:
        log.exception("pass failed", extra={"job_id": "j-2", "generation": 4, "worker": "w1"})
    log.info("no context")
    lines = buf.getvalue().splitlines()
    assert len(lines) == 3, lines
    first, second, third = (json.loads(line) for line in lines)
    assert first["message"] == "generation 0 told"
    assert (first["job_id"], first["generation"]) == ("j-1", 0)  # generation 0 kept
    assert first["level"] == "INFO" and first["logger"] == "tireopt.test"
    assert first["ts"].endswith("Z") and "T" in first["ts"]
    assert (second["job_id"], second["generation"], second["worker"]) == ("j-2", 4, "w1")
    assert "RuntimeError: boom" in second["exc"]
    assert not {"job_id", "generation", "worker", "exc"} & set(third)


def test_coordinator_log_call_in_json(tmp_path, restore_logging):
    """The coordinator's own ``extra=`` (a failed batch) comes out as JSON fields."""
    url = f"sqlite:///{tmp_path / 'c.db'}"
    ensure_schema(url)
    db = Database(url)
    buf = io.StringIO()
    configure_logging("INFO", True, stream=buf)
    from tests.services.doubles import HoldingQueue

    coordinator = Coordinator(db, executor=HoldingQueue(), settings=Settings(database_url=url))
    failed = BatchResult("job-7", 3, [1, 2], [], [], [], 0.1, "w", "ValueError: diverged")
    assert coordinator.store_results(failed) == 0
    db.dispose()
    (line,) = buf.getvalue().splitlines()
    doc = json.loads(line)
    assert doc["logger"] == "tireopt.coordinator" and doc["level"] == "WARNING"
    assert (doc["job_id"], doc["generation"]) == ("job-7", 3)
    assert "diverged" in doc["message"]


def test_text_format_shows_the_context(restore_logging):
    buf = io.StringIO()
    handler = configure_logging(logging.INFO, False, worker="w9", stream=buf)
    assert isinstance(handler.formatter, TextFormatter)
    logging.getLogger("tireopt.x").warning("stored", extra={"job_id": "j", "generation": 1})
    line = buf.getvalue().strip()
    assert " WARNING tireopt.x stored [job_id=j generation=1 worker=w9]" in line
    configure_logging("INFO", True, stream=buf)  # again: the handler is replaced, not added
    ours = [h for h in logging.getLogger().handlers if isinstance(h.formatter, JsonFormatter)]
    assert len(ours) == 1 and len(logging.getLogger().handlers) == 1


def test_log_settings_from_the_environment(monkeypatch):
    monkeypatch.setenv("TIREOPT_LOG_FORMAT", "json")
    monkeypatch.setenv("TIREOPT_LOG_LEVEL", "debug")
    s = Settings()
    assert (s.log_format, s.log_level) == ("json", "DEBUG")
    monkeypatch.setenv("TIREOPT_LOG_FORMAT", "xml")
    with pytest.raises(ValueError, match="log_format"):
        Settings()
    with pytest.raises(ValueError, match="level"):
        configure_logging("loud", True)


def test_celery_hook_keeps_celery_from_configuring_logging(restore_logging, monkeypatch):
    """With the receiver connected, Celery's logging set-up installs nothing of its own and
    does not redirect stdout; the root handler is ours (JSON)."""
    from celery import Celery
    from celery.app.log import Logging
    from celery.signals import setup_logging

    # what app.log.setup() changes beyond logging: restored after the test
    monkeypatch.setattr(Logging, "_setup", Logging._setup)
    for var in ("CELERY_LOG_LEVEL", "CELERY_LOG_FILE"):
        monkeypatch.setenv(var, os.environ.get(var, ""))
    receiver = install_celery_hook("INFO", True, worker=lambda: "celery-test-1")
    app = Celery("obs-test", set_as_current=False)
    stdout = sys.stdout
    try:
        handled = app.log.setup(loglevel="INFO", redirect_stdouts=True)
    finally:
        setup_logging.disconnect(receiver)
        monkeypatch.setattr(sys, "stdout", stdout)
    assert handled
    assert sys.stdout is stdout
    (handler,) = logging.getLogger().handlers
    assert isinstance(handler.formatter, JsonFormatter)


def test_serve_logs_json(tmp_path):
    """``tireopt serve`` with TIREOPT_LOG_FORMAT=json: uvicorn's start-up and access lines
    are JSON (uvicorn runs with ``log_config=None``); /metrics answers on the real server."""
    port = free_port()
    err_path = tmp_path / "serve.err"
    env = _env(TIREOPT_DATABASE_URL=f"sqlite:///{tmp_path / 's.db'}", TIREOPT_LOG_FORMAT="json")
    cmd = [*TIREOPT, "serve", "--host", "127.0.0.1", "--port", str(port), "--no-coordinator"]
    with err_path.open("wb") as err:
        proc = subprocess.Popen(
            cmd, cwd=REPO_ROOT, env=env, stdin=subprocess.DEVNULL, stdout=err,
            stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while True:
            assert proc.poll() is None, err_path.read_text(errors="replace")
            try:
                r = httpx.get(f"http://127.0.0.1:{port}/metrics", timeout=5)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline, err_path.read_text(errors="replace")
                time.sleep(0.1)
    finally:
        _stop(proc)
    assert r.status_code == 200
    assert value(parse(r.text), "tireopt_jobs", state="RUNNING") == 0
    lines = _json_lines(err_path.read_text(errors="replace"))
    assert any(d["logger"] == "uvicorn.error" and "startup complete" in d["message"]
               for d in lines), lines  # fmt: skip
    assert any(d["logger"] == "uvicorn.access" and "/metrics" in d["message"]
               for d in lines), lines  # fmt: skip


# ---------------------------------------------------------------------- tireopt workers
def test_workers_json_against_a_dead_broker():
    """``tireopt workers --json``: ``[]`` and exit 0 ("no live worker"), within 5 s.

    The broker is probed once within ``--timeout`` before the inspection; without the probe
    kombu's connection retries took about 6 s.
    """
    t0 = time.monotonic()
    proc = subprocess.run(
        [*TIREOPT, "workers", "--json", "--timeout", "1"], cwd=REPO_ROOT,
        env=_env(TIREOPT_BROKER_URL=DEAD_BROKER), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    elapsed = time.monotonic() - t0
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == []
    assert elapsed < 5, f"took {elapsed:.1f} s"
