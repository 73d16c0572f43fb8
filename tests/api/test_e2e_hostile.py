"""Hostile and broken input against a live ``tireopt serve`` with its coordinator (issue 21).

A corpus of requests a careless or adversarial client sends — every numeric field of the
vehicle, of every maneuver's settings and of every strategy's settings set to 0, -1, 1e308,
NaN, Infinity (raw JSON tokens) or a number as a string; every ``.tir`` key the model divides
by at 0, negative and 1e999; the issue's poisoned specs — must never get a 5xx, must leave the
server up, and must not hold up another user's job. Jobs the corpus gets accepted are
cancelled at once (they are valid specs: running them is not the point). Every 4xx has a JSON
body naming what is wrong.
"""

from __future__ import annotations

import json
import re
import time

import httpx
import pytest

from ga.factory import STRATEGIES, strategy_class
from sim.maneuvers.catalogue import MANEUVERS
from sim.tire.tir_io import ORDERED_KEYS, POSITIVE_KEYS
from sim.vehicle.parameters import VehicleParameters
from tests.api.server import ServeProcess, small_spec, submit, wait_for_job
from tests.paths import MF61_TIR

#: The hostile values: raw JSON text of each.
HOSTILE = ("0", "-1", "1e308", "NaN", "Infinity", '"12"')

#: The issue's poisoned specs (each was accepted with 201 and then stopped the coordinator).
POISONED = {
    "mass 1e308": {"vehicle": {"mass": 1e308}},
    "mass Infinity": {"vehicle": {"mass": "__Infinity__"}},
    "camber NaN": {"vehicle": {"static_camber_front_deg": "__NaN__"}},
    "ay_fit_hi Infinity": {"maneuvers": [{"name": "ramp_steer",
                                          "settings": {"ay_fit_hi": "__Infinity__"}}]},
    "ramp 1e-9 deg/s": {"maneuvers": [{"name": "ramp_steer", "settings": {
        "rate_deg_s": 1e-9, "delta_h_max_deg": 720}}]},
}  # fmt: skip


def _raw(doc: dict) -> str:
    """JSON text of ``doc`` with its placeholders as raw JSON: ``"__NaN__"`` and
    ``"__Infinity__"`` become the tokens, ``"__RAW<json>__"`` the JSON text ``<json>``."""
    text = re.sub(r'"__(NaN|Infinity)__"', r"\1", json.dumps(doc))
    return re.sub(r'"__RAW(.*?)__"', lambda m: m.group(1).replace('\\"', '"'), text)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv = ServeProcess(tmp_path_factory.mktemp("hostile"))
    srv.env["TIREOPT_MAX_RUNNING_JOBS_PER_USER"] = "100000"
    srv.start()
    yield srv
    srv.kill()


@pytest.fixture(scope="module")
def clients(server):
    keys = server.create_keys("mallory", "bob")
    with server.client(keys["mallory"]) as m, server.client(keys["bob"]) as b:
        yield m, b


def _cheap_job(tire_id: str) -> dict:
    """A tiny job: straight running, 4 designs, one generation (the corpus's base)."""
    return {
        "base_tire": {"tire_id": tire_id}, "maneuvers": [{"name": "straight_running"}],
        "targets": [{"omc": "sr_drift", "value": 0.1}],
        "design_variables": [{"cv": "fy_offset_nom"}],
        "optimizer": {"strategy": "ga", "settings": {"pop0": 4, "pop_min": 2,
                                                     "max_generations": 1}},
    }  # fmt: skip


class Tally:
    """Every response of the corpus: no 5xx, every 4xx a JSON body with ``detail``."""

    def __init__(self) -> None:
        self.codes: dict[int, int] = {}
        self.bad: list[str] = []

    def check(self, what: str, r: httpx.Response) -> httpx.Response:
        self.codes[r.status_code] = self.codes.get(r.status_code, 0) + 1
        if r.status_code >= 500:
            self.bad.append(f"{what}: {r.status_code} {r.text[:200]}")
        elif r.status_code >= 400:
            try:
                assert r.json()["detail"], what
            except (ValueError, KeyError, AssertionError):
                self.bad.append(f"{what}: {r.status_code} without a JSON detail: {r.text[:200]}")
        return r


def _post_raw(client: httpx.Client, path: str, body: str) -> httpx.Response:
    return client.post(path, content=body, headers={"Content-Type": "application/json"})


