"""The import contract between the top-level packages (scripts/check_layers.py): the
repository keeps it, and says why each import inside a function is there; the check fails,
naming the file, the line and the edge, when a back-edge is added, at module level or hidden
inside a function."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.paths import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "scripts"))
from check_layers import undeclared_deferred, violations


def test_the_repository_keeps_the_import_contract():
    assert violations(REPO_ROOT) == []
    assert undeclared_deferred(REPO_ROOT) == []


def test_an_import_inside_a_function_needs_its_reason(tmp_path):
    """Without a ``# deferred:`` comment above it in its function, an import inside a
    function is reported with its file and line; with one it is not."""
    (tmp_path / "ga").mkdir()
    (tmp_path / "ga" / "m.py").write_text(
        "def f():\n    import json\n    return json\n\n\n"
        "def g():\n    # deferred: start-up: a reason\n    import json\n    return json\n"
    )
    assert undeclared_deferred(tmp_path) == [
        "ga/m.py:2: import inside a function without a '# deferred:' reason (json)"
    ]


@pytest.mark.parametrize(
    ("package", "line", "edge"),
    [
        ("analysis", "from services.spec import JobSpec", "analysis imports services"),
        ("services", "import worker.app", "services imports worker"),
        ("services", "def f():\n    from cli.main import app\n", "services imports cli"),
        ("api", "from sim.omc import get_omc", "api imports sim"),
        ("sim", "from ga.base import Objective", "sim imports ga"),
    ],
)
def test_a_back_edge_fails_the_check_naming_file_line_and_edge(tmp_path, package, line, edge):
    """The check run over a tree holding only the back-edge (it scans each package's
    folder under the root it is given)."""
    (tmp_path / package).mkdir()
    bad = tmp_path / package / "zz_back_edge.py"
    bad.write_text('"""A back-edge."""\n\n' + line + "\n")
    found = violations(tmp_path)
    lineno = 3 if not line.startswith("def") else 4
    assert len(found) == 1 and found[0].startswith(f"{package}/zz_back_edge.py:{lineno}: {edge} (")


def test_the_script_exits_1_listing_what_it_found(tmp_path):
    (tmp_path / "analysis").mkdir()
    (tmp_path / "analysis" / "bad.py").write_text("import services.spec\n")
    run = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "check_layers.py"),
                          str(tmp_path)], capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 1
    assert run.stdout == "analysis/bad.py:1: analysis imports services (services.spec)\n"
    ok = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "check_layers.py")],
                        capture_output=True, text=True)  # fmt: skip
    assert ok.returncode == 0 and ok.stdout == ""
