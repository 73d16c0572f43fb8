"""End-to-end: jobs through a real ``tireopt serve`` (API + coordinator + 2 local workers).

Everything goes over HTTP as a client would use it: upload a tire, submit, poll, stream,
read the result and the ``.tir`` file. The crash test SIGKILLs a server mid-job and restarts
it on the same SQLite file.
"""

from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np
import pytest

from sim.tire.cv_translate import mf_to_cv
from sim.tire.tir_io import parse_tir
from tests.api.server import (
    events,
    generations,
    individuals,
    read_sse,
    small_spec,
    submit,
    wait_for_job,
)
from tests.paths import MF52_TIR

CVS = ["ky_nom", "mu_y_nom", "alpha_peak_norm"]
GENERATIONS_CRASH = 6


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


@pytest.fixture(scope="module")
def small_job(alice, base_tire) -> dict:
    """Alice's small job (4 generations), run to its end: ``{id, job, result}``."""
    job_id = submit(alice, small_spec(base_tire["id"], generations=4))
    job = wait_for_job(alice, job_id)
    r = alice.get(f"/v1/jobs/{job_id}/result")
    return {"id": job_id, "job": job, "result": r.json() if r.status_code == 200 else None}


def _check_log(evs: list[dict], inds: list[dict]) -> None:
    """A complete event log ``[{id, event, data}]`` of a COMPLETED job against its
    individuals: ids 1..N, one ``individual`` event with the stored error per individual,
    last event ``status`` COMPLETED."""
    ids = [e["id"] for e in evs]
    assert ids == list(range(1, len(evs) + 1)), f"event ids not 1..N: {ids}"
    assert evs[0]["event"] == "status" and evs[0]["data"]["status"] == "QUEUED"
    assert evs[-1]["event"] == "status" and evs[-1]["data"]["status"] == "COMPLETED", evs[-1]
    statuses = [e["data"]["status"] for e in evs if e["event"] == "status"]
    assert statuses == ["QUEUED", "RUNNING", "COMPLETED"], statuses
    ind_ev = [e["data"] for e in evs if e["event"] == "individual"]
    keys = Counter((d["generation"], d["index"]) for d in ind_ev)
    assert [k for k, n in keys.items() if n > 1] == [], "individual announced more than once"
    assert all(d["error"] is not None for d in ind_ev), "individual event without an error"
    stored = {(r["generation"], r["index"]): r for r in inds}
    assert set(keys) == set(stored), "individual events and stored individuals differ"
    for d in ind_ev:
        row = stored[(d["generation"], d["index"])]
        assert d["error"] == row["error"], (d, row)
        assert d["id"] == row["id"] and d["status"] == row["status"]
    gens = [e["data"]["generation"] for e in evs if e["event"] == "generation"]
    assert gens == sorted({r["generation"] for r in inds}), gens


# --------------------------------------------------------------------------- 1. small job
def test_small_job_completes_with_a_consistent_result(alice, small_job, base_tire):
    """A 3-CV ramp + step steer job on an uploaded MF 5.2 tire with MF 6.1 targets runs to
    COMPLETED, and its result agrees with everything else the API reports: ``result.tir``
    parses, keeps the base tire's FITTYP and its CVs are the result's ``cvs`` (1e-6 rel);
    ``generations`` and ``evaluations`` match the generations endpoint; ``best_error`` is the
    minimum error over all (paged) individuals, the best individual's error and cvs, and
    the sum of the OMC table's error terms (1e-9 rel)."""
    job_id = small_job["id"]
    assert small_job["job"]["status"] == "COMPLETED", small_job["job"]
    result = small_job["result"]
    assert result is not None and result["status"] == "COMPLETED"
    assert base_tire["mf_version"] == "5.2"

    # the .tir file
    r = alice.get(f"/v1/jobs/{job_id}/result.tir")
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("text/plain")
    tir = parse_tir(r.text)
    base = parse_tir(MF52_TIR.read_text())
    assert tir.fittyp == base.fittyp == 6 and tir.version == "5.2"
    assert list(result["cvs"]) == CVS
    got = np.asarray(mf_to_cv(tir.to_batch(), CVS))[0]
    for name, v in zip(CVS, got, strict=True):
        assert _rel(float(v), result["cvs"][name]) < 1e-6, (name, v, result["cvs"][name])
    for k, v in result["mf_parameters"].items():  # every changed parameter is in the file
        assert _rel(tir.params[k], v) < 1e-9, (k, tir.params[k], v)
    assert result["mf_parameters"], "the best tire changed no MF parameter"

    # generations and evaluations
    gens = generations(alice, job_id)
    assert [g["number"] for g in gens] == list(range(len(gens)))
    assert all(g["status"] == "EVALUATED" for g in gens)
    assert result["generations"] == len(gens) == small_job["job"]["generations"] == 4
    inds = individuals(alice, job_id, page=5)
    assert result["evaluations"] == sum(g["size"] for g in gens) == len(inds)
    assert small_job["job"]["evaluations"] == result["evaluations"]

    # best error: minimum over individuals, best individual, OMC table
    errors = [i["error"] for i in inds]
    assert all(e is not None and math.isfinite(e) for e in errors)
    assert result["best_error"] == min(errors)
    bi = result["best_individual"]
    best = next(i for i in inds if (i["generation"], i["index"]) == (bi["generation"], bi["index"]))
    assert best["error"] == result["best_error"] and best["cvs"] == result["cvs"]
    terms = [row["error"] for row in result["omc_table"]]
    assert terms and all(t is not None for t in terms)
    assert _rel(sum(terms), result["best_error"]) < 1e-9, (sum(terms), result["best_error"])
    assert [row["omc"] for row in result["omc_table"]] == small_job["job"]["omc"]
    assert min(g["best_error"] for g in gens) == result["best_error"]