def test_the_hostile_corpus_gets_no_5xx_and_a_bystander_completes(server, clients):
    mallory, bob = clients
    tally = Tally()
    tire = tally.check(
        "upload", mallory.post("/v1/tires", json={"name": "mf61", "tir": MF61_TIR.read_text()})
    )
    tire_id = tire.json()["id"]
    bob_tire = bob.post("/v1/tires", json={"name": "mf61", "tir": MF61_TIR.read_text()}).json()
    t0 = time.monotonic()
    before = wait_for_job(bob, submit(bob, small_spec(bob_tire["id"], generations=2)), 300)
    baseline = time.monotonic() - t0
    assert before["status"] == "COMPLETED", before

    base = _cheap_job(tire_id)
    accepted: list[str] = []

    def job_variant(what: str, doc: dict) -> None:
        r = tally.check(what, _post_raw(mallory, "/v1/jobs", _raw(doc)))
        if r.status_code == 201:
            accepted.append(r.json()["id"])
            tally.check(f"{what} cancel", mallory.post(f"/v1/jobs/{r.json()['id']}/cancel"))
        elif r.status_code == 422:
            loc = r.json()["detail"][0]["loc"]
            assert loc[:1] == ["body"] and len(loc) > 1, (what, loc)  # names the field

    # 1. the vehicle's fields
    for field in VehicleParameters.model_fields:
        for v in HOSTILE:
            job_variant(f"vehicle.{field}={v}", {**base, "vehicle": {field: f"__RAW{v}__"}})
    # 2. every maneuver's settings (the maneuver added to the base job)
    for name, cls in MANEUVERS.items():
        for field in cls.model_fields:
            for v in HOSTILE:
                ref = {"name": name, "settings": {field: f"__RAW{v}__"}}
                maneuvers = [ref] if name == "straight_running" else [*base["maneuvers"], ref]
                job_variant(f"{name}.{field}={v}", {**base, "maneuvers": maneuvers})
    # 3. every strategy's settings
    for strategy in STRATEGIES:
        for field in strategy_class(strategy).settings_type.model_fields:
            for v in HOSTILE:
                doc = {
                    **base,
                    "optimizer": {"strategy": strategy, "settings": {field: f"__RAW{v}__"}},
                }
                job_variant(f"{strategy}.{field}={v}", doc)
    # 4. targets, bounds, seed
    for path, make in {
        "targets[0].value": lambda v: {"targets": [{"omc": "sr_drift", "value": v}]},
        "targets[0].weight": lambda v: {"targets": [{"omc": "sr_drift", "value": 0.1,
                                                      "weight": v}]},
        "targets[0].range": lambda v: {"targets": [{"omc": "sr_drift", "value": 0.1,
                                                     "range": v}]},
        "design_variables[0].lb": lambda v: {"design_variables": [{"cv": "fy_offset_nom",
                                                                   "lb": v}]},
        "design_variables[0].ub": lambda v: {"design_variables": [{"cv": "fy_offset_nom",
                                                                   "ub": v}]},
        "seed": lambda v: {"seed": v},
    }.items():  # fmt: skip
        for v in HOSTILE:
            job_variant(f"{path}={v}", {**base, **make(f"__RAW{v}__")})
    # 5. the poisoned specs: each refused (422) now
    for what, change in POISONED.items():
        doc = {**base, **change}
        if "maneuvers" in change:
            doc["targets"] = [{"omc": "ay_max", "value": 9.0}]
        r = tally.check(what, _post_raw(mallory, "/v1/jobs", _raw(doc)))
        assert r.status_code == 422, (what, r.status_code, r.text)
    # 6. .tir keys the model needs, at 0, negative and 1e999; FITTYP 1e400
    text = MF61_TIR.read_text()
    keys = [*POSITIVE_KEYS, *(hi for _lo, hi in ORDERED_KEYS), "FITTYP"]
    for key in keys:
        for v in ("0", "-0.3", "1e999", "1e400"):
            changed = re.sub(rf"(?m)^({key}\s*=\s*)\S+", lambda m, v=v: m.group(1) + v, text)
            if changed == text:
                continue
            r = tally.check(
                f"tir {key}={v}", mallory.post("/v1/tires", json={"name": "bad", "tir": changed})
            )
            if r.status_code == 201:  # accepted: what the model needs of it must not 500
                tid = r.json()["id"]
                tally.check(f"tir {key}={v} cvs", mallory.get(f"/v1/tires/{tid}/cvs"))
                tally.check(f"tir {key}={v} curves", mallory.get(f"/v1/tires/{tid}/curves"))
            else:
                assert r.status_code == 422 and key in r.text, (key, v, r.text)
    # 7. simulations: the vehicle's fields, and the unbounded ramps of the issue
    for field in VehicleParameters.model_fields:
        for v in ("0", "-1", "1e308", "NaN", "Infinity"):
            doc = {"tires": [{"tire_id": tire_id}], "vehicle": {field: f"__RAW{v}__"},
                   "maneuvers": [{"name": "straight_running"}]}  # fmt: skip
            tally.check(
                f"simulation vehicle.{field}={v}", _post_raw(mallory, "/v1/simulations", _raw(doc))
            )
    for settings in ({"rate_deg_s": 0.005, "dt_s": 0.001}, {"rate_deg_s": 1e-9}):
        r = tally.check(f"simulation ramp {settings}", mallory.post("/v1/simulations", json={
            "tires": [{"tire_id": tire_id}] * 4,
            "maneuvers": [{"name": "ramp_steer", "settings": settings}]}))  # fmt: skip
        assert r.status_code == 422, r.text
    # 8. deeply nested JSON, a huge number
    tally.check("nested", _post_raw(mallory, "/v1/jobs", "[" * 50_000 + "]" * 50_000))
    tally.check("pop0 1e308", mallory.post("/v1/jobs", json={
        **base, "optimizer": {"strategy": "ga", "settings": {"pop0": 1e308}}}))  # fmt: skip

    assert not tally.bad, "\n".join(tally.bad[:20])
    assert server.running and httpx.get(f"{server.url}/healthz", timeout=10).status_code == 200
    # the bystander: bob's job after the corpus completes in about its normal time
    t0 = time.monotonic()
    after = wait_for_job(bob, submit(bob, small_spec(bob_tire["id"], generations=2)), 300)
    assert after["status"] == "COMPLETED", after
    assert time.monotonic() - t0 < 3 * baseline + 15, (baseline, time.monotonic() - t0)
    assert sum(tally.codes.values()) > 1000 and 201 in tally.codes and 422 in tally.codes
    print("corpus:", dict(sorted(tally.codes.items())), "accepted jobs:", len(accepted))
