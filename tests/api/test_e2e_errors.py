"""End-to-end: malformed job specs and tires against a real ``tireopt serve``.

Each bad request is the valid baseline spec with one defect. It must get a 4xx JSON body
whose text names the problem, and leave the database exactly as it was: the same jobs and
tires over the API and the same row counts in the SQLite file (read-only connection).

The server runs without the coordinator: validation is the API's job, and with no job
running the row counts cannot drift for any other reason.
"""

from __future__ import annotations

import copy
import json
import re

import pytest

from tests.api.server import ServeProcess
from tests.paths import MF52_TIR

TEN_MB = 10 * 1024 * 1024


@pytest.fixture(scope="module")
def server(make_server) -> ServeProcess:
    """API only (``--no-coordinator``), own SQLite file."""
    return make_server("errors", coordinator=False)


@pytest.fixture(scope="module")
def keys(server) -> dict[str, str]:
    """Only ``alice`` is needed here."""
    return server.create_keys("alice")


@pytest.fixture(scope="module")
def baseline(base_tire) -> dict:
    """A valid spec (explicit targets, the uploaded MF 5.2 tire as base)."""
    return {
        "name": "baseline",
        "base_tire": {"tire_id": base_tire["id"]},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
        "targets": [
            {"omc": "ay_max", "value": 9.5, "weight": 1.0},
            {"omc": "step_yaw_gain", "value": 0.46, "weight": 2.0},
        ],
        "design_variables": [
            {"cv": "ky_nom", "lb": 80000.0, "ub": 200000.0},
            {"cv": "mu_y_nom"},
            {"cv": "alpha_peak_norm"},
        ],
        "optimizer": {
            "strategy": "ga",
            "settings": {"pop0": 12, "pop_min": 8, "max_generations": 4},
        },
        "seed": 1,
    }


def _state(server: ServeProcess, client) -> dict:
    """What must not change: job and tire ids over the API, row counts in the file."""
    jobs = client.get("/v1/jobs", params={"limit": 500})
    tires = client.get("/v1/tires")
    assert jobs.status_code == tires.status_code == 200
    return {
        "jobs": sorted(j["id"] for j in jobs.json()),
        "tires": sorted(t["id"] for t in tires.json()),
        "rows": server.row_counts(),
    }


def _set(path: str, value):
    """A mutation setting ``spec[path]`` (dotted, list indices as numbers)."""

    def mutate(spec: dict) -> None:
        *head, last = path.split(".")
        node = spec
        for k in head:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[int(last) if isinstance(node, list) else last] = value

    return mutate


GHOST_TIRE = "00000000-0000-4000-8000-000000000000"

#: (id, mutation of the baseline, words the error body must contain).
BAD_SPECS = [
    ("unknown CV", _set("design_variables.0", {"cv": "ky_nomm"}), ["design_variables", "ky_nomm"]),
    (
        "unknown OMC in targets",
        _set("targets.1.omc", "step_yaw_gainz"),
        ["targets", "step_yaw_gainz"],
    ),
    (
        "lb > ub",
        _set("design_variables.0", {"cv": "ky_nom", "lb": 2e5, "ub": 1e5}),
        ["design_variables", "lb must be < ub"],
    ),
    (
        "lb == ub",
        _set("design_variables.1", {"cv": "mu_y_nom", "lb": 1.0, "ub": 1.0}),
        ["mu_y_nom", "lb must be < ub"],
    ),
    ("negative weight", _set("targets.0.weight", -1.0), ["targets", "weight"]),
    ("unknown tire id", _set("base_tire.tire_id", GHOST_TIRE), ["tire_id", GHOST_TIRE]),
    (
        "garbage .tir text",
        _set("base_tire", {"tir": "[MODEL]\nFITTYP = banana\nthis is not a tire\n"}),
        ["base_tire", "FITTYP", "banana"],
    ),
    ("unknown maneuver", _set("maneuvers.1", {"name": "moon_landing"}), ["moon_landing"]),
    (
        "pop_min > pop0",
        _set("optimizer.settings", {"pop0": 8, "pop_min": 12, "max_generations": 4}),
        ["pop_min", "pop0"],
    ),
    (
        "unknown optimizer setting",
        _set("optimizer.settings", {"pop0": 12, "popsize_typo": 3}),
        ["popsize_typo"],
    ),
    ("unknown strategy", _set("optimizer.strategy", "annealing"), ["strategy"]),
]


