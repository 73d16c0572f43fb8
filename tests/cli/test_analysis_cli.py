"""``tireopt sensitivity`` and ``tireopt correlate`` end to end, as subprocesses.

They run through the ``tireopt`` entry point (:mod:`cli.main`) in a subprocess.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.paths import MF61_TIR, REPO_ROOT

FAST = ["--set", "ramp_steer.rate_deg_s=8", "--set", "ramp_steer.delta_h_max_deg=120"]
PREFIX = [sys.executable, "-m", "cli.main"]


def run_in_process(*args: object) -> subprocess.CompletedProcess:
    """The same command through typer's runner in this process (bad-input cases: no
    interpreter start per case); stdout and stderr kept apart as in a subprocess."""
    from typer.testing import CliRunner

    from cli.main import app

    res = CliRunner().invoke(app, [str(a) for a in args])
    return subprocess.CompletedProcess(args, res.exit_code, res.stdout, res.stderr)


def run(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([*PREFIX, *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=REPO_ROOT)  # fmt: skip


def one_line_error(res: subprocess.CompletedProcess) -> str:
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tireopt: error: "), res.stderr
    return lines[0]


def test_sensitivity_end_to_end(tmp_path):
    out = tmp_path / "sens"
    res = run("sensitivity", "--tire", MF61_TIR, "--cvs", "ky_nom,mu_y_nom",
              "--omc", "beta_delta_4,ay_max", *FAST, "--n", 8, "--seed", 2,
              "--bootstrap", 50, "--out", out)  # fmt: skip
    assert res.returncode == 0, res.stderr
    data = json.loads((out / "sobol.json").read_text())
    assert data["cvs"] == ["ky_nom", "mu_y_nom"]
    assert data["n"] == 8 and data["evaluations"] == 8 * 4
    assert list(data["omc"]) == ["beta_delta_4", "ay_max"]
    for entry in data["omc"].values():
        assert set(entry) >= {"S1", "S1_conf", "ST", "ST_conf"}
        assert set(entry["ST"]) == {"ky_nom", "mu_y_nom"}
    st = data["omc"]["beta_delta_4"]["ST"]
    assert st["ky_nom"] > st["mu_y_nom"]  # even at n = 8 the dominance is plain
    assert data["meta"]["maneuvers"] == ["ramp_steer"] and data["seed"] == 2
    assert (out / "sobol.png").read_bytes()[:4] == b"\x89PNG"
    text = (out / "recommendation.txt").read_text()
    assert "Most influential CVs per OMC" in text and "beta_delta_4: ky_nom" in text
    assert "ky_nom" in res.stdout and "ay_max" in res.stdout and "S_T" in res.stdout


def test_correlate_end_to_end(tmp_path):
    out = tmp_path / "corr"
    res = run("correlate", "--tire", MF61_TIR, "--cvs", "ky_nom,mu_y_nom",
              "--maneuvers", "ramp_steer", *FAST, "--n", 16, "--threshold", 0.9,
              "--out", out)  # fmt: skip
    assert res.returncode == 0, res.stderr
    data = json.loads((out / "correlation.json").read_text())
    names = data["names"]
    k = len(names)
    assert k >= 5 and "beta_delta_4" in names
    for kind in ("pearson", "spearman"):
        m = data[kind]
        assert len(m) == k and all(len(row) == k for row in m)
        for i in range(k):
            for j in range(k):
                assert m[i][j] == m[j][i]
                assert m[i][j] is None or -1.0 <= m[i][j] <= 1.0
        assert (out / f"{kind}.png").read_bytes()[:4] == b"\x89PNG"
    dropped = {d["name"] for d in data["dropped"]}
    kept = set(data["minimal_set"])
    assert kept | dropped == set(names) and not kept & dropped
    idx = {n: i for i, n in enumerate(names)}
    for d in data["dropped"]:
        assert d["kept"] in kept and abs(d["r"]) > 0.9
        assert d["r"] == pytest.approx(data["spearman"][idx[d["name"]]][idx[d["kept"]]], abs=1e-6)
    for a in kept:  # no redundant pair left
        for b in kept - {a}:
            r = data["spearman"][idx[a]][idx[b]]
            assert r is None or abs(r) <= 0.9
    assert data["evaluations"] == 16 and data["cvs"] == ["ky_nom", "mu_y_nom"]
    assert "minimal set" in res.stdout


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["sensitivity", "--cvs", "ky_nom,nope", "--omc", "ay_max"], "--cvs"),
        (["sensitivity", "--cvs", "ky_nom", "--omc", "nope"], "--omc"),
        (["sensitivity", "--cvs", "ky_nom", "--omc", "ay_max", "--n", 1], "--n"),
        (["sensitivity", "--cvs", "ky_nom", "--omc", "ay_max", "--n", 6], "power of 2"),
        (["sensitivity", "--cvs", "ky_nom", "--omc", "ay_max", "--maneuvers", "step_steer"],
         "needs maneuver 'ramp_steer'"),
        (["correlate", "--cvs", "ky_nom", "--maneuvers", "nope"], "--maneuvers"),
        (["correlate", "--cvs", "ky_nom", "--n", 1], "--n"),
        (["correlate", "--cvs", "ky_nom", "--maneuvers", "ramp_steer",
          "--set", "ramp_steer.rate_deg_s=-1"], "rate_deg_s"),
        (["correlate", "--cvs", "ky_nom", "--set", "ramp_steer.rate"], "--set"),
    ],
)  # fmt: skip
def test_bad_input_one_line_exit_2(tmp_path, args, expected):
    cmd, *rest = args
    line = one_line_error(run_in_process(cmd, "--tire", MF61_TIR, *rest, "--out", tmp_path / "o"))
    assert expected in line, line
    assert not (tmp_path / "o" / "sobol.json").exists()


@pytest.mark.parametrize("cmd", ["sensitivity", "correlate"])
def test_missing_tire_file(tmp_path, cmd):
    args = ("--tire", tmp_path / "missing.tir", "--cvs", "ky_nom", "--omc", "ay_max")
    line = one_line_error(run_in_process(cmd, *args, "--out", tmp_path / "o"))
    assert "--tire" in line and "missing.tir" in line