# --------------------------------------------------------------------------- 2. SSE
def test_sse_of_a_finished_job_and_resume(alice, small_job):
    """The stream of a finished job replays the whole log and ends: ids 1..N without gaps,
    every individual exactly once with its stored error, last event COMPLETED; it equals
    the polled ``/events`` log. ``Last-Event-ID: k`` (and ``?after=k``) gives exactly
    events k+1..N; resuming after the last event gives nothing and ends."""
    job_id = small_job["id"]
    evs = read_sse(alice, job_id, timeout_s=30)
    _check_log(evs, individuals(alice, job_id))
    polled = events(alice, job_id)
    assert [(e["seq"], e["kind"], e["payload"]) for e in polled] == [
        (e["id"], e["event"], e["data"]) for e in evs
    ]
    n = len(evs)
    k = n // 2
    assert read_sse(alice, job_id, last_event_id=k, timeout_s=30) == evs[k:]
    assert read_sse(alice, job_id, params={"after": k}, timeout_s=30) == evs[k:]
    assert read_sse(alice, job_id, last_event_id=n, timeout_s=30) == []


def test_sse_of_a_running_job(alice, base_tire):
    """A stream opened while the job runs delivers events live and ends when the job ends,
    with the same guarantees as a replay (ids 1..N, each individual once with its stored
    error, last event COMPLETED); resuming from the middle gives exactly the rest."""
    job_id = submit(alice, small_spec(base_tire["id"], generations=6, seed=3, name="live"))
    seen_status: list[str] = []

    def first(ev: dict) -> None:
        if not seen_status:
            seen_status.append(alice.get(f"/v1/jobs/{job_id}").json()["status"])

    evs = read_sse(alice, job_id, on_event=first, timeout_s=120)
    assert seen_status and seen_status[0] in ("QUEUED", "RUNNING"), (
        f"the job was {seen_status} when the first event arrived: not a live stream"
    )
    assert alice.get(f"/v1/jobs/{job_id}").json()["status"] == "COMPLETED"
    _check_log(evs, individuals(alice, job_id))
    k = len(evs) // 3
    assert read_sse(alice, job_id, last_event_id=k, timeout_s=30) == evs[k:]


