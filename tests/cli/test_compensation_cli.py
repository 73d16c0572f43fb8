"""`tireopt compensate` end to end (a subprocess): the compensation example of issue 7 —
+150 kg over the rear axle undone by a front and a rear tire (ADR 0015). Its own file, so
that the test scheduler can run it beside the validation tests (both are minutes of CPU)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.report.html import REPORT_SECTIONS
from tests.cli.test_validation_cli import EXAMPLES, MF61_TIR, REPO, _run
from tests.report_parser import parse


@pytest.fixture(scope="module")
def compensation(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("compensate") / "out"
    res, wall = _run(["compensate", "--tire", str(MF61_TIR), "--vehicle",
                      str(EXAMPLES / "baseline_vehicle.json"), "--modified",
                      str(EXAMPLES / "rear_mass_150kg.json"), "--out", str(out), "--quiet"],
                     REPO, 400)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    return {"out": out, "wall": wall, "result": json.loads((out / "result.json").read_text())}


def test_compensation_reduces_the_error(compensation):
    """+150 kg over the rear axle moves the car's OMC away from the baseline; the found tire
    brings the modified car closer to the baseline than the unchanged tire. The unchanged
    tire's error is recomputed here from its stored OMC with the job's ranges and weights."""
    r = compensation["result"]
    c = r["compensation"]
    table = {t["omc"]: t for t in r["omc_table"]}
    before = sum(abs(v - table[n]["target"]) / table[n]["range"] * table[n]["weight"] * 100
                 for n, v in c["unchanged_tire_omc"].items())  # fmt: skip
    assert math.isclose(before, c["error_unchanged_tire"], rel_tol=1e-9)
    assert before > 5.0  # the change matters
    assert c["error_found_tire"] == r["best_error"]
    assert c["error_found_tire"] < c["error_unchanged_tire"], c
    assert math.isclose(c["error_reduction"], 1 - c["error_found_tire"] / before, rel_tol=1e-9)
    assert (compensation["out"] / "result.tir").is_file()
    doc = parse((compensation["out"] / "report.html").read_text())
    assert [s for s in doc.sections if s in REPORT_SECTIONS] == list(REPORT_SECTIONS)


def test_compensation_cuts_the_error_by_80_percent(compensation):
    """The issue's must-show: the compensation cuts the modified vehicle's error against the
    baseline by ≥ 80 %. It changes the front and the rear tire (ADR 0015): the result has
    both tires' parameters and a ``.tir`` file per axle, each carrying its axle's CVs."""
    from sim.tire.cv_translate import mf_to_cv
    from sim.tire.tir_io import read_tir

    r = compensation["result"]
    assert r["compensation"]["error_reduction"] >= 0.8, r["compensation"]
    assert set(r["mf_parameters_by_axle"]) == {"front", "rear"}
    assert r["mf_parameters"] == r["mf_parameters_by_axle"]["front"]
    for axle in ("front", "rear"):
        labels = [k for k in r["cvs"] if k.endswith(f"@{axle}")]
        assert labels, r["cvs"]
        tire = read_tir(compensation["out"] / f"result_{axle}.tir").to_batch()
        got = mf_to_cv(tire, [k.split("@")[0] for k in labels])[0]
        want = [r["cvs"][k] for k in labels]
        np.testing.assert_allclose(got, want, rtol=1e-6, err_msg=axle)
