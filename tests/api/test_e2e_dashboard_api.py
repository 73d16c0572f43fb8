"""End-to-end: what the dashboard is served with and the public endpoints it is built on
(``/ui`` caching and security headers, ``/v1/catalog/optimizers``, ``/v1/tires/{id}/curves``,
``/v1/jobs/{id}/best`` and ``/v1/jobs/{id}/curves``) against a real ``tireopt serve``.

References: the tire curves are checked point by point against MFeval's golden outputs
(``../shared/reference/mfeval``); the live best individual against the individual rows read
through another endpoint; the curves of the best tire against its own CVs and OMC.
"""

from __future__ import annotations

import hashlib
import math
import re

import numpy as np
import pytest

from ga.factory import STRATEGIES
from sim.tire.cv_catalogue import get_cv
from tests.api.server import individuals, wait_for_job
from tests.paths import MF61_TIR, REPO_ROOT
from tests.tire.test_mfeval_golden import load_reference


# ---------------------------------------------------------------------------- serving /ui
def test_root_redirects_to_the_dashboard(anon):
    r = anon.get("/", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/ui"


def test_page_revalidates_and_assets_are_immutable_by_content_hash(anon):
    r = anon.get("/ui")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert r.headers["cache-control"] == "no-cache"
    assert "script-src 'self'" in r.headers["content-security-policy"]
    assert r.headers["x-content-type-options"] == "nosniff"
    etag = r.headers["etag"]
    again = anon.get("/ui", headers={"If-None-Match": etag})
    assert again.status_code == 304 and again.content == b""
    urls = re.findall(r'(?:src|href)="(/ui/assets/[^"]+)"', r.text)
    assert {u.split("?")[0].rsplit("/", 1)[1] for u in urls} == {
        "style.css",
        "charts.js",
        "forms.js",
        "app.js",
    }
    for url in urls:
        a = anon.get(url)
        assert a.status_code == 200, url
        assert a.headers["cache-control"] == "public, max-age=31536000, immutable", url
        # the version in the URL is the content's hash: changing the file changes the URL
        assert url.endswith("?v=" + hashlib.sha256(a.content).hexdigest()[:16]), url
        stale = anon.get(url.split("?")[0] + "?v=0000")
        assert stale.headers["cache-control"] == "no-cache"
        assert anon.get(url, headers={"If-None-Match": a.headers["etag"]}).status_code == 304
    missing = anon.get("/ui/assets/secret.py")
    assert missing.status_code == 404 and "secret.py" in missing.json()["detail"]


def test_dashboard_is_not_part_of_the_api_schema(anon):
    paths = anon.get("/openapi.json").json()["paths"]
    assert not [p for p in paths if p == "/" or p.startswith("/ui")]


# ---------------------------------------------------------------------------- catalogue
def test_optimizer_catalogue_carries_the_methods_defaults(alice):
    cat = {o["strategy"]: o for o in alice.get("/v1/catalog/optimizers").json()}
    assert list(cat) == list(STRATEGIES)  # the registry's, in its order
    assert next(iter(cat)) == "auto"  # the default strategy comes first (the form's default)
    auto = {s["name"]: s for s in cat["auto"]["settings"]}
    assert auto["derivative_tol"]["default"] == 0 and auto["starts"]["minimum"] == 1
    assert auto["global_settings"]["type"] == "object"
    lsq = {s["name"]: s for s in cat["lsq"]["settings"]}
    assert lsq["norm"]["choices"] == ["l1", "l2"] and lsq["norm"]["default"] == "l1"
    assert lsq["fd_step"]["exclusive_minimum"] == 0 and lsq["derivative_tol"]["default"] == 0
    ga = {s["name"]: s for s in cat["ga"]["settings"]}
    # the method: 16-bit coding, 4-point crossover, Sobol initial population of 120
    assert ga["bits"]["default"] == 16 and ga["bits"]["type"] == "integer"
    assert ga["n_crossover_points"]["default"] == 4
    assert ga["pop0"]["default"] == 120 and ga["pop0"]["minimum"] == 2
    assert ga["coding"]["choices"] == ["gray", "binary"]
    # a limit the catalogue states is a limit the server enforces
    bad = {"strategy": "ga", "settings": {"p_mutation0": ga["p_mutation0"]["maximum"] + 0.5}}
    spec = {
        "base_tire": {"tir": MF61_TIR.read_text()},
        "targets": [{"omc": "ay_max", "value": 9.0}],
        "design_variables": [{"cv": "ky_nom"}],
        "optimizer": bad,
    }
    r = alice.post("/v1/jobs", json=spec)
    assert r.status_code == 422 and "p_mutation0" in r.text
    # a job that leaves max_generations to its strategy reports the strategy's cap
    r = alice.post("/v1/jobs", json={**spec, "optimizer": {"strategy": "auto"}})
    assert r.status_code in (201, 202), r.text
    jid = r.json()["id"]
    summary = alice.get(f"/v1/jobs/{jid}").json()
    assert summary["max_generations"] == auto["max_generations"]["default"] == 200
    assert alice.post(f"/v1/jobs/{jid}/cancel").status_code in (200, 202)


def test_cv_catalogue_states_the_physical_bounds(alice):
    cvs = {c["name"]: c for c in alice.get("/v1/catalog/cvs").json()}
    cv = get_cv("ky_nom")
    lo, hi = cvs["ky_nom"]["physical_bounds"]
    assert lo == (cv.physical_lb if math.isfinite(cv.physical_lb) else None)
    assert hi == (cv.physical_ub if math.isfinite(cv.physical_ub) else None)


# ---------------------------------------------------------------------------- tire curves
def test_tire_curves_match_mfeval(alice, bob):
    tire = alice.post("/v1/tires", json={"name": "mf61", "tir": MF61_TIR.read_text()}).json()
    c = alice.get(f"/v1/tires/{tire['id']}/curves").json()
    assert c["loads"] == [6752.0, 3376.0]  # FNOMIN and half of it
    alpha = np.array(c["alpha"])
    assert np.allclose(np.rad2deg(alpha), c["alpha_deg"], rtol=0, atol=1e-12)
    lat = load_reference("mf61", "pure_lateral")  # sweeps by number: 1 = 3376 N, 2 = 6752 N
    lon = load_reference("mf61", "pure_longitudinal")
    kappa = np.array(c["kappa"])
    for j, sweep in enumerate((1, 0)):  # the endpoint's loads: F_z0, then F_z0 / 2
        assert lat["in_Fz"][sweep, 0] == c["loads"][j] and lat["in_gamma"][sweep].max() == 0
        np.testing.assert_allclose(alpha, lat["in_alpha"][sweep], rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["fy"][j], lat["Fy"][sweep], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(c["mz"][j], lat["Mz"][sweep], rtol=1e-6, atol=1e-6)
        k_ref = lon["in_kappa"][sweep]
        common = [(i, int(np.argmin(np.abs(k_ref - k)))) for i, k in enumerate(kappa)
                  if np.min(np.abs(k_ref - k)) < 1e-12]  # fmt: skip
        assert len(common) >= 25
        got = np.array([c["fx"][j][i] for i, _ in common])
        np.testing.assert_allclose(got, lon["Fx"][sweep][[r for _, r in common]],
                                   rtol=1e-6, atol=1e-6)  # fmt: skip
    assert bob.get(f"/v1/tires/{tire['id']}/curves").status_code == 404


# ---------------------------------------------------------------------------- live best + curves
@pytest.fixture(scope="module")
def finished_job(alice, base_tire) -> dict:
    spec = {
        "name": "live view",
        "base_tire": {"tire_id": base_tire["id"]},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
        "targets": [{"omc": "ay_max", "value": 9.0}, {"omc": "step_yaw_gain", "value": 0.46}],
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}],
        "optimizer": {"strategy": "ga", "settings": {"pop0": 10, "pop_min": 8,
                                                     "max_generations": 3}},
        "seed": 5,
    }  # fmt: skip
    r = alice.post("/v1/jobs", json=spec)
    assert r.status_code in (201, 202), r.text
    job = wait_for_job(alice, r.json()["id"], timeout_s=240.0)
    assert job["status"] == "COMPLETED", job
    assert job["spec"] is None  # a poll leaves the spec out ...
    full = alice.get(f"/v1/jobs/{job['id']}", params={"include": "spec"}).json()
    assert full["spec"]["base_tire"]["tire_id"] == base_tire["id"]  # ... unless asked
    return full


