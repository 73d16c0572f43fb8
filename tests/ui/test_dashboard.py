"""End-to-end: the dashboard in headless Chromium against a real ``tireopt serve``.

One module-scoped server; the tests run in file order and share its state (alice's tires
and job): sign in, tires page (upload, curves, CVs, compare), a small job submitted through
the form and watched live until COMPLETED, the result ``.tir`` downloaded and read back, a
bad bound answered by the server next to its field, and bob not seeing alice's job.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

from sim.tire.cv_catalogue import get_cv
from sim.tire.cv_translate import mf_to_cv
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import parse_tir
from tests.api.server import wait_for_job
from tests.paths import MF52_TIR, MF61_TIR
from tests.ui.conftest import screenshot, sign_in

pytestmark = pytest.mark.slow

#: The job submitted through the form: small, but long enough to watch it converge.
GENERATIONS = 8
STATE: dict = {}


def wait_until(page, expression: str, timeout: float = 30_000) -> None:
    """Poll the JavaScript ``expression`` until it is truthy (``wait_for_function`` compiles
    its predicate with eval, which the dashboard's Content-Security-Policy forbids)."""
    deadline = time.monotonic() + timeout / 1000
    while not page.evaluate(expression):
        assert time.monotonic() < deadline, f"timed out waiting for: {expression}"
        time.sleep(0.05)


def _series_points(page, panel: str, name: str) -> int:
    sel = f"#{panel} g.series[data-name='{name}']"
    if page.locator(sel).count() == 0:
        return 0
    return int(page.get_attribute(sel, "data-points"))


def test_sign_in_rejects_a_bad_key_and_accepts_a_good_one(page, server, keys):
    page.goto(f"{server.url}/ui")
    page.fill("#api-key", "tk_not-a-key")
    page.click("#login-form button[type=submit]")
    page.wait_for_selector("#login-error:not([hidden])")
    assert page.text_content("#login-error") == "invalid API key"
    assert page.evaluate("sessionStorage.getItem('tireopt.apiKey')") is None
    sign_in(page, server, keys["alice"])
    assert page.evaluate("sessionStorage.getItem('tireopt.apiKey')") == keys["alice"]
    assert page.is_visible("#nav")


def test_tires_page_uploads_shows_curves_and_compares(page, server, keys, alice_http):
    sign_in(page, server, keys["alice"])
    page.goto(f"{server.url}/ui#/tires")
    page.wait_for_selector("#tire-upload")
    for path in (MF61_TIR, MF52_TIR):
        page.set_input_files("#tire-file", str(path))
        before = page.url
        page.click("#tire-upload button[type=submit]")
        wait_until(page, f"location.href !== {json.dumps(before)}")
        page.wait_for_selector("#tire-fy g.series")
        STATE.setdefault("tires", []).append(page.url.rsplit("/", 1)[1])
    mf61, mf52 = STATE["tires"]
    # the page's CVs are the API's, and the API's are mf_to_cv of the uploaded file
    page.goto(f"{server.url}/ui#/tires/{mf61}")
    wait_until(page, f"document.querySelector('#tire-detail h3')?.textContent === "
                     f"{json.dumps(MF61_TIR.name)}")  # fmt: skip
    page.wait_for_selector("#cv-table tr[data-cv='ky_nom']")
    shown = float(page.text_content("#cv-table tr[data-cv='ky_nom'] td.num"))
    tire = MFParameterBatch.from_dict(dict(parse_tir(MF61_TIR.read_text()).params))
    expected = float(mf_to_cv(tire, ["ky_nom"])[0, 0])
    assert shown == pytest.approx(expected, rel=1e-3)  # 4 significant digits on the page
    # two curves (F_z0, F_z0/2) of 61 points each
    assert page.locator("#tire-fy g.series").count() == 2
    assert _series_points(page, "tire-fy", "MagicFormula61_Paramerters.tir, Fz=6752 N") == 61
    screenshot(page, "tire-page.png")
    page.select_option("#compare-b", mf52)
    wait_until(page, "document.querySelectorAll('#tire-fy g.series').length === 4", timeout=30_000)
    assert page.locator("#cv-table thead th").count() == 4  # CV, two tires, unit
    assert alice_http.get(f"/v1/tires/{mf52}").status_code == 200


def test_submit_a_job_through_the_form_and_watch_it_converge(page, server, keys, alice_http):
    sign_in(page, server, keys["alice"])
    mf61, mf52 = STATE["tires"]
    page.goto(f"{server.url}/ui#/new")
    page.wait_for_selector("#job-form")
    page.fill("input[name=name]", "dashboard e2e")
    page.set_input_files("input[name=base_tire_file]", str(MF52_TIR))  # uploaded on submit
    page.check("input[name=target_mode][value=tire]")
    page.select_option("select[name=target_tire]", mf61)
    # bounds prefilled from the catalogue
    cat = {c["name"]: c for c in alice_http.get("/v1/catalog/cvs").json()}
    first_lb = float(page.input_value("#dv-rows tr:nth-child(1) .dv-lb"))
    assert first_lb == cat["ky_nom"]["default_bounds"][0]
    page.select_option("select[name=strategy]", "ga")  # the default is auto: the GA's fields
    for name, value in (("pop0", 12), ("pop_min", 8), ("max_generations", GENERATIONS),
                        ("target_error", 0), ("derivative_tol", 0)):  # fmt: skip
        page.fill(f"[data-loc='optimizer.settings.{name}']", str(value))
    page.fill("input[name=seed]", "3")
    page.click("#submit-job")
    page.wait_for_url("**/ui#/jobs/*")
    job_id = page.url.rsplit("/", 1)[1]
    STATE["job"] = job_id
    spec = alice_http.get(f"/v1/jobs/{job_id}?include=spec").json()["spec"]
    uploaded = spec["base_tire"]["tire_id"]
    assert uploaded not in (mf61, mf52)
    tire = alice_http.get(f"/v1/tires/{uploaded}").json()
    assert tire["name"] == MF52_TIR.name
    assert tire["parameters"] == alice_http.get(f"/v1/tires/{mf52}").json()["parameters"]
    assert spec["targets_from_tire"]["tire"]["tire_id"] == mf61
    assert spec["optimizer"]["settings"]["pop0"] == 12
    # watch the convergence plot gain points until the job is COMPLETED
    seen = []
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        n = _series_points(page, "convergence-chart", "best")
        if not seen or seen[-1] != n:
            seen.append(n)
        if page.locator("#job-head [data-status=COMPLETED]").count():
            break
        time.sleep(0.1)
    wait_until(
        page,
        f"document.querySelector(\"#convergence-chart g.series[data-name='best']\")"
        f"?.dataset.points === '{GENERATIONS}'",
        timeout=30_000,
    )
    seen.append(_series_points(page, "convergence-chart", "best"))
    assert page.locator("#job-head [data-status=COMPLETED]").count() == 1
    assert seen == sorted(seen) and seen[-1] == GENERATIONS
    assert len(set(seen)) >= 3, f"the plot did not grow while watched: {seen}"
    # every individual landed in the scatter; the OMC table is the API's best
    inds = sum(g["size"] for g in alice_http.get(f"/v1/jobs/{job_id}/generations").json())
    wait_until(
        page, f"document.querySelector(\"#scatter-chart g.series\")?.dataset.points === '{inds}'"
    )
    result = alice_http.get(f"/v1/jobs/{job_id}/result").json()
    shown = page.text_content("#best-error")
    assert float(shown.rstrip(" %")) == pytest.approx(result["best_error"], rel=1e-3)
    rows = page.locator("#omc-table tr[data-omc]")
    assert rows.count() == len(result["omc_table"])
    assert page.locator("#fy-chart g.series").count() == 6  # base, target, best at 2 loads
    assert _series_points(page, "ramp-chart", "best") > 10
    screenshot(page, "job-page.png")
    # download the .tir and read it back: its CVs are the result's
    with page.expect_download() as dl:
        page.click("#download-tir")
    path = dl.value.path()
    tir = parse_tir(Path(path).read_text(encoding="utf-8"))
    back = MFParameterBatch.from_dict(dict(tir.params))
    names = list(result["cvs"])
    got = mf_to_cv(back, names)[0]
    for j, n in enumerate(names):
        width = get_cv(n).ub - get_cv(n).lb
        assert got[j] == pytest.approx(result["cvs"][n], abs=1e-6 * width), n
    assert (
        tir.version
        == MFParameterBatch.from_dict(dict(parse_tir(MF52_TIR.read_text()).params)).version
    )


def test_a_bad_bound_shows_the_servers_error_next_to_the_field(page, server, keys, alice_http):
    sign_in(page, server, keys["alice"])
    before = len(alice_http.get("/v1/jobs").json())
    page.goto(f"{server.url}/ui#/new")
    page.wait_for_selector("#job-form")
    page.fill("#target-rows tr:nth-child(1) .t-value", "9.0")
    # lb > ub: caught in the browser (no request), message next to the row
    page.fill("#dv-rows tr:nth-child(1) .dv-lb", "300000")
    page.fill("#dv-rows tr:nth-child(1) .dv-ub", "100000")
    page.click("#submit-job")
    slot = "[data-error-for='design_variables.0']"
    page.wait_for_selector(f"{slot}:not([hidden])")
    assert page.get_attribute(slot, "data-source") == "client"
    assert "lb must be < ub" in page.text_content(slot)
    # a bound outside the physical range: only the server knows -> its 422 message
    physical_lb = get_cv("ky_nom").physical_lb
    bad = physical_lb - 1000.0 if np.isfinite(physical_lb) else -1e12
    page.fill("#dv-rows tr:nth-child(1) .dv-lb", repr(bad))
    page.fill("#dv-rows tr:nth-child(1) .dv-ub", "200000")
    page.click("#submit-job")
    page.wait_for_selector(f"{slot}[data-source='server']")
    shown = page.text_content(slot)
    spec = {
        "base_tire": {"tire_id": STATE["tires"][1]},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
        "targets": [{"omc": "ay_max", "value": 9.0}],
        "design_variables": [{"cv": "ky_nom", "lb": bad, "ub": 200000.0}],
    }
    r = alice_http.post("/v1/jobs", json=spec)
    assert r.status_code == 422
    assert shown == r.json()["detail"][0]["msg"]
    assert "physical range" in shown
    assert page.url.endswith("#/new")
    assert len(alice_http.get("/v1/jobs").json()) == before  # nothing stored


def test_cancel_button_stops_a_running_job(page, server, keys, alice_http):
    spec = {
        "name": "to cancel",
        "base_tire": {"tire_id": STATE["tires"][1]},
        "maneuvers": [{"name": "ramp_steer"}],
        "targets": [{"omc": "ay_max", "value": 9.0}],
        "design_variables": [{"cv": "ky_nom"}],
        "optimizer": {"strategy": "ga", "settings": {"pop0": 8, "pop_min": 8,
                                                     "max_generations": 10_000,
                                                     "target_error": 0, "derivative_tol": 0}},
    }  # fmt: skip
    job_id = alice_http.post("/v1/jobs", json=spec).json()["id"]
    sign_in(page, server, keys["alice"])
    page.goto(f"{server.url}/ui#/jobs/{job_id}")
    wait_until(page, "!!document.querySelector('#job-head [data-status=RUNNING]')", 60_000)
    wait_until(page, "!document.querySelector('#cancel-job').disabled")
    page.click("#cancel-job")
    wait_for_job(alice_http, job_id, timeout_s=10, until={"CANCELLING", "CANCELLED"})
    wait_until(page, "!!document.querySelector('#job-head [data-status=CANCELLED]')", 30_000)
    assert alice_http.get(f"/v1/jobs/{job_id}").json()["status"] == "CANCELLED"
    assert page.is_disabled("#cancel-job") and page.is_disabled("#download-tir")
    # the JSON of a cancelled job is there (its best so far)
    with page.expect_download() as dl:
        page.click("#download-json")
    result = json.loads(Path(dl.value.path()).read_text(encoding="utf-8"))
    assert result["status"] == "CANCELLED"
    assert result == alice_http.get(f"/v1/jobs/{job_id}/result").json()


def test_a_study_job_page_points_to_its_analysis(page, server, keys, alice_http):
    spec = {
        "kind": "correlation",
        "base_tire": {"tire_id": STATE["tires"][1]},
        "maneuvers": [{"name": "step_steer"}],
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}],
        "study": {"n": 8},
    }
    job_id = alice_http.post("/v1/jobs", json=spec).json()["id"]
    sign_in(page, server, keys["alice"])
    page.goto(f"{server.url}/ui#/jobs/{job_id}")
    wait_until(page, "!!document.querySelector('#job-head [data-status=COMPLETED]')", 60_000)
    assert "correlation study has no targets" in page.text_content("#study-note")
    assert page.locator("#fy-chart g.series").count() == 0  # no tire curves for a study
    assert "analysis" in alice_http.get(f"/v1/jobs/{job_id}/result").json()


