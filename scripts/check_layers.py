"""The import contract between tireopt's top-level packages, checked on the source (AST).

Layers, lowest first; a package may import only the packages listed for it (and itself)::

    sim        the tire/vehicle core                 (nothing of ours)
    ga         the optimizers                        (nothing of ours)
    analysis   studies, validation, reports          sim, ga
    services   jobs, coordinator, executors, store   sim, ga, analysis
    worker     the Celery worker                     services, sim, ga, analysis
    api        the HTTP layer                        services
    cli        the command line, above everything    services, api, worker, analysis, sim, ga

Every import counts, at module level or inside a function (a function-level import hides a
back-edge from a reader, not from this check). And an import inside a function must say why
it is there: a ``# deferred: <reason>`` comment above it in the same function (start-up
time — matplotlib, scikit-learn, celery load only when used, the CLI loads a command's
dependencies only when it runs — or an import cycle). ``tests/``, ``benchmarks/``, ``scripts/``,
``migrations/`` and ``corpus/`` are outside the contract. ``make test`` runs it
(``tests/test_layers.py``), which also checks that it fails when a back-edge is added.

Run: ``python scripts/check_layers.py [ROOT]`` — exit status 1 and one line per violation
(``file:line: analysis imports services (services.spec)``, ``file:line: import inside a
function without a '# deferred:' reason (matplotlib)``).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

#: What each package may import (besides itself).
ALLOWED: dict[str, frozenset[str]] = {
    "sim": frozenset(),
    "ga": frozenset(),
    "analysis": frozenset({"sim", "ga"}),
    "services": frozenset({"sim", "ga", "analysis"}),
    "worker": frozenset({"services", "sim", "ga", "analysis"}),
    "api": frozenset({"services"}),
    "cli": frozenset({"services", "api", "worker", "analysis", "sim", "ga"}),
}


def _imported(node: ast.AST) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
        return [node.module]
    return []


def violations(root: Path) -> list[str]:
    """``file:line: A imports B (module)`` for every import that breaks :data:`ALLOWED`."""
    out = []
    for package, allowed in ALLOWED.items():
        for path in sorted((root / package).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
            for node in ast.walk(tree):
                for module in _imported(node):
                    top = module.split(".")[0]
                    if top in ALLOWED and top != package and top not in allowed:
                        rel = path.relative_to(root)
                        out.append(f"{rel}:{node.lineno}: {package} imports {top} ({module})")
    return out


def undeclared_deferred(root: Path) -> list[str]:
    """``file:line: …`` for every import inside a function with no ``# deferred:`` comment
    above it in that function."""
    out = []
    for package in ALLOWED:
        for path in sorted((root / package).rglob("*.py")):
            text = path.read_text(encoding="utf-8")
            lines = text.splitlines()
            for fn in ast.walk(ast.parse(text, str(path))):
                if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                    continue
                inner = {n for f in ast.walk(fn) if f is not fn
                         and isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef)
                         for n in ast.walk(f)}  # fmt: skip
                for node in ast.walk(fn):
                    if node in inner or not isinstance(node, ast.Import | ast.ImportFrom):
                        continue
                    above = lines[fn.lineno - 1 : node.lineno - 1]
                    if not any(x.strip().startswith("# deferred:") for x in above):
                        what = ", ".join(_imported(node)) or "a relative import"
                        out.append(f"{path.relative_to(root)}:{node.lineno}: import inside a "
                                   f"function without a '# deferred:' reason ({what})")  # fmt: skip
    return out


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parents[1]
    found = violations(root) + undeclared_deferred(root)
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv))