# --------------------------------------------------------------------------- 4. isolation
def test_users_cannot_see_each_others_jobs_and_tires(alice, bob, small_job, base_tire):
    """Bob gets 404 — the same answer as for an id that does not exist — for Alice's job
    (read, result, result.tir, generations, individuals, events, cancel) and tire (read,
    cvs); using her tire in a spec is a 4xx naming ``tire_id``; his lists show none of
    hers. A running job of Alice survives Bob's cancel and is still hers to cancel."""
    job_id, tire_id = small_job["id"], base_tire["id"]
    ghost = "00000000-0000-4000-8000-000000000000"
    for path in (
        "",
        "/result",
        "/result.tir",
        "/generations",
        "/generations/0/individuals",
        "/events",
    ):
        assert alice.get(f"/v1/jobs/{job_id}{path}").status_code == 200, path
        r = bob.get(f"/v1/jobs/{job_id}{path}")
        assert r.status_code == 404, (path, r.status_code, r.text)
        assert r.json()["detail"] == f"job '{job_id}' not found", r.text
        assert bob.get(f"/v1/jobs/{ghost}{path}").status_code == 404
    for path in ("", "/cvs"):
        assert alice.get(f"/v1/tires/{tire_id}{path}").status_code == 200, path
        r = bob.get(f"/v1/tires/{tire_id}{path}")
        assert r.status_code == 404, (path, r.status_code, r.text)
        assert r.json()["detail"] == f"tire '{tire_id}' not found"

    assert job_id in [j["id"] for j in alice.get("/v1/jobs").json()]
    assert job_id not in [j["id"] for j in bob.get("/v1/jobs").json()]
    assert tire_id not in [t["id"] for t in bob.get("/v1/tires").json()]

    n_bob_jobs = len(bob.get("/v1/jobs").json())
    spec = small_spec(tire_id)
    r = bob.post("/v1/jobs", json=spec)
    assert 400 <= r.status_code < 500 and "tire_id" in r.text and tire_id in r.text, r.text
    spec2 = small_spec(tire_id)
    spec2["base_tire"] = spec2["targets_from_tire"]["tire"]
    spec2["targets_from_tire"]["tire"] = {"tire_id": tire_id}
    r = bob.post("/v1/jobs", json=spec2)
    assert 400 <= r.status_code < 500 and "tire_id" in r.text and tire_id in r.text, r.text
    assert len(bob.get("/v1/jobs").json()) == n_bob_jobs

    live = submit(alice, small_spec(tire_id, generations=30, name="to cancel"))
    r = bob.post(f"/v1/jobs/{live}/cancel")
    assert r.status_code == 404, r.text
    assert alice.get(f"/v1/jobs/{live}").json()["status"] in ("QUEUED", "RUNNING")
    r = alice.post(f"/v1/jobs/{live}/cancel")
    assert r.status_code == 200 and r.json()["status"] in ("CANCELLING", "CANCELLED"), r.text
    assert wait_for_job(alice, live, timeout_s=30)["status"] == "CANCELLED"


def test_stream_of_another_users_job_is_404(alice, bob, small_job):
    """The SSE endpoint answers Bob's request for Alice's job with a JSON 404 before any
    stream starts (not a 200 stream that breaks), like an unknown job id."""
    job_id = small_job["id"]
    for c, want in ((bob, 404), (alice, 200)):
        with c.stream("GET", f"/v1/jobs/{job_id}/stream", params={"after": 10**6}) as r:
            assert r.status_code == want, (want, r.status_code, r.headers)
            body = r.read()
        if want == 404:
            assert r.headers["content-type"].startswith("application/json")
            assert "not found" in body.decode()


def test_missing_or_bad_key_is_401(anon, server, small_job, base_tire):
    """Without a key, with an unknown key, a malformed key or a non-Bearer scheme every
    /v1 endpoint is 401 with ``WWW-Authenticate: Bearer`` (health endpoints stay open)."""
    job_id, tire_id = small_job["id"], base_tire["id"]
    requests = [
        ("GET", "/v1/jobs"),
        ("GET", f"/v1/jobs/{job_id}"),
        ("GET", f"/v1/jobs/{job_id}/result"),
        ("GET", f"/v1/jobs/{job_id}/events"),
        ("GET", f"/v1/jobs/{job_id}/stream"),
        ("POST", f"/v1/jobs/{job_id}/cancel"),
        ("GET", "/v1/tires"),
        ("GET", f"/v1/tires/{tire_id}"),
        ("POST", "/v1/jobs"),
    ]
    bad_headers = [
        {},
        {"Authorization": "Bearer to_000000000000_" + "x" * 43},
        {"Authorization": "Bearer nonsense"},
        {"Authorization": "Basic YWxpY2U6c2VjcmV0"},
    ]
    for headers in bad_headers:
        for method, path in requests:
            body = {} if method == "POST" else None
            r = anon.request(method, path, headers=headers, json=body)
            assert r.status_code == 401, (headers, method, path, r.status_code, r.text)
            assert r.headers.get("www-authenticate", "").lower().startswith("bearer")
            assert "key" in r.json()["detail"]
    assert anon.get("/healthz").status_code == 200
    assert anon.get("/readyz").status_code == 200