@pytest.mark.parametrize(
    ("mutate", "words"), [c[1:] for c in BAD_SPECS], ids=[c[0] for c in BAD_SPECS]
)
def test_bad_spec_is_4xx_naming_the_problem_and_writes_nothing(
    server, alice, baseline, mutate, words
):
    """One defect in an otherwise valid spec → 4xx JSON whose text names the field or the
    bad value; the jobs, tires and SQLite row counts are unchanged."""
    spec = copy.deepcopy(baseline)
    mutate(spec)
    before = _state(server, alice)
    r = alice.post("/v1/jobs", json=spec)
    assert 400 <= r.status_code < 500, (r.status_code, r.text)
    assert r.headers["content-type"].startswith("application/json"), r.headers
    text = json.dumps(r.json())
    for w in words:
        assert w in text, f"{w!r} not in {text}"
    assert _state(server, alice) == before


def test_garbage_tir_names_the_line(server, alice, baseline):
    """A base tire ``.tir`` that does not parse: 422 naming ``base_tire.tir`` and the line
    (``<string>:N:``) of the first bad line; nothing written."""
    spec = copy.deepcopy(baseline)
    spec["base_tire"] = {"tir": MF52_TIR.read_text().replace("FITTYP", "FITTYP = = =", 1)}
    before = _state(server, alice)
    r = alice.post("/v1/jobs", json=spec)
    assert r.status_code == 422, r.text
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "base_tire", "tir"], err
    line = next(i for i, t in enumerate(MF52_TIR.read_text().splitlines(), 1) if "FITTYP" in t)
    assert re.search(rf"(:|line ){line}\b", err["msg"]), (line, err["msg"])
    assert _state(server, alice) == before


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_target_value_is_422(server, alice, baseline, literal):
    """A target ``value`` of NaN/±Infinity sent as raw JSON text (Python's ``json`` dialect)
    → 422 naming ``targets.0.value``; nothing written."""
    raw = json.dumps(baseline).replace('"value": 9.5', f'"value": {literal}')
    assert literal in raw
    before = _state(server, alice)
    r = alice.post("/v1/jobs", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "targets", "0", "value"], err
    assert "finite" in err["msg"]
    assert _state(server, alice) == before


@pytest.mark.parametrize("chunked", [False, True], ids=["content-length", "chunked"])
def test_ten_megabyte_body_is_413(server, alice, baseline, chunked):
    """A 10 MB spec (a huge ``.tir`` text) → 413 JSON naming the size limit, whether the
    client declares ``Content-Length`` or streams the body chunked; nothing written."""
    spec = copy.deepcopy(baseline)
    spec["base_tire"] = {"tir": "$" * TEN_MB}
    body = json.dumps(spec).encode()
    before = _state(server, alice)
    chunks = (body[i : i + 65536] for i in range(0, len(body), 65536))
    content = chunks if chunked else body
    r = alice.post("/v1/jobs", content=content, headers={"content-type": "application/json"})
    assert r.status_code == 413, (r.status_code, r.text[:300])
    assert "larger than" in r.json()["detail"], r.text
    assert _state(server, alice) == before


def test_bad_tire_upload_is_422_and_writes_nothing(server, alice):
    """``POST /v1/tires`` with text that is not a ``.tir`` file → 422 naming the line; no
    tire stored."""
    before = _state(server, alice)
    r = alice.post("/v1/tires", json={"name": "junk", "tir": "hello\nworld\n"})
    assert r.status_code == 422, r.text
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "tir"] and ":1:" in err["msg"], err
    assert _state(server, alice) == before


def test_baseline_is_accepted(server, alice, baseline):
    """Control: the unmodified baseline is accepted (201, QUEUED), so each rejection above
    is due to its one defect; exactly one job with its first event is written."""
    before = _state(server, alice)
    r = alice.post("/v1/jobs", json=baseline)
    assert r.status_code == 201, r.text
    job = r.json()
    assert job["status"] == "QUEUED"
    after = _state(server, alice)
    assert after["jobs"] == sorted([*before["jobs"], job["id"]])
    assert after["rows"]["jobs"] == before["rows"]["jobs"] + 1
    assert after["rows"]["job_events"] == before["rows"]["job_events"] + 1
