"""HTML report: it parses, holds every section in order, embeds only decodable PNGs, loads
nothing from outside, escapes user text, shows OMC in display units and marks absent data."""

from __future__ import annotations

import base64
import io
import math

import matplotlib.image as mpimg
import numpy as np
import pytest

from analysis.report import figures
from analysis.report.html import MANEUVER_ERROR_LIMIT, REPORT_SECTIONS, render_report
from analysis.validation import compare as cmp
from sim.evaluation import evaluate
from sim.omc import get_omc
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE
from tests.paths import MF61_TIR
from tests.report_parser import parse

SPECS = [
    ("ramp_steer", {"rate_deg_s": 8, "delta_h_max_deg": 120}),
    ("step_steer", {"hold_s": 2}),
    ("single_sine", {"after_s": 2}),
    ("frequency_response", {"sweep_s": 10}),
    ("straight_braking", {"speed_kmh": 60}),
]
LABELS = ["reference", "found"]
EVIL = "<script>alert('x')</script>"


@pytest.fixture(scope="module")
def pair():
    ref = read_tir(MF61_TIR).to_batch()
    return ref, ref.replace(LKY=ref["LKY"] * 0.85, LMUY=ref["LMUY"] * 0.95)


@pytest.fixture(scope="module")
def report(pair):
    """A full report of a 'found' tire (cornering stiffness and grip lowered) vs MF 6.1."""
    ref, found = pair
    runs = cmp.simulate_pair(ref, found, DEFAULT_VEHICLE, SPECS)
    ev = evaluate(ref.tile(2).replace(LKY=[ref["LKY"][0], found["LKY"][0]],
                                      LMUY=[ref["LMUY"][0], found["LMUY"][0]]),
                  maneuvers=SPECS)  # fmt: skip
    groups = [get_omc(n).maneuver for n in ev.names]
    omc_table = []
    for j, name in enumerate(ev.names):
        target, value = float(ev.omc[0, j]), ev.omc[1, j]
        rng = max(abs(target), 1e-3)
        w = 1.0 / groups.count(groups[j])
        v = None if math.isnan(value) else float(value)
        err = None if v is None else abs((v - target) / rng) * w * 100.0
        omc_table.append({"omc": name, "target": target, "value": v, "error": err,
                          "weight": w, "range": rng})  # fmt: skip
    signals = cmp.signal_nrms(runs)
    generations = [
        {"number": k, "best_error": 50.0 * 0.7**k, "median_error": 80.0 * 0.8**k,
         "size": 40 if k < 5 else 24, "mutation_rate": None if k == 0 else 0.3 * 0.9**k}
        for k in range(12)
    ]  # fmt: skip
    names = ["ky_nom", "mu_y_nom", "alpha_peak_norm"]
    data = {
        "title": f"Validation {EVIL}",
        "status": "succeeded",
        "best_error": generations[-1]["best_error"],
        "stop_reason": "target Err reached",
        "verdict": {"passed": False, "reason": "signals outside tolerance"},
        "settings": {
            "strategy": "ga",
            "optimizer": {"population": 40, "seed": 7},
            "design_variables": [{"cv": n, "lb": 0.0, "ub": 1.0} for n in names],
            "maneuvers": [n for n, _ in SPECS],
            "vehicle": "default sedan",
            "base_tire": f"mf61 {EVIL}",
        },
        "generations": generations,
        "omc_table": omc_table,
        "maneuver_errors": cmp.maneuver_errors(omc_table),
        "signal_nrms": signals.values,
        "signal_nrms_notes": signals.notes,
        "nrms_tolerance": cmp.NRMS_TOLERANCE,
        "tire_curve_nrms": cmp.tire_curve_distance(ref, found),
        "cv_identification": cmp.cv_identification(ref, found, names),
        "wall_s": 12.5,
        "evaluations": 480,
        "generations_count": len(generations),
        "machine": {"host": "ci", "cpus": 4},
        "notes": [f"note with {EVIL} & more"],
    }
    images = {
        "convergence": figures.convergence_png(generations),
        "tire_curves": figures.tire_curves_png(ref, found, LABELS),
        **figures.maneuver_pngs(runs, LABELS),
    }
    return data, images, render_report(data, images)


def _assert_png(png: bytes) -> None:
    assert png[:8] == figures.PNG_SIGNATURE
    img = mpimg.imread(io.BytesIO(png), format="png")
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 400
    assert img[..., :3].std() > 0.02  # not blank


# ---------------------------------------------------------------------------------- structure
def test_report_parses_with_every_section_in_order(report):
    _, _, doc = report
    p = parse(doc)
    assert p.sections == list(REPORT_SECTIONS)
    assert all(p.h2_in.get(s) == 1 for s in REPORT_SECTIONS), p.h2_in
    assert p.meta.get("generator") == "tireopt"
    assert doc.startswith("<!DOCTYPE html>")


