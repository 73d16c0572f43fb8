"""Issue 24's boundary: what a meta-model-assisted job's steps are is known only to its driver
(``analysis/drivers/surrogate.py``), its schema (``services/spec.py``'s ``SurrogateSpec``,
``api/schemas.py``'s field descriptions) and the UI; the coordinator, the row store, the
executors, the worker, the CLI and the rest of the library run plans without naming one.

The check reads every module's AST: no import of the step constants, and no step name as a
string in a comparison (``phase == "check"``, ``scope in ("partial", …)``). It is shown to
fail on a module that does either."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from analysis.drivers import surrogate

ROOT = Path(__file__).resolve().parents[1]
#: The modules allowed to name the steps.
ALLOWED = {"analysis/drivers/surrogate.py", "services/spec.py", "api/schemas.py"}
LAYERS = ("services", "api", "worker", "cli", "analysis", "ga", "sim")
CONSTANTS = ("DOE", "PARTIAL", "MODELED", "CHECK", "FALLBACK", "REAL", "JACOBIAN")
STEPS = {getattr(surrogate, c) for c in CONSTANTS} - {"real", "jacobian"} | {
    "jacobian-model",
    "jacobian-real",
}  # "real"/"jacobian" are also ga's phase words


def _literals(node: ast.AST) -> list[str]:
    out = []
    for n in ast.walk(node):
        if isinstance(n, ast.Constant) and isinstance(n.value, str):
            out.append(n.value)
    return out


def violations(path: str, text: str) -> list[str]:
    """``path:line: what`` for every naming of a step in ``text`` (a module's source)."""
    out = []
    for n in ast.walk(ast.parse(text)):
        if isinstance(n, ast.ImportFrom) and n.module == "analysis.drivers.surrogate":
            named = [a.name for a in n.names if a.name in CONSTANTS]
            if named:
                out.append(f"{path}:{n.lineno}: imports {', '.join(named)}")
        if isinstance(n, ast.Attribute) and n.attr in CONSTANTS and isinstance(
                n.value, ast.Name) and n.value.id in ("sg", "surrogate"):  # fmt: skip
            out.append(f"{path}:{n.lineno}: {n.value.id}.{n.attr}")
        if isinstance(n, ast.Compare):
            named = [v for side in (n.left, *n.comparators) for v in _literals(side) if v in STEPS]
            if named:
                out.append(f"{path}:{n.lineno}: compares with '{named[0]}'")
    return out


def test_no_module_outside_the_driver_names_a_step():
    found = []
    for layer in LAYERS:
        for p in sorted((ROOT / layer).rglob("*.py")):
            rel = p.relative_to(ROOT).as_posix()
            if rel not in ALLOWED:
                found += violations(rel, p.read_text(encoding="utf-8"))
    assert not found, "\n".join(found)


@pytest.mark.parametrize("source, what", [
    ("from analysis.drivers.surrogate import CHECK\n", "imports CHECK"),
    ("def f(gen):\n    return gen.surrogate['phase'] == 'check'\n", "compares with 'check'"),
    ("def f(r):\n    return r.scope in ('partial', None)\n", "compares with 'partial'"),
    ("from analysis.drivers import surrogate as sg\nx = sg.FALLBACK\n", "sg.FALLBACK"),
])  # fmt: skip
def test_the_check_fails_on_a_module_that_names_one(source, what):
    found = violations("services/coordinator/loop.py", source)
    assert len(found) == 1 and found[0].startswith("services/coordinator/loop.py:")
    assert found[0].endswith(what)
