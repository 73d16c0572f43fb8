"""``tireopt validate --quick`` and ``tireopt compensate`` as a user runs them (subprocesses).

One quick validation of the MF 6.1 sample tire from the generic base and one compensation of
the example vehicle change run per module; the tests read what they wrote.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from analysis.report.html import REPORT_SECTIONS
from analysis.validation.case import QUICK_CVS, VALIDATION_MANEUVERS
from analysis.validation.compare import NRMS_TOLERANCE
from sim.omc import get_omc
from tests.paths import MF61_TIR
from tests.paths import REPO_ROOT as REPO
from tests.report_parser import parse

TIREOPT = [sys.executable, "-m", "cli.main"]
OPTIMIZE_KEYS = {"status", "best_error", "stop_reason", "generations", "evaluations", "wall_s",
                 "cvs", "omc_table", "best_individual", "mf_parameters", "job_id"}  # fmt: skip
EXAMPLES = REPO / "examples" / "compensation"


def _run(args: list[str], cwd: Path, timeout: float) -> tuple[subprocess.CompletedProcess, float]:
    t0 = time.perf_counter()
    res = subprocess.run([*TIREOPT, *args], cwd=cwd, capture_output=True, text=True,
                         timeout=timeout)  # fmt: skip
    return res, time.perf_counter() - t0


@pytest.fixture(scope="module")
def quick(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("validate") / "out"
    res, wall = _run(["validate", "--tire", str(MF61_TIR), "--out", str(out), "--quick",
                      "--quiet"], REPO, 400)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    return {"out": out, "wall": wall, "result": json.loads((out / "result.json").read_text())}


def test_quick_validation_writes_a_complete_result(quick):
    """result.json has the keys of ``tireopt optimize`` plus ``maneuver_errors`` (the five
    maneuvers; each the mean Err term of its criteria, recomputed here from the OMC table)
    and ``signal_nrms``; more than 20 criteria; only the quick CVs were varied."""
    r = quick["result"]
    assert set(r) >= OPTIMIZE_KEYS
    assert r["status"] == "COMPLETED"
    assert set(r["cvs"]) == set(QUICK_CVS)
    table = r["omc_table"]
    assert len(table) > 20
    assert set(r["maneuver_errors"]) == set(VALIDATION_MANEUVERS)
    for g, err in r["maneuver_errors"].items():
        rows = [t for t in table if get_omc(t["omc"]).maneuver == g]
        wsum = sum(t["weight"] for t in rows)
        assert math.isclose(wsum, 1.0, rel_tol=1e-12), (g, wsum)  # weights 1/n_g
        expect = sum(abs(t["value"] - t["target"]) / t["range"] * t["weight"] for t in rows)
        assert math.isclose(err, 100.0 * expect / wsum, rel_tol=1e-9), g
    assert math.isclose(sum(r["maneuver_errors"].values()), r["best_error"], rel_tol=1e-9)
    assert r["nrms_tolerance"] == NRMS_TOLERANCE
    assert {k.split(".")[0] for k in r["signal_nrms"]} == set(VALIDATION_MANEUVERS)
    assert r["validation"]["base_tire"] == "generic"


def test_quick_validation_targets_are_the_real_tires_criteria(quick):
    """The targets are the real tire's simulated OMC (an independent evaluation here)."""
    import sim
    from sim.tire.tir_io import read_tir

    r = quick["result"]
    names = [t["omc"] for t in r["omc_table"]]
    ev = sim.evaluate(read_tir(MF61_TIR).to_batch(), maneuvers=list(VALIDATION_MANEUVERS),
                      omc=names)  # fmt: skip
    for t, v in zip(r["omc_table"], ev.omc[0], strict=True):
        assert math.isclose(t["target"], v, rel_tol=1e-9, abs_tol=1e-12), t["omc"]


def _base_error(r: dict) -> float:
    """The generic base tire's own Err with the job's targets, ranges and weights."""
    import sim
    from analysis.validation.case import neutral_base_text
    from sim.tire.tir_io import parse_tir, read_tir

    base = parse_tir(neutral_base_text(read_tir(MF61_TIR))).to_batch()
    names = [t["omc"] for t in r["omc_table"]]
    ev = sim.evaluate(base, maneuvers=list(VALIDATION_MANEUVERS), omc=names)
    return sum(abs(v - t["target"]) / t["range"] * t["weight"] * 100
               for t, v in zip(r["omc_table"], ev.omc[0], strict=True))  # fmt: skip