# --------------------------------------------------------------------------- 5. report
def test_report_of_a_finished_job(alice, bob, small_job):
    """``GET /v1/jobs/{id}/report`` is one self-contained HTML page with every section, the
    result's numbers in it, and ``/report.json`` the same data as strict JSON: best Err equal
    to the result's, one maneuver error per job maneuver whose weighted sum is the best Err
    (weights 1: each group's error is its mean term, times its size), the NRMS of both
    maneuvers' curves, the target tire as the reference. Another user gets 404."""
    from analysis.report.html import REPORT_SECTIONS
    from sim.omc import get_omc
    from tests.report_parser import parse

    job_id, result = small_job["id"], small_job["result"]
    r = alice.get(f"/v1/jobs/{job_id}/report")
    assert r.status_code == 200, r.text[:300]
    assert r.headers["content-type"].startswith("text/html")
    doc = parse(r.text)
    assert [sid for sid in doc.sections if sid in REPORT_SECTIONS] == list(REPORT_SECTIONS)
    assert doc.imgs and all(src.startswith("data:image/png;base64,") for src in doc.imgs)
    assert not any(v.startswith(("http://", "https://")) for _, v in doc.attrs)
    omc_rows = {row[0] for row in doc.tables.get("omc", [])}
    assert {row["omc"] for row in result["omc_table"]} <= omc_rows
    data = alice.get(f"/v1/jobs/{job_id}/report.json").json()
    assert data["best_error"] == result["best_error"]
    errs = data["maneuver_errors"]
    assert set(errs) == {"ramp_steer", "step_steer"}
    n = {g: sum(get_omc(t["omc"]).maneuver == g for t in result["omc_table"]) for g in errs}
    assert math.isclose(sum(errs[g] * n[g] for g in errs), result["best_error"], rel_tol=1e-9)
    keys = set(data["signal_nrms"])
    assert {"ramp_steer.beta(ay)", "step_steer.yaw_rate(t)"} <= keys
    assert all(k.split(".")[0] in errs for k in keys)
    assert any("target tire" in note for note in data["notes"])
    assert bob.get(f"/v1/jobs/{job_id}/report").status_code == 404
    assert bob.get(f"/v1/jobs/{job_id}/report.json").status_code == 404


def test_report_of_an_unfinished_job_is_409(alice, base_tire):
    """A job that has not finished has no report yet: 409 with a JSON message."""
    job_id = submit(alice, small_spec(base_tire["id"], generations=50, name="report 409"))
    try:
        r = alice.get(f"/v1/jobs/{job_id}/report")
        assert r.status_code == 409, r.text[:200]
        assert "no result yet" in r.json()["detail"]
    finally:
        alice.post(f"/v1/jobs/{job_id}/cancel")
        wait_for_job(alice, job_id)


# --------------------------------------------------------------------------- 6. study
def test_sensitivity_study_over_http(alice, base_tire):
    """A sensitivity study submitted as a job runs to COMPLETED; ``/result`` carries the kind
    and the Sobol indices of every OMC and CV; the
    report endpoint answers 409 (a study has no best tire)."""
    spec = {
        "kind": "sensitivity", "name": "e2e study", "base_tire": {"tire_id": base_tire["id"]},
        "maneuvers": [{"name": "ramp_steer", "settings": {"rate_deg_s": 8,
                                                          "delta_h_max_deg": 120}}],
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}],
        "study": {"n": 8, "omc": ["ay_max", "beta_delta_4"], "n_bootstrap": 20},
    }  # fmt: skip
    job_id = submit(alice, spec)
    job = wait_for_job(alice, job_id)
    assert job["status"] == "COMPLETED", job
    r = alice.get(f"/v1/jobs/{job_id}/result").json()
    assert r["kind"] == "sensitivity" and r["evaluations"] == 8 * 4
    omc = r["analysis"]["omc"]
    assert set(omc) == {"ay_max", "beta_delta_4"}
    for o in omc.values():
        assert set(o["ST"]) == {"ky_nom", "mu_y_nom"}
    assert alice.get(f"/v1/jobs/{job_id}/report").status_code == 409


