"""``tireopt optimize``, ``keys create`` and ``db upgrade`` as subprocesses; example job files."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from cli.service_commands import load_job_file
from services.spec import JobSpec
from sim.tire.cv_translate import mf_to_cv
from sim.tire.tir_io import parse_tir
from tests.cli.test_simulate_cli import one_line_error, run
from tests.paths import MF61_TIR, REPO_ROOT
from tests.services.test_migrations import HEAD

EXAMPLES = sorted((REPO_ROOT / "examples").glob("*.json"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_job_files_are_valid(path: Path):
    """Every example job validates against the catalogues (its tir_file references resolve)."""
    spec = JobSpec.model_validate(load_job_file(path))
    assert spec.base_tire.tir is not None and "FITTYP" in spec.base_tire.tir


@pytest.fixture(scope="module")
def optimized(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    job = {
        "base_tire": {"tir_file": str(MF61_TIR)},
        "maneuvers": [{"name": "step_steer"}],
        "targets": [
            {"omc": "step_yaw_gain", "value": 0.45, "weight": 1.0, "range": 0.1},
            {"omc": "step_yaw_response_time", "value": 0.2, "weight": 1.0},
        ],
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}],
        "optimizer": {
            "strategy": "ga",
            "settings": {"pop0": 8, "pop_min": 6, "max_generations": 3},
        },
        "seed": 5,
    }
    path = out / "job.json"
    path.write_text(json.dumps(job))
    res = run("optimize", path, "--out", out / "run", "--workers", "1", "--quiet")
    return res, out / "run"


def test_optimize_writes_result_and_tire(optimized):
    """result.json has the documented keys and is self-consistent; result.tir carries the
    best CVs (read back with our reader); the OMC table sums to the best error."""
    res, out = optimized
    assert res.returncode == 0, res.stderr
    result = json.loads((out / "result.json").read_text())
    for key in ("status", "best_error", "stop_reason", "generations", "evaluations", "wall_s",
                "cvs", "omc_table"):  # fmt: skip
        assert key in result
    assert result["status"] == "COMPLETED"
    assert result["generations"] == 3 and result["stop_reason"] == "max_generations"
    assert result["evaluations"] >= 8 + 2 * 6
    assert sum(r["error"] for r in result["omc_table"]) == pytest.approx(result["best_error"])
    row = next(r for r in result["omc_table"] if r["omc"] == "step_yaw_gain")
    assert row["range"] == 0.1  # a given range is kept, the other one measured
    assert row["error"] == pytest.approx(abs(row["value"] - 0.45) / 0.1 * 100)
    tir = parse_tir((out / "result.tir").read_text())
    cvs = mf_to_cv(tir.to_batch(), ["ky_nom", "mu_y_nom"])[0]
    np.testing.assert_allclose(cvs, [result["cvs"]["ky_nom"], result["cvs"]["mu_y_nom"]],
                               rtol=1e-6)  # fmt: skip
    assert (out / "convergence.png").stat().st_size > 1000
    assert "step_yaw_gain" in res.stdout or "step_yaw_gain" in res.stderr


@pytest.mark.parametrize(
    ("content", "expect"),
    [
        ("{not json", "invalid JSON"),
        ('{"base_tire": {"tir_file": "nope.tir"}}', "tir_file: cannot read"),
        (
            json.dumps(
                {
                    "base_tire": {"tir": "x"},
                    "targets": [{"omc": "dbeta_day", "value": 1}],
                    "maneuvers": [{"name": "ramp_steer"}],
                    "design_variables": [{"cv": "ky_nom", "lb": 2, "ub": 1}],
                }
            ),
            "lb must be < ub",
        ),
        (
            json.dumps(
                {
                    "base_tire": {"tir": "[MODEL]\nFITTYP = 61\ngarbage\n"},
                    "targets": [{"omc": "dbeta_day", "value": 1}],
                    "maneuvers": [{"name": "ramp_steer"}],
                    "design_variables": [{"cv": "ky_nom"}],
                }
            ),
            "base_tire.tir",
        ),
    ],
)
def test_optimize_bad_job_is_one_line_exit_2(tmp_path, content, expect):
    path = tmp_path / "job.json"
    path.write_text(content)
    line = one_line_error(run("optimize", path, "--out", tmp_path / "out"))
    assert expect in line


def test_keys_and_db_upgrade(tmp_path):
    """``db upgrade`` migrates to the head revision; ``keys create`` prints a key once and
    stores only its hash."""
    url = f"sqlite:///{tmp_path / 'k.db'}"
    res = run("db", "upgrade", "--database-url", url)
    assert res.returncode == 0 and f"revision {HEAD}" in res.stdout, res.stderr
    res = run("keys", "create", "--user", "bob", "--database-url", url)
    key = res.stdout.strip()
    assert res.returncode == 0 and key.startswith("to_") and len(key) > 40
    con = sqlite3.connect(tmp_path / "k.db")
    stored = con.execute("select prefix, key_hash from api_keys").fetchall()
    con.close()
    assert len(stored) == 1 and key not in stored[0][1] and stored[0][0] in key
    assert "user" in one_line_error(run("keys", "create", "--user", " ", "--database-url", url))


def test_keys_list_and_revoke(tmp_path):
    """``keys list`` shows every key's prefix, user and state (never a secret); ``keys revoke``
    ends a key at once (the lookup refuses it) and names an unknown prefix in one line."""
    from services.db.engine import Database
    from services.security import user_for_key

    url = f"sqlite:///{tmp_path / 'k.db'}"
    bob = run("keys", "create", "--user", "bob", "--database-url", url).stdout.strip()
    amy = run("keys", "create", "--user", "amy", "--database-url", url).stdout.strip()
    listed = json.loads(run("keys", "list", "--json", "--database-url", url).stdout)
    assert [(k["user"], k["revoked_at"]) for k in listed] == [("bob", None), ("amy", None)]
    assert all(
        k["prefix"] in key and k["prefix"] != key for k, key in zip(listed, (bob, amy), strict=True)
    )
    assert bob not in run("keys", "list", "--database-url", url).stdout  # no secret shown
    res = run("keys", "revoke", listed[0]["prefix"], "--database-url", url)
    assert res.returncode == 0, res.stderr
    after = json.loads(run("keys", "list", "--user", "bob", "--json", "--database-url", url).stdout)
    assert len(after) == 1 and after[0]["revoked_at"] is not None
    db = Database(url)
    with db.read() as s:
        assert user_for_key(s, bob) is None and user_for_key(s, amy).name == "amy"
    db.dispose()
    line = one_line_error(run("keys", "revoke", listed[0]["prefix"], "--database-url", url))
    assert "no active key" in line  # already revoked