def test_quick_validation_improves_on_the_generic_base(quick):
    """The optimization moves the generic base tire most of the way: the best Err is less than
    a fifth of the base tire's own Err with the job's ranges and weights."""
    r = quick["result"]
    base_err = _base_error(r)
    assert r["best_error"] < 0.2 * base_err, (r["best_error"], base_err)


def test_quick_validation_reaches_one_percent_within_three_minutes(quick):
    """The must-show: total Err < 1 % (the paper's criterion) and every maneuver's error < 1 %
    within 3 minutes by least squares, every criterion within one resolution of its target
    (ADR 0018: a figure independent of generation 0), the other signals within the NRMS
    tolerance, and the verdict says so."""
    r = quick["result"]
    assert quick["wall"] < 180.0
    assert all(v < 1.0 for v in r["maneuver_errors"].values()), r["maneuver_errors"]
    assert r["best_error"] < 1.0 and r["stop_reason"] == "fitness"
    assert r["normalisation"]["max_deviation_resolutions"] < 1.0, r["normalisation"]
    assert all(v <= NRMS_TOLERANCE for v in r["signal_nrms"].values()), r["signal_nrms"]
    verdict = r["validation"]["verdict"]
    assert verdict["passed"] is True and verdict["total Err < 1 %"] is True
    assert r["evaluations"] < 2100, r["evaluations"]


def test_quick_validation_runs_within_three_minutes(quick):
    """The whole command (simulating the real tire, the job, the report) in < 3 min."""
    assert quick["wall"] < 180.0, quick["wall"]


def test_quick_validation_report_has_every_section(quick):
    """report.html parses, has every section in order with its data (no 'not available'
    where the validation has data), embeds PNGs only; report.json sits beside it."""
    doc = parse((quick["out"] / "report.html").read_text())
    assert [s for s in doc.sections if s in REPORT_SECTIONS] == list(REPORT_SECTIONS)
    text = " ".join(doc.text)
    assert "not available" not in text
    assert len(doc.imgs) >= 1 + len(VALIDATION_MANEUVERS) + 1  # convergence, overlays, tire
    assert all(src.startswith("data:image/png;base64,") for src in doc.imgs)
    data = json.loads((quick["out"] / "report.json").read_text())
    assert data["best_error"] == quick["result"]["best_error"]
    assert "verdict" in data and "passed" in data["verdict"]


def test_validate_bad_input_is_one_line_exit_2(tmp_path):
    """A missing tire file and a broken vehicle JSON each give one line naming the option."""
    res, _ = _run(["validate", "--tire", str(tmp_path / "nope.tir"), "--out", str(tmp_path)],
                  REPO, 60)  # fmt: skip
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "--tire" in lines[0], res.stderr
    car = tmp_path / "car.json"
    car.write_text('{"mass": -5}')
    res, _ = _run(["validate", "--tire", str(MF61_TIR), "--vehicle", str(car), "--out",
                   str(tmp_path)], REPO, 60)  # fmt: skip
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "--vehicle" in lines[0] and "mass" in lines[0], lines


@pytest.mark.parametrize(("extra", "names"), [
    (["--settings", '{"starts": 2}'], ["--settings", "--strategy"]),
    (["--strategy", "auto", "--settings", "{oops"], ["--settings", "JSON"]),
    (["--strategy", "auto", "--settings", "[1]"], ["--settings", "object"]),
    (["--strategy", "simplex"], ["--strategy", "simplex", "auto"]),
    (["--strategy", "auto", "--settings", '{"starts": 0}'], ["--settings", "starts"]),
    (["--cvs", "ky_nom,ky_stiffnes"], ["--cvs", "ky_stiffnes"]),
    (["--cvs", "+ky_nom"], ["--cvs", "ky_nom", "already"]),
    (["--cvs", "ky_nom,ky_nom"], ["--cvs", "ky_nom", "twice"]),
    (["--cvs", " , "], ["--cvs", "no CV"]),
])  # fmt: skip
def test_validate_strategy_options_refuse_bad_input_in_one_line(tmp_path, extra, names):
    """``--strategy``/``--settings``: a bad combination, JSON or setting is one line naming
    it, exit 2, before anything is simulated."""
    res, _ = _run(["validate", "--quick", "--tire", str(MF61_TIR), "--out", str(tmp_path),
                   *extra], REPO, 120)  # fmt: skip
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert all(n in lines[0] for n in names), lines
    assert not (tmp_path / "result.json").exists()
