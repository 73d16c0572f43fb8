"""schemathesis with every check against a *live* ``tireopt serve``, coordinator running (issue 21).

The in-process run (``test_schemathesis.py``) has no coordinator, so a request that is
accepted and then breaks a job's start could never show there. Here the server is a real
``tireopt serve`` subprocess on its own SQLite file with its embedded coordinator and local
pool, and

* every operation is fuzzed (positive and negative data) with **all** of schemathesis's checks
  (``CHECKS.get_all()``: no 5xx, status codes, content types, headers and bodies as documented,
  negative data rejected, positive data accepted, missing headers, unsupported methods, use
  after free, resource availability, ignored auth, object-level authorization);
* a stateful run follows the document's links (a tire's id into its reads, a job's id into
  its reads and cancel) with, now and then, a real ``.tir`` text and a real small job spec on a
  tire uploaded before, so real tires and jobs are made, run and read.

Positive data may still be 422 on the three operations whose bodies carry what JSON Schema
cannot express — a ``.tir`` text that must parse, and a job or simulation whose catalogue
names, bounds, physics and cost are checked by the server (``POSITIVE_422``); everywhere else
a schema-valid request must be accepted. After the runs the server must still be up.
"""

from __future__ import annotations

import random
from collections.abc import Iterator

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import CHECKS, load_all_checks
from schemathesis.config import SchemathesisConfig

from tests.api.server import ServeProcess
from tests.paths import MF61_TIR

#: Operations whose schema-valid bodies the server may still refuse on what the schema cannot
#: say (422: a .tir text that parses; catalogue consistency, physical bounds, the cost cap;
#: 413: more tires than this server's TIREOPT_MAX_SIMULATION_TIRES, documented as such).
POSITIVE_422 = ("/v1/jobs", "/v1/tires", "/v1/simulations")
MAX_EXAMPLES = 8
STATEFUL_EXAMPLES = 12
REQUEST_TIMEOUT_S = 30


@pytest.fixture(scope="module")
def live() -> Iterator[tuple[ServeProcess, str]]:
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory(prefix="tireopt-live-") as d:
        server = ServeProcess(Path(d))
        server.env["TIREOPT_MAX_RUNNING_JOBS_PER_USER"] = "1000"
        server.start()
        try:
            yield server, server.create_keys("fuzzer")["fuzzer"]
        finally:
            server.kill()


def _config() -> SchemathesisConfig:
    positive = ["2xx", "3xx", "401", "403", "404", "409", "429"]
    return SchemathesisConfig.from_dict({
        "checks": {"positive_data_acceptance": {"expected-statuses": positive}},
        "operations": [{"include-path": list(POSITIVE_422), "checks": {
            "positive_data_acceptance": {"expected-statuses": [*positive, "413", "422"]}}}],
    })  # fmt: skip


@pytest.fixture(scope="module")
def live_schema(live):
    server, _key = live
    return schemathesis.openapi.from_url(f"{server.url}/openapi.json", config=_config())


def _all_checks() -> list:
    load_all_checks()
    return list(CHECKS.get_all())


def _fuzz(op, key: str, checks: list, calls: dict[str, int]) -> None:
    """``MAX_EXAMPLES`` generated requests of ``op``, each validated by ``checks``."""
    from hypothesis import given

    label = f"{op.method.upper()} {op.path}"

    @given(case=op.as_strategy())
    @settings(max_examples=MAX_EXAMPLES, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck))  # fmt: skip
    def run(case) -> None:
        calls[label] = calls.get(label, 0) + 1
        case.call_and_validate(headers={"Authorization": f"Bearer {key}"}, checks=checks,
                               timeout=REQUEST_TIMEOUT_S)  # fmt: skip

    run()


def test_every_operation_passes_every_check(live, live_schema):
    server, key = live
    checks = _all_checks()
    failures: list[str] = []
    calls: dict[str, int] = {}
    for result in live_schema.exclude(path="/v1/jobs/{job_id}/stream").get_all_operations():
        op = result.ok()
        try:
            _fuzz(op, key, checks, calls)
        except Exception as exc:  # collected: one report for all operations
            failures.append(f"{op.method.upper()} {op.path}: {str(exc)[:1500]}")
    assert server.running and httpx.get(f"{server.url}/healthz").status_code == 200
    assert not failures, "\n\n".join(failures)
    assert len(calls) >= 20 and min(calls.values()) >= 1, calls  # every operation was called


def test_stateful_flow_makes_real_tires_and_jobs(live, live_schema):
    server, key = live
    checks = _all_checks()
    made = {"tires": [], "jobs": []}
    rng = random.Random(7)
    tir = MF61_TIR.read_text()

    class Flow(live_schema.as_state_machine()):
        def get_call_kwargs(self, case):
            return {"headers": {"Authorization": f"Bearer {key}"}, "timeout": REQUEST_TIMEOUT_S}

        def before_call(self, case):
            op = (case.method.upper(), case.path)
            positive = case.meta is None or case.meta.generation.mode.is_positive
            if not positive:  # a negative case stays schema-violating
                return
            if op == ("POST", "/v1/tires") and rng.random() < 0.5:
                case.body = {"name": "flow", "tir": tir}
            elif op == ("POST", "/v1/jobs") and made["tires"] and rng.random() < 0.5:
                case.body = {
                    "base_tire": {"tire_id": rng.choice(made["tires"])},
                    "maneuvers": [{"name": "straight_running"}],
                    "targets": [{"omc": "sr_drift", "value": 0.1}],
                    "design_variables": [{"cv": "fy_offset_nom"}],
                    "optimizer": {"strategy": "ga", "settings": {"pop0": 4, "pop_min": 2,
                                                                 "max_generations": 2}},
                }  # fmt: skip

        def after_call(self, response, case):
            if response.status_code == 201 and case.method.upper() == "POST":
                kind = "tires" if case.path == "/v1/tires" else "jobs"
                made[kind].append(response.json()["id"])

        def validate_response(self, response, case, additional_checks=None, **kwargs):
            case.validate_response(response, checks=checks, transport_kwargs=kwargs)

    Flow.run(settings=settings(max_examples=STATEFUL_EXAMPLES, deadline=None,
                               derandomize=True, suppress_health_check=list(HealthCheck),
                               stateful_step_count=6))  # fmt: skip
    assert made["tires"] and made["jobs"], made
    assert server.running and httpx.get(f"{server.url}/healthz").status_code == 200
