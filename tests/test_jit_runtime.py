"""numba's run-time settings (:mod:`sim.jit_runtime`): the cache folder follows the numerical
core's sources; idle threads sleep.

numba keys a cached function by its own file only; a kernel that inlines ``sim.vmath`` kept
running old code after ``vmath`` changed. The folder is keyed by every source under ``sim/``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numba.core.config as numba_config

from sim import jit_runtime

REPO = Path(__file__).resolve().parents[1]


def _tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def test_the_key_changes_with_any_source_and_only_then(tmp_path):
    files = {"vmath.py": "def atan(x):\n    return x\n", "vehicle/dt_kernel.py": "K = 1\n"}
    a = jit_runtime.source_key(_tree(tmp_path / "a", files))
    same = jit_runtime.source_key(_tree(tmp_path / "b", files))
    callee_changed = jit_runtime.source_key(
        _tree(tmp_path / "c", {**files, "vmath.py": "def atan(x):\n    return -x\n"})
    )
    renamed = jit_runtime.source_key(
        _tree(tmp_path / "d", {"vmath2.py": files["vmath.py"], "vehicle/dt_kernel.py": "K = 1\n"})
    )
    assert a == same
    assert len({a, callee_changed, renamed}) == 3


def test_numba_caches_into_the_folder_of_these_sources():
    assert str(jit_runtime.CACHE_FOLDER) == numba_config.CACHE_DIR
    assert jit_runtime.CACHE_FOLDER.name == f"sim-{jit_runtime.source_key()}"


def test_idle_threads_sleep_unless_the_user_says_otherwise():
    code = "import os; from sim import jit_runtime; print(os.environ['OMP_WAIT_POLICY'])"
    for given, want in ((None, "PASSIVE"), ("ACTIVE", "ACTIVE")):
        env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
        if given:
            env["OMP_WAIT_POLICY"] = given
        out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True,
                             text=True, check=True)  # fmt: skip
        assert out.stdout.strip() == want


def test_a_user_cache_dir_is_the_base(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    code = "from sim import jit_runtime; print(jit_runtime.CACHE_FOLDER)"
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True,
                         text=True, check=True)  # fmt: skip
    assert Path(out.stdout.strip()).parent == tmp_path


def test_a_new_version_removes_folders_unused_for_a_day(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    old, recent = tmp_path / "sim-0000000000000001", tmp_path / "sim-0000000000000002"
    other = tmp_path / "unrelated"
    for folder in (old, recent, other):
        folder.mkdir()
    day_ago = time.time() - jit_runtime.STALE_AFTER_S - 60
    os.utime(old, (day_ago, day_ago))
    os.utime(other, (day_ago, day_ago))
    folder = jit_runtime.cache_folder("00000000000000ff")
    assert folder == tmp_path / "sim-00000000000000ff" and folder.is_dir()
    assert not old.exists() and recent.exists() and other.exists()


def test_every_caching_module_binds_the_folder_before_it_compiles():
    """A module with ``cache=True`` must import :mod:`sim.jit_runtime` above its first ``@njit``
    (numba binds the cache folder when a function is decorated)."""
    for path in sorted((REPO / "sim").rglob("*.py")):
        text = path.read_text()
        decorator = re.search(r"^@njit", text, re.M)
        if decorator is None or "cache=True" not in text:
            continue
        first_jit = decorator.start()
        assert re.search(r"^from sim import jit_runtime\b", text[:first_jit], re.M), path.name
