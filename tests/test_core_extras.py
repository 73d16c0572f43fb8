"""The core libraries (sim, ga, analysis) install without the service's extras (issue 24,
item 6): every module of them imports in a fresh interpreter in which the ``service`` and
``distributed`` extras' packages cannot be imported, and pyproject's core dependencies are
exactly the scientific stack."""

from __future__ import annotations

import subprocess
import sys
import tomllib

from packaging.requirements import Requirement

from tests.paths import REPO_ROOT

#: Import names of the ``service`` and ``distributed`` extras (and what they bring).
EXTRAS = ("fastapi", "starlette", "uvicorn", "sqlalchemy", "alembic", "pydantic_settings",
          "typer", "rich", "prometheus_client", "celery", "kombu", "redis", "psycopg",
          "httpx")  # fmt: skip

PROBE = f"""
import importlib, importlib.abc, pkgutil, sys
BLOCKED = {EXTRAS!r}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"{{name}} belongs to an extra")
sys.meta_path.insert(0, Block())
import sim, ga, analysis
n = 0
for pkg in (sim, ga, analysis):
    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        if info.name.endswith("__main__"):
            continue
        importlib.import_module(info.name)
        n += 1
print(n)
"""


def test_the_core_imports_without_the_extras():
    run = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                         cwd=REPO_ROOT, timeout=300)  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    assert int(run.stdout.split()[-1]) > 60  # every module of the three packages


def test_the_core_dependencies_are_the_scientific_stack_and_the_extras_the_rest():
    project = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["project"]
    core = {Requirement(r).name for r in project["dependencies"]}
    assert core == {"numpy", "scipy", "numba", "pydantic", "matplotlib", "scikit-learn", "cma"}
    extras = project["optional-dependencies"]
    names = {k: {Requirement(r).name for r in v} for k, v in extras.items()}
    assert {"fastapi", "uvicorn", "sqlalchemy", "alembic", "typer"} <= names["service"]
    assert {"celery", "psycopg"} <= names["distributed"]
