"""``POST /v1/simulations`` is bounded (issue 21): by cost, by wall time, per user at once.

A live ``tireopt serve`` with a 1.5 s wall-clock limit and one simulation per user at a time:
a simulation that takes longer is stopped and answered 504 (its process is killed and
replaced: the next request works); a second simulation of the same user while one runs is
429; another user is not affected; a request over the step cap is 422 before anything runs.
"""

from __future__ import annotations

import threading
import time

import pytest

from tests.api.server import ServeProcess
from tests.paths import MF61_TIR

#: A long run within the caps: four maneuvers at small steps on four tires (865k steps).
SLOW = {"maneuvers": [
    {"name": "ramp_steer", "settings": {"dt_s": 0.001}},
    {"name": "frequency_response", "settings": {"dt_s": 0.0005, "sweep_s": 45}},
    {"name": "single_sine", "settings": {"dt_s": 0.0005}},
    {"name": "step_steer", "settings": {"dt_s": 0.0005}},
]}  # fmt: skip
#: SLOW and a weave: 1.005M steps, over the server's cap of 900k below.
COSTLY = {"maneuvers": [*SLOW["maneuvers"], {"name": "weave", "settings": {"dt_s": 0.0005}}]}
QUICK = {"maneuvers": [{"name": "straight_running"}]}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv = ServeProcess(tmp_path_factory.mktemp("simlimits"))
    srv.env["TIREOPT_SIMULATION_TIMEOUT_S"] = "1.5"
    srv.env["TIREOPT_MAX_CONCURRENT_SIMULATIONS_PER_USER"] = "1"
    srv.env["TIREOPT_SIMULATION_WORKERS"] = "2"
    srv.env["TIREOPT_MAX_SIMULATION_STEPS"] = "900000"
    srv.start()
    yield srv
    srv.kill()


def _tires(n: int) -> list[dict]:
    return [{"tir": MF61_TIR.read_text()}] * n


def test_wall_time_concurrency_and_cost_limits(server):
    keys = server.create_keys("alice", "bob")
    with server.client(keys["alice"]) as alice, server.client(keys["bob"]) as bob:
        warm = alice.post("/v1/simulations", json={"tires": _tires(1), **QUICK})
        assert warm.status_code == 200, warm.text  # the pool's processes started
        t0 = time.monotonic()
        slow = alice.post("/v1/simulations", json={"tires": _tires(4), **SLOW})
        assert slow.status_code == 504, slow.text
        assert "did not finish within 1.5 s" in slow.json()["detail"]
        assert time.monotonic() - t0 < 10
        again = alice.post("/v1/simulations", json={"tires": _tires(1), **QUICK})
        assert again.status_code == 200, again.text  # the killed process was replaced

        results: dict[str, int] = {}

        def long_one() -> None:
            r = alice.post("/v1/simulations", json={"tires": _tires(4), **SLOW})
            results["first"] = r.status_code

        th = threading.Thread(target=long_one)
        th.start()
        time.sleep(0.5)  # the first one runs
        second = alice.post("/v1/simulations", json={"tires": _tires(1), **QUICK})
        other = bob.post("/v1/simulations", json={"tires": _tires(1), **QUICK})
        th.join(timeout=30)
        assert second.status_code == 429 and "limit 1" in second.json()["detail"], second.text
        assert other.status_code == 200, other.text  # another user is not affected
        assert results["first"] == 504

        costly = alice.post("/v1/simulations", json={"tires": _tires(4), **COSTLY})
        assert costly.status_code == 422 and "integration steps" in costly.text, costly.text
    assert server.running