def test_best_is_the_lowest_error_individual_and_its_table_sums_to_it(alice, bob, finished_job):
    jid = finished_job["id"]
    best = alice.get(f"/v1/jobs/{jid}/best").json()
    rows = individuals(alice, jid)
    done = [r for r in rows if r["status"] == "DONE" and r["error"] is not None]
    assert best["individual"]["error"] == min(r["error"] for r in done)
    assert (
        best["individual"]["id"]
        == min(
            (r for r in done if r["error"] == best["individual"]["error"]), key=lambda r: r["id"]
        )["id"]
    )
    # Err = Σ of the criteria's terms
    terms = [t["error"] for t in best["omc_table"]]
    assert sum(terms) == pytest.approx(best["individual"]["error"], rel=1e-9)
    assert [t["omc"] for t in best["omc_table"]] == finished_job["omc"]
    assert finished_job["max_generations"] == 3
    assert bob.get(f"/v1/jobs/{jid}/best").status_code == 404


def test_job_curves_are_the_best_tires_physics(alice, bob, finished_job):
    jid = finished_job["id"]
    c = alice.get(f"/v1/jobs/{jid}/curves").json()
    best = alice.get(f"/v1/jobs/{jid}/best").json()["individual"]
    assert c["individual_id"] == best["id"]
    assert set(c["tires"]) == set(c["ramp_steer"]) == {"base", "best"}  # no target tire
    # cornering stiffness = -dF_y/dα at α = 0 of the best tire's curve at its F_z0 (ISO-W:
    # F_y falls with α for a positive stiffness CV)
    t = c["tires"]["best"]
    a = np.array(t["alpha"])
    i0 = int(np.argmin(np.abs(a)))
    fy = np.array(t["fy"][0])
    slope = (fy[i0 + 1] - fy[i0 - 1]) / (a[i0 + 1] - a[i0 - 1])
    assert -slope == pytest.approx(best["cvs"]["ky_nom"], rel=0.02)
    # the peak |F_y| at F_z0 is the peak-friction CV times the load
    assert np.max(np.abs(fy)) == pytest.approx(best["cvs"]["mu_y_nom"] * t["loads"][0], rel=0.01)
    # the ramp-steer branch of the base tire reaches its a_y,max (POST /v1/simulations): the
    # OMC is the quasi-steady maximum of a_y smoothed over 0.5 s, so the raw branch's top is
    # at least that and only a transient above it
    base_id = finished_job["spec"]["base_tire"]["tire_id"]
    sim = alice.post("/v1/simulations", json={
        "tires": [{"tire_id": base_id}], "maneuvers": [{"name": "ramp_steer"}], "omc": ["ay_max"],
    })  # fmt: skip
    assert sim.status_code == 200, sim.text
    ay = [v for v in c["ramp_steer"]["base"]["ay"] if v is not None]
    ay_max = sim.json()["values"][0][0]
    assert ay_max <= max(ay) <= 1.1 * ay_max
    # ISO 8855: in a left turn (a_y > 0) the understeering car needs δ_H > 0 and its
    # side-slip becomes negative at high a_y
    ramp = c["ramp_steer"]["best"]
    assert all(d > 0 for d in ramp["delta_h"][5:])
    assert ramp["beta"][-1] < 0
    assert bob.get(f"/v1/jobs/{jid}/curves").status_code == 404