# --------------------------------------------------------------------------- 7. surrogate
def test_surrogate_assisted_job_over_http(alice):
    """``optimizer.surrogate`` over HTTP: a bad setting is a 422 naming it and stores nothing;
    a good job completes, ``/individuals`` shows which rows the model stood in for, ``/result``
    reports the split, the counts and both errors, and ``result.tir`` is a simulated design."""
    from tests.services.surrogate_case import SPEC

    spec = {**SPEC, "name": "e2e surrogate"}
    before = len(alice.get("/v1/jobs").json())
    bad = {**spec, "optimizer": {**spec["optimizer"], "surrogate": {"doe_size": 4}}}
    r = alice.post("/v1/jobs", json=bad)
    assert r.status_code == 422, r.text[:300]
    assert ["body", "optimizer", "surrogate", "doe_size"] in [e["loc"] for e in r.json()["detail"]]
    assert len(alice.get("/v1/jobs").json()) == before
    job_id = submit(alice, spec)
    job = wait_for_job(alice, job_id)
    assert job["status"] == "COMPLETED", job
    result = alice.get(f"/v1/jobs/{job_id}/result").json()
    sur = result["surrogate"]
    rows = individuals(alice, job_id)
    modeled = [r for r in rows if r["status"] == "MODELED"]
    simulated = [r for r in rows if r["error"] is not None]
    assert modeled and all(r["error"] is None and r["meta_error"] is not None for r in modeled)
    assert all(r["scope"] == "partial" for r in modeled)
    assert sur["real_evaluations"] == len(simulated)
    assert sur["modeled"] == len(modeled)
    best = min(simulated, key=lambda r: r["error"])
    assert result["best_error"] == best["error"] == sur["actual_error"]
    # simulated in full: in one run (the DoE, scope None) or completed by the check
    assert best["status"] == "DONE" and best["scope"] in (None, "check", "fallback")
    assert all(v is not None for v in best["omc"])
    assert math.isfinite(sur["metamodel_error"])
    tir = alice.get(f"/v1/jobs/{job_id}/result.tir")
    assert tir.status_code == 200
    cvs = mf_to_cv(parse_tir(tir.text).to_batch(), list(result["cvs"]))[0]
    width = np.array([d["ub"] - d["lb"] for d in spec["design_variables"]])
    np.testing.assert_allclose(cvs, list(best["cvs"].values()), atol=1e-6 * width.max())


# --------------------------------------------------------------------------- 3. crash
def test_sigkill_mid_job_resumes_to_the_uninterrupted_result(server, keys, base_tire):
    """SIGKILL of ``tireopt serve`` while a seeded job runs (≥ 1 generation evaluated), then
    a restart on the same database: the job completes with exactly the result of an
    uninterrupted run of the same spec and seed (best error, cvs, best individual,
    generations; indeed every individual's cvs and error), no (generation, index) has more
    than one row, and the event log stays gapless with each individual announced once.

    Kills and restarts the module's server, so it is the module's last test."""
    spec = small_spec(base_tire["id"], generations=GENERATIONS_CRASH, seed=11, name="crash")
    with server.client(keys["alice"]) as c:
        ref_id = submit(c, spec)  # the uninterrupted run
        ref = wait_for_job(c, ref_id)
        assert ref["status"] == "COMPLETED", ref
        job_id = submit(c, spec)
        deadline = time.monotonic() + 120
        while True:  # until >= 1 generation is EVALUATED, the job still running
            gens = generations(c, job_id)
            if any(g["status"] == "EVALUATED" for g in gens):
                break
            status = c.get(f"/v1/jobs/{job_id}").json()["status"]
            assert status in ("QUEUED", "RUNNING"), f"job ended before the crash: {status}"
            assert time.monotonic() < deadline, "no generation evaluated within 120 s"
            time.sleep(0.05)
    server.kill()
    (status,) = server.query("SELECT status FROM jobs WHERE id = ?", (job_id,))[0]
    evaluated = server.query(
        "SELECT count(*) FROM generations WHERE job_id = ? AND status = 'EVALUATED'", (job_id,)
    )[0][0]
    at_crash = dict(
        server.query(
            "SELECT status, count(*) FROM individuals WHERE job_id = ? GROUP BY status", (job_id,)
        )
    )
    assert status == "RUNNING" and 1 <= evaluated < GENERATIONS_CRASH, (status, evaluated)
    print(f"at the crash: {evaluated} generations evaluated, individuals {at_crash}")

    server.restart()
    with server.client(keys["alice"]) as c:
        resumed = wait_for_job(c, job_id)
        assert resumed["status"] == "COMPLETED", resumed
        res = c.get(f"/v1/jobs/{job_id}/result").json()
        ref_res = c.get(f"/v1/jobs/{ref_id}/result").json()
        inds, ref_inds = individuals(c, job_id), individuals(c, ref_id)
        log = [
            {"id": e["seq"], "event": e["kind"], "data": e["payload"]} for e in events(c, job_id)
        ]

    assert res["best_error"] == ref_res["best_error"]
    assert res["cvs"] == ref_res["cvs"]
    assert res["best_individual"] == ref_res["best_individual"]
    assert res["generations"] == ref_res["generations"] == GENERATIONS_CRASH
    assert res["evaluations"] == ref_res["evaluations"] == len(inds)
    assert res["omc_table"] == ref_res["omc_table"]

    pairs = Counter((i["generation"], i["index"]) for i in inds)
    assert [p for p, n in pairs.items() if n > 1] == [], "an individual has several rows"
    dup_rows = server.query(
        'SELECT generation, "index", count(*) FROM individuals WHERE job_id = ? '
        'GROUP BY generation, "index" HAVING count(*) > 1',
        (job_id,),
    )
    assert dup_rows == []
    by_key = {(i["generation"], i["index"]): i for i in ref_inds}
    assert set(pairs) == set(by_key)
    for i in inds:
        ref_i = by_key[(i["generation"], i["index"])]
        assert (i["cvs"], i["error"], i["status"]) == (
            ref_i["cvs"],
            ref_i["error"],
            ref_i["status"],
        ), (i, ref_i)
    _check_log(log, inds)


