"""Property-based contract test of the whole API with schemathesis (in-process, ASGI).

Every operation of the OpenAPI document is called with generated requests (positive and
negative) authenticated by a real API key; each response must not be a 5xx and must conform
to the document: a declared status code, the declared content type, the declared schema and
headers. The app runs on a temporary SQLite database with no coordinator, so no job ever
starts (a job stream on a queued job would never end; schemathesis cuts event streams short
anyway). schemathesis runs the app's lifespan itself (started with the first request, ended
when the test ends).

``POST /v1/simulations`` can run a real simulation (the first one compiles the numba
kernels), so it gets its own test with few examples.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.python import asgi
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from api.main import create_app
from services.config import Settings
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.security import create_key
from tests.paths import MF61_TIR

CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
]
SIMULATIONS = "/v1/simulations"
#: Generated requests per operation (the fuzzing phase; schemathesis adds its explicit
#: examples and coverage cases). Derandomized, so a run is reproducible.
MAX_EXAMPLES = 25
SIMULATION_EXAMPLES = 5
#: Seconds a single request may take (an event stream is cut short at this point).
REQUEST_TIMEOUT_S = 20


#: The app under test on a temporary SQLite database (removed when the module's tests end).
_TMP = tempfile.TemporaryDirectory(prefix="tireopt-schemathesis-")
DATABASE_URL = f"sqlite:///{Path(_TMP.name) / 'api.db'}"
APP = create_app(Settings(database_url=DATABASE_URL), run_coordinator=False)
# Loading the document runs the app's lifespan (which migrates the database); schemathesis keeps
# it running for the test and ends it at the test's teardown.
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module")
def api_key() -> Iterator[str]:
    """A valid API key of user ``fuzzer``; the temporary database is removed afterwards."""
    ensure_schema(DATABASE_URL)
    db = Database(DATABASE_URL)
    try:
        with db.transaction() as s:
            key = create_key(s, "fuzzer")
    finally:
        db.dispose()
    yield key
    asgi.shutdown_lifespans()
    _TMP.cleanup()


def _call(case, api_key: str) -> None:
    case.call_and_validate(
        headers={"Authorization": f"Bearer {api_key}"}, checks=CHECKS, timeout=REQUEST_TIMEOUT_S
    )


@schema.exclude(path=SIMULATIONS, method="POST").parametrize()
@settings(
    max_examples=MAX_EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    derandomize=True,
)
def test_api_conforms(case, api_key):
    """Every operation but ``POST /v1/simulations``: no 5xx, responses as documented."""
    _call(case, api_key)


@schema.include(path=SIMULATIONS, method="POST").parametrize()
@settings(
    max_examples=SIMULATION_EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    derandomize=True,
)
def test_simulations_conform(case, api_key):
    """``POST /v1/simulations`` (may simulate for real): no 5xx, responses as documented."""
    _call(case, api_key)


def test_documented_flow(api_key):
    """The success responses fuzzing cannot reach (they need an existing tire or job).

    Upload a tire, read it, simulate it, submit a job and read everything about it, each call
    made through schemathesis so its response is validated against the document too.
    """
    auth = {"Authorization": f"Bearer {api_key}"}

    def call(path: str, method: str, status: int, **kwargs):
        kwargs.setdefault("path_parameters", {})
        timeout = kwargs.pop("timeout", REQUEST_TIMEOUT_S)
        headers = {**auth, **kwargs.pop("headers", {})}
        case = schema[path][method].Case(**kwargs)
        response = case.call_and_validate(headers=headers, checks=CHECKS, timeout=timeout)
        assert response.status_code == status, response.text
        return response

    tir = MF61_TIR.read_text(encoding="utf-8", errors="replace")
    tire = call("/v1/tires", "POST", 201, body={"name": "mf61", "tir": tir}).json()
    tid = {"tire_id": tire["id"]}
    call("/v1/tires", "GET", 200)
    call("/v1/tires/{tire_id}", "GET", 200, path_parameters=tid)
    call("/v1/tires/{tire_id}/cvs", "GET", 200, path_parameters=tid)
    sim = {"tires": [{"tire_id": tire["id"]}], "maneuvers": [{"name": "ramp_steer"}]}
    out = call(SIMULATIONS, "POST", 200, body=sim, timeout=120).json()
    assert len(out["status"]) == 1 and len(out["values"][0]) == len(out["omc"]), out

    spec = {
        "name": "contract",
        "base_tire": {"tire_id": tire["id"]},
        "maneuvers": [{"name": "ramp_steer"}],
        "targets_from_tire": {"tire": {"tire_id": tire["id"]}},
        "design_variables": [{"cv": "ky_nom"}],
        "optimizer": {"strategy": "ga", "settings": {"pop0": 6, "pop_min": 4,
                                                     "max_generations": 2}},
        "seed": 0,
    }  # fmt: skip
    job = call("/v1/jobs", "POST", 201, body=spec).json()
    jid = {"job_id": job["id"]}
    call("/v1/jobs", "GET", 200, query={"status": "QUEUED"})
    etag = call("/v1/jobs/{job_id}", "GET", 200, path_parameters=jid).headers["etag"][0]
    call("/v1/jobs/{job_id}", "GET", 304, path_parameters=jid, headers={"If-None-Match": etag})
    call("/v1/jobs/{job_id}/generations", "GET", 200, path_parameters=jid)
    call(
        "/v1/jobs/{job_id}/generations/{number}/individuals",
        "GET",
        200,
        path_parameters={**jid, "number": 0},
    )
    events = call("/v1/jobs/{job_id}/events", "GET", 200, path_parameters=jid).json()
    assert [e["kind"] for e in events] == ["status"]
    call("/v1/jobs/{job_id}/result", "GET", 409, path_parameters=jid)
    call("/v1/jobs/{job_id}/result.tir", "GET", 409, path_parameters=jid)
    assert (
        call("/v1/jobs/{job_id}/cancel", "POST", 200, path_parameters=jid).json()["status"]
        == "CANCELLING"
    )
    call("/v1/jobs/{job_id}/cancel", "POST", 200, path_parameters=jid)
    # No coordinator runs, so the job never ends: the stream is cut at the read timeout with
    # the events sent so far (QUEUED, CANCELLING).
    stream = call(
        "/v1/jobs/{job_id}/stream",
        "GET",
        200,
        path_parameters=jid,
        headers={"Last-Event-ID": "\u00b2"},  # a digit to str.isdigit, not to int(): ignored
        timeout=2,
    )
    assert stream.headers["content-type"][0].startswith("text/event-stream")
    assert "event: status" in stream.text

    # Unknown, overlong and other users' ids are 404 before any stream starts.
    long_id = "x" * 5000
    call("/v1/jobs/{job_id}/stream", "GET", 404, path_parameters={"job_id": long_id})
    call("/v1/jobs/{job_id}", "GET", 404, path_parameters={"job_id": long_id})
    call("/v1/tires/{tire_id}", "GET", 404, path_parameters={"tire_id": long_id})
    db = Database(DATABASE_URL)
    try:
        with db.transaction() as s:
            other = {"Authorization": f"Bearer {create_key(s, 'someone-else')}"}
    finally:
        db.dispose()
    call("/v1/jobs/{job_id}/stream", "GET", 404, path_parameters=jid, headers=other)
    call("/v1/tires/{tire_id}", "GET", 404, path_parameters=tid, headers=other)


def test_body_limit_and_undecodable_body(api_key):
    """A streamed (chunked) body over the limit is 413 ``ErrorMessage``, not FastAPI's 400; a
    body that is not UTF-8 is a 422 ``json_invalid`` like any other JSON decode error."""
    app = create_app(
        Settings(database_url=DATABASE_URL, max_body_bytes=4096), run_coordinator=False
    )
    headers = {"Authorization": f"Bearer {api_key}", "Content-Type": "application/json"}

    def chunks():
        for _ in range(10):
            yield b"x" * 1000

    with asgi.get_client(app) as client:  # runs the lifespan, like TestClient
        for body in (chunks(), b"x" * 5000):
            r = client.post("/v1/tires", data=body, headers=headers)
            assert r.status_code == 413, r.text
            assert r.json() == {"detail": "request body larger than 4096 bytes"}
        r = client.post("/v1/tires", data=b'{"name": "\x80"}', headers=headers)
        assert r.status_code == 422, r.text
        [err] = r.json()["detail"]
        assert err["type"] == "json_invalid" and err["loc"] == ["body"], err
