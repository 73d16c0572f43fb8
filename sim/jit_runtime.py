"""numba's run-time settings for the numerical core: the cache folder, and idle threads sleep.

**Cache folder: one per version of ``sim``'s sources.**

numba's on-disk cache (``@njit(cache=True)``) keys an entry by the source file of the function
itself (its modification time and size), not by the functions it calls or inlines. A change in
:mod:`sim.vmath` or in ``mf_eval`` therefore left every cached kernel that inlines them running
the old code, silently, until its own file changed (found in issue 25: a faster ``vmath`` showed
no effect on a warm cache). Here the cache folder is keyed by a hash of every ``.py`` file under
``sim/``: any change to the numerical core starts an empty cache, and an unchanged core reuses
its cache across runs and processes.

The folder is ``<base>/sim-<key>`` with ``<base>`` = ``NUMBA_CACHE_DIR`` if set (CI and the
cold-start test point it at an empty folder), else numba's own default place, ``sim/__pycache__``,
or ``$XDG_CACHE_HOME/tireopt/numba`` (``~/.cache/...``) when that is not writable. Every module
that compiles with ``cache=True`` imports this one before its first ``@njit``; that binding is
made when a function is decorated (``tests/test_jit_runtime.py`` checks the imports).

**Idle threads sleep** (``OMP_WAIT_POLICY=PASSIVE`` unless the environment sets it): numba's
OpenMP threading layer otherwise lets a thread that has finished its chunk spin at full speed
until the other chunks end, and again between parallel regions while Python works; in a
worker or the service that CPU belongs to the other processes. Waking a sleeping thread costs
a few tens of µs per parallel region (one per simulation). Measured
(``benchmarks/bench_sim.py``'s integration-step cost, 2 threads): 2.22 → 2.13 µs of CPU per
vehicle and step. Set before numba starts its thread pool (at the first parallel call).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

import numba.core.config as numba_config

SIM_ROOT = Path(__file__).resolve().parent


def source_key(root: Path = SIM_ROOT) -> str:
    """16 hex digits of the SHA-256 of every ``*.py`` under ``root`` (relative path and bytes)."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


#: A cache folder of other sources is removed once unused for this long [s] (≈ 15 MB each).
STALE_AFTER_S = 86_400.0


def _prune(base: Path, keep: Path) -> None:
    """Remove the ``sim-*`` folders of other source versions not touched for a day."""
    now = time.time()
    for old in base.glob("sim-*"):
        try:
            if old != keep and old.is_dir() and now - old.stat().st_mtime > STALE_AFTER_S:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            continue


def cache_folder(key: str | None = None) -> Path | None:
    """The cache folder for this version of the sources, or ``None`` if none is writable.

    Creating it (the first run of a new version) removes other versions' folders unused for
    :data:`STALE_AFTER_S`."""
    key = key or source_key()
    user = os.environ.get("NUMBA_CACHE_DIR")
    xdg = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "tireopt" / "numba"
    bases = [Path(user)] if user else [SIM_ROOT / "__pycache__", xdg]
    for base in bases:
        folder = base / f"sim-{key}"
        new = not folder.exists()
        if _writable(folder):
            if new:
                _prune(base, folder)
            return folder
    return None


os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
CACHE_FOLDER = cache_folder()
if CACHE_FOLDER is not None:
    numba_config.CACHE_DIR = str(CACHE_FOLDER)