# --------------------------------------------------------------------------- per-axle design
def test_per_axle_job_over_http(alice, base_tire):
    """A job whose cornering stiffness differs front and rear (``axle``, ADR 0015): the result
    holds both tires; ``result.tir?axle=rear`` is the rear tire (its CVs read back as the
    result's ``@rear`` values) and ``?axle=front`` the front one; an unknown axle is a 422
    naming ``axle``; the report compares the car with both found tires and reads each CV off
    its axle's tire; the curves endpoint shows the front and the rear tire."""
    spec = small_spec(base_tire["id"], generations=2, name="per axle")
    spec["design_variables"] = [{"cv": "ky_nom", "axle": "front"},
                                {"cv": "ky_nom", "axle": "rear"}, {"cv": "mu_y_nom"}]  # fmt: skip
    job_id = submit(alice, spec)
    assert wait_for_job(alice, job_id)["status"] == "COMPLETED"
    result = alice.get(f"/v1/jobs/{job_id}/result").json()
    assert list(result["cvs"]) == ["ky_nom@front", "ky_nom@rear", "mu_y_nom"]
    assert set(result["mf_parameters_by_axle"]) == {"front", "rear"}
    for axle in ("front", "rear"):
        r = alice.get(f"/v1/jobs/{job_id}/result.tir", params={"axle": axle})
        assert r.status_code == 200, r.text
        got = mf_to_cv(parse_tir(r.text).to_batch(), ["ky_nom", "mu_y_nom"])[0]
        assert _rel(float(got[0]), result["cvs"][f"ky_nom@{axle}"]) < 1e-6, axle
        assert _rel(float(got[1]), result["cvs"]["mu_y_nom"]) < 1e-6, axle
    r = alice.get(f"/v1/jobs/{job_id}/result.tir", params={"axle": "middle"})
    assert r.status_code == 422 and "axle" in r.text, r.text
    data = alice.get(f"/v1/jobs/{job_id}/report.json").json()
    rows = {row["cv"]: row for row in data["cv_identification"]}
    assert set(rows) == set(result["cvs"])
    for label, value in result["cvs"].items():
        assert _rel(rows[label]["found"], value) < 1e-6, label
    assert any(k.endswith("(rear)") for k in data["tire_curve_nrms"]), data["tire_curve_nrms"]
    curves = alice.get(f"/v1/jobs/{job_id}/curves").json()
    assert {"best front", "best rear"} <= set(curves["tires"]) and "best" in curves["ramp_steer"]


def test_a_one_tire_result_has_no_rear_tire(alice, small_job):
    """``result.tir?axle=rear`` of a job without per-axle variables: 422 naming the axle."""
    r = alice.get(f"/v1/jobs/{small_job['id']}/result.tir", params={"axle": "rear"})
    assert r.status_code == 422 and "'rear' has no tire of its own" in r.json()["detail"], r.text