def test_a_surrogate_job_page_shows_what_the_model_stood_in_for(page, server, keys, alice_http):
    """A surrogate-assisted job: its page has one row per generation with the mode and the
    counts the API reports, and the scatter holds only the simulated individuals."""
    from tests.services.surrogate_case import SPEC

    job_id = alice_http.post("/v1/jobs", json=SPEC).json()["id"]
    sign_in(page, server, keys["alice"])
    page.goto(f"{server.url}/ui#/jobs/{job_id}")
    wait_until(page, "!!document.querySelector('#job-head [data-status=COMPLETED]')", 120_000)
    gens = alice_http.get(f"/v1/jobs/{job_id}/generations").json()
    expect = [(g["surrogate"].get("mode") or g["surrogate"]["phase"]) for g in gens]
    wait_until(page, f"document.querySelectorAll('#surrogate-table tbody tr').length === "
                     f"{len(gens)}")  # fmt: skip
    shown = page.eval_on_selector_all(
        "#surrogate-table tbody tr", "rs => rs.map(r => r.dataset.mode)"
    )
    assert shown == expect and expect[0] == "doe" and "surrogate" in expect
    cells = page.eval_on_selector_all(
        "#surrogate-table tbody tr", "rs => rs.map(r => [...r.cells].map(c => c.textContent))"
    )
    for g, row in zip(gens, cells, strict=True):
        assert int(row[2]) == g["surrogate"]["full"]
        assert int(row[4]) == g["surrogate"].get("modeled", 0)
    simulated = alice_http.get(f"/v1/jobs/{job_id}/result").json()["surrogate"]["real_evaluations"]
    wait_until(page, f"Number(document.querySelector(\"#scatter-chart g.series\")"
                     f"?.dataset.points) === {simulated}")  # fmt: skip
    screenshot(page, "surrogate-job.png")


def test_a_second_user_does_not_see_the_first_users_job(page, server, keys):
    job_id = STATE["job"]
    sign_in(page, server, keys["bob"])
    assert page.locator(f"tr[data-job-id='{job_id}']").count() == 0
    page.goto(f"{server.url}/ui#/jobs/{job_id}")
    page.wait_for_selector("#page-error")
    assert page.text_content("#page-error") == f"job '{job_id}' not found"
    page.goto(f"{server.url}/ui#/tires")
    page.wait_for_selector("#tire-list")
    assert page.locator("#tire-list tbody tr").count() == 0
    # and alice still does
    sign_in(page, server, keys["alice"])
    page.wait_for_selector(f"tr[data-job-id='{job_id}']")


def test_api_keys_never_reach_the_server_log(server, keys):
    """Every request above (the event streams included) sent the key as a header only."""
    log = server.log_path.read_text(encoding="utf-8", errors="replace")
    assert "/stream" in log  # the job pages did read the stream
    for user, key in keys.items():
        assert key not in log, user