def test_images_are_embedded_decodable_pngs(report):
    _, images, doc = report
    p = parse(doc)
    assert len(p.imgs) == len(images) == 2 + len(SPECS)
    for src in p.imgs:
        head, _, payload = src.partition(",")
        assert head == "data:image/png;base64"
        _assert_png(base64.b64decode(payload, validate=True))


def test_no_external_resources(report):
    _, _, doc = report
    p = parse(doc)
    assert "http://" not in doc and "https://" not in doc
    assert not p.tags & {"script", "link", "iframe", "object", "embed"}
    for key, value in p.attrs:
        if key in ("src", "href"):
            assert value.startswith("data:image/png;base64,"), (key, value[:40])


def test_user_text_is_escaped(report):
    _, _, doc = report
    assert "<script" not in doc.lower()
    assert "&lt;script&gt;" in doc
    p = parse(doc)
    text = "".join(p.text)
    assert EVIL in text  # shown to the reader as text
    assert "note with <script>alert('x')</script> & more" in text


# ---------------------------------------------------------------------------------- tables
def test_omc_table_in_display_units(report):
    data, _, doc = report
    rows = parse(doc).tables["omc"]
    assert rows[0][:5] == ["OMC", "unit", "target (reference)", "found", "error term [%]"]
    body = {r[0]: r for r in rows[1:]}
    assert set(body) == {r["omc"] for r in data["omc_table"]}
    src = next(r for r in data["omc_table"] if r["omc"] == "delta_h_4")
    d = get_omc("delta_h_4")
    assert body["delta_h_4"][1] == "deg"
    assert float(body["delta_h_4"][2]) == pytest.approx(src["target"] * 180 / math.pi, rel=1e-3)
    assert float(body["delta_h_4"][3]) == pytest.approx(d.to_display(src["value"]), rel=1e-3)


def test_maneuver_error_and_signal_verdicts(report):
    data, _, doc = report
    tables = parse(doc).tables
    for row in tables["maneuver_errors"][1:]:
        err = data["maneuver_errors"][row[0]]
        assert row[2] == ("pass" if err < MANEUVER_ERROR_LIMIT else "FAIL")
    sig = {r[0]: r for r in tables["signals"][1:]}
    assert set(sig) == set(data["signal_nrms"])
    for key, value in data["signal_nrms"].items():
        assert float(sig[key][1]) == pytest.approx(100 * value, rel=6e-3, abs=1e-9)
        assert sig[key][2] == "5"
        assert sig[key][3] == ("pass" if value <= cmp.NRMS_TOLERANCE else "FAIL")
    # 15 % less cornering stiffness: larger rear slip angles, so β ≈ l_r/R − α_r moves far
    # outside the tolerance; straight braking barely notices a lateral-only change (only
    # through the small side forces of the tire's conicity/ply-steer offsets)
    assert sig["ramp_steer.beta(ay)"][3] == "FAIL"
    for key in ("straight_braking.speed(t)", "straight_braking.ax(t)"):
        assert float(sig[key][1]) < 100 * cmp.NRMS_TOLERANCE / 10 and sig[key][3] == "pass"
    cvs = {r[0]: r for r in tables["cv_identification"][1:]}
    assert cvs["ky_nom"][1] == "N/deg" and cvs["alpha_peak_norm"][7] == "pass"
    assert cvs["ky_nom"][7] == "FAIL"


def test_absent_data_leaves_every_section_with_a_reason():
    doc = render_report({"title": "empty", "unavailable": {"signals": "no reference <tire>"}})
    p = parse(doc)
    assert p.sections == list(REPORT_SECTIONS)
    assert p.imgs == []
    assert doc.count("not available:") == len(REPORT_SECTIONS) - 1  # all but the summary
    assert "not available: no reference &lt;tire&gt;" in doc


def test_non_png_image_is_rejected():
    with pytest.raises(ValueError, match="not PNG"):
        render_report({}, {"convergence": b"GIF89a..."})


# ---------------------------------------------------------------------------------- figures
def test_convergence_png_without_mutation_rate_and_with_gaps():
    gens = [{"number": k, "best_error": None if k == 1 else 10.0 / (k + 1),
             "median_error": math.inf if k == 2 else 20.0, "size": 30, "mutation_rate": None}
            for k in range(6)]  # fmt: skip
    _assert_png(figures.convergence_png(gens))
    with pytest.raises(ValueError):
        figures.convergence_png([])


def test_maneuver_pngs_need_one_label_per_tire(pair):
    ref, found = pair
    runs = cmp.simulate_pair(ref, found, DEFAULT_VEHICLE, SPECS[:1])
    pngs = figures.maneuver_pngs(runs, LABELS)
    assert list(pngs) == ["ramp_steer"]
    _assert_png(pngs["ramp_steer"])
    with pytest.raises(ValueError, match="labels"):
        figures.maneuver_pngs(runs, ["only one"])
    assert np.isfinite(cmp.signal_nrms(runs).values["ramp_steer.delta_h(ay)"])
