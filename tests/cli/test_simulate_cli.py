"""``tireopt simulate`` and ``tireopt catalog``, run as subprocesses of the installed script."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sim.evaluation import evaluate
from sim.maneuvers.catalogue import MANEUVERS, maneuver_names
from sim.omc import OMC_CATALOGUE, get_omc, omc_names
from sim.tire.cv_catalogue import cv_names
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE
from tests.paths import MF61_TIR

TIREOPT = shutil.which("tireopt") or str(Path(sys.executable).with_name("tireopt"))
SET = ["step_steer", "ramp_steer"]


def run(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([TIREOPT, *map(str, args)], capture_output=True, text=True, timeout=300)


def one_line_error(res: subprocess.CompletedProcess) -> str:
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tireopt: error: "), res.stderr
    return lines[0]


@pytest.fixture(scope="module")
def reference():
    return evaluate(read_tir(MF61_TIR).to_batch(), maneuvers=SET)


@pytest.fixture(scope="module")
def json_output():
    res = run("simulate", "--tire", MF61_TIR, "--maneuvers", ",".join(SET), "--json")
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_simulate_json_agrees_with_evaluate(json_output, reference):
    out = json_output
    assert {"omc", "missing", "status", "units"} <= set(out)
    names = omc_names(SET)
    assert list(out["omc"]) == names == list(reference.names)
    assert out["status"] == {"step_steer": "ok", "ramp_steer": "ok"}
    assert out["units"] == {n: OMC_CATALOGUE[n].unit for n in names}
    for j, n in enumerate(names):
        v = out["omc"][n]
        if np.isnan(reference.omc[0, j]):
            assert v is None and out["missing"][n] == reference.missing[0, j], n
        else:
            assert isinstance(v, float) and n not in out["missing"], n
            assert v == pytest.approx(reference.omc[0, j], rel=1e-12), n
    assert out["vehicle"] == DEFAULT_VEHICLE.name


def test_simulate_table_lists_every_omc_in_display_units_and_writes_plots(tmp_path, json_output):
    plots = tmp_path / "plots"
    res = run("simulate", "--tire", MF61_TIR, "--maneuvers", ",".join(SET), "--plots", plots)
    assert res.returncode == 0, res.stderr
    rows = {}
    for line in res.stdout.splitlines():
        parts = line.split(None, 2)  # name, value, "<display unit> <maneuver> [(reason)]"
        if parts and parts[0] in OMC_CATALOGUE:
            rows[parts[0]] = parts
    assert list(rows) == omc_names(SET)
    for name, parts in rows.items():
        d = get_omc(name)
        unit_and_rest = parts[2]
        assert unit_and_rest.startswith(d.display_unit + " "), parts
        assert unit_and_rest[len(d.display_unit) :].split()[0] == d.maneuver, parts
        si = json_output["omc"][name]
        if si is None:
            assert parts[1] == "—"
        else:
            assert float(parts[1]) == pytest.approx(si * d.display_factor, rel=1e-3), name
    # display units are the conventional ones: deg, km/h, %
    si = json_output["omc"]
    assert rows["delta_h_4"][2].split()[0] == "deg"
    assert float(rows["delta_h_4"][1]) == pytest.approx(math.degrees(si["delta_h_4"]), rel=1e-3)
    assert rows["characteristic_speed"][2].split()[0] == "km/h"
    assert float(rows["characteristic_speed"][1]) == pytest.approx(
        si["characteristic_speed"] * 3.6, rel=1e-3
    )
    assert float(rows["step_yaw_overshoot"][1]) == pytest.approx(
        100 * si["step_yaw_overshoot"], rel=1e-3
    )
    for maneuver in SET:
        png = plots / f"{maneuver}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert f"wrote {png}" in res.stdout


def test_catalog_omc_json_lists_the_criteria():
    res = run("catalog", "omc", "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert len(rows) >= 25
    assert [r["name"] for r in rows] == list(OMC_CATALOGUE)
    for r in rows:
        assert r["unit"] and r["maneuver"] in maneuver_names() and len(r["definition"]) > 30, r


def test_catalog_cv_lists_every_characteristic_value():
    res = run("catalog", "cv")
    assert res.returncode == 0, res.stderr
    first = [line.split()[0] for line in res.stdout.splitlines() if line.strip()]
    assert first == list(cv_names())


def test_catalog_maneuvers_json_lists_settings_with_defaults():
    res = run("catalog", "maneuvers", "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert [r["name"] for r in rows] == maneuver_names()
    for r in rows:
        defaults = MANEUVERS[r["name"]]().model_dump()
        assert set(r["settings"]) == set(defaults), r["name"]
        for field, info in r["settings"].items():
            assert info["default"] == defaults[field], (r["name"], field)
            assert info["description"], (r["name"], field)
        assert r["omc"] == omc_names([r["name"]])
    ramp = next(r for r in rows if r["name"] == "ramp_steer")["settings"]
    assert ramp["speed_kmh"]["default"] == 80.0 and ramp["rate_deg_s"]["default"] == 2.0


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mass": -1500.0}, "mass"),
        ({"cog_height": 0.0}, "cog_height"),
        ({"lf": 1.2, "lr": 1.5, "wheelbase": 2.9}, "wheelbase"),
    ],
)
def test_bad_vehicle_file_exits_2_naming_the_field(tmp_path, change, field):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(change))
    line = one_line_error(run("simulate", "--tire", MF61_TIR, "--vehicle", path))
    assert f"field {field}" in line and "bad.json" in line


def test_unknown_maneuver_exits_2_listing_the_known_ones():
    line = one_line_error(run("simulate", "--tire", MF61_TIR, "--maneuvers", "foo"))
    assert "unknown maneuver 'foo'" in line
    assert all(name in line for name in maneuver_names())


def test_unknown_omc_exits_2_listing_the_known_ones():
    line = one_line_error(run("simulate", "--tire", MF61_TIR, "--omc", "foo"))
    assert "unknown OMC 'foo'" in line
    assert all(name in line for name in OMC_CATALOGUE)


def test_omc_outside_the_maneuver_set_exits_2():
    res = run("simulate", "--tire", MF61_TIR, "--maneuvers", "ramp_steer", "--omc", "step_yaw_gain")
    line = one_line_error(res)
    assert "step_yaw_gain" in line and "step_steer" in line


def test_non_positive_dt_scale_exits_2():
    line = one_line_error(run("simulate", "--tire", MF61_TIR, "--dt-scale", "0"))
    assert "--dt-scale" in line