# ---------------------------------------------------------------------------- tire dialects
def test_a_pac2002_file_without_fittyp_is_stored_with_its_warning(alice, bob):
    """Project Chrono's sedan tire (PAC2002, no FITTYP) uploads as MF 5.2; the response and
    later reads carry the rule that was applied; another user cannot read it."""
    path = (
        REPO_ROOT / "corpus" / "tires" / "public" / "projectchrono__chrono" / "Sedan_Pac02Tire.tir"
    )
    r = alice.post("/v1/tires", json={"name": "sedan", "tir": path.read_text()})
    assert r.status_code == 201, r.text
    tire = r.json()
    assert tire["mf_version"] == "5.2" and tire["parameters"]["FITTYP"] == 6.0
    (w,) = tire["warnings"]
    assert "FITTYP missing" in w and "PROPERTY_FILE_FORMAT = 'PAC2002'" in w and "(line " in w
    assert alice.get(f"/v1/tires/{tire['id']}").json()["warnings"] == [w]
    assert bob.get(f"/v1/tires/{tire['id']}").status_code == 404
    ambiguous = path.read_text().replace("'PAC2002'", "'USER'")
    bad = alice.post("/v1/tires", json={"name": "user", "tir": ambiguous})
    assert bad.status_code == 422 and "FITTYP" in bad.text and "line" in bad.text
