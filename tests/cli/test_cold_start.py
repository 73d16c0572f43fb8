"""A first run on a fresh machine (issue 20): numba's on-disk cache empty, then ``make demo``'s
sequence — an in-process simulation (``tireopt demo``) followed by a pooled job
(``tireopt optimize examples/demo_job.json``), which must reach what the README says.

The in-process run writes part of the cache; the pool's spawned processes then load some
kernels from it (which launches numba's thread pool) and compile the others. A process that
changed ``NUMBA_NUM_THREADS`` after importing numba fails that compilation ("Cannot set
NUMBA_NUM_THREADS to a different value once the threads have been launched"), and the job
never finished. Both commands run as subprocesses with ``NUMBA_CACHE_DIR`` pointing at an
empty directory, so whatever cache this machine already has plays no part.
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess

import numpy as np
import pytest

from tests.api.server import TIREOPT
from tests.cli.test_tire_cli import read_csv
from tests.paths import REPO_ROOT

DEMO_JOB = REPO_ROOT / "examples" / "demo_job.json"


def _run(args: list[str], env: dict[str, str], timeout_s: float) -> subprocess.CompletedProcess:
    return subprocess.run([*TIREOPT, *args], cwd=REPO_ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout_s, check=False)  # fmt: skip


def test_demo_then_a_pooled_job_on_a_cold_numba_cache(tmp_path):
    cache = tmp_path / "numba-cache"
    cache.mkdir()
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("TIREOPT_", "NUMBA_", "OMP_NUM_THREADS"))}  # fmt: skip
    env.update(NUMBA_CACHE_DIR=str(cache), TIREOPT_WORKERS="2")
    demo = _run(["demo", "--out", str(tmp_path / "demo")], env, 300)
    assert demo.returncode == 0, demo.stderr[-3000:]
    assert any(cache.rglob("*.nbi")), "the in-process run wrote no cache"
    png = tmp_path / "demo" / "curves.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lat = read_csv(tmp_path / "demo" / "lateral_curves.csv")
    # the nominal-load curve at 0 deg equals the README's Fy(0) = -158.0 N (the MF 6.1 sample)
    i0 = int(np.argmin(np.abs(lat["alpha_deg"])))
    assert lat["Fy_N_at_6752N"][i0] == pytest.approx(-158.0, abs=0.05)
    out = tmp_path / "optimize"
    run = _run(["optimize", str(DEMO_JOB), "--out", str(out), "--quiet", "--workers", "2"],
               env, 300)  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    assert "batch of generation" not in run.stderr, run.stderr[-3000:]  # not a single failure
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "COMPLETED"
    assert result["best_error"] < 1.0 and result["stop_reason"] == "fitness"  # the README's claim
    con = sqlite3.connect(f"file:{out / 'tireopt.db'}?mode=ro", uri=True)
    try:
        statuses = dict(con.execute("SELECT status, count(*) FROM individuals GROUP BY status"))
        sizes = con.execute("SELECT sum(size) FROM generations").fetchone()[0]
    finally:
        con.close()
    assert set(statuses) <= {"DONE", "INVALID"}, statuses  # every individual evaluated
    assert sum(statuses.values()) == sizes == result["evaluations"]
