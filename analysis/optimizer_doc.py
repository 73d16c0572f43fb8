"""Generate ``docs/optimizers.md`` from its template and the strategy registry.

Every strategy's row (what it is, when to use it, its own stop rules) and its settings table
(name, default, limits, description) come from its class and its settings model
(:data:`ga.factory.REGISTRY`), so a new strategy documents itself. Run ``make docs`` or
``python -m analysis.optimizer_doc [docs_dir]``; ``tests/docs/test_optimizer_doc.py`` checks
that the committed file is current.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ga.factory import STRATEGIES, strategy_class
from ga.stopping import describe_settings

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "docs" / "templates" / "optimizers.md.in"
#: How a meta-model can assist, in words (:attr:`ga.base.Optimizer.surrogate_assist`).
ASSIST = {"ranking": "ranks each generation", "jacobian": "supplies Jacobian rows", None: "—"}


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _value(v: object) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_value(x)}" for k, x in v.items()) + "}" if v else "{}"
    return "—" if v is None else str(v)


def _derivative(cls: type) -> str:
    s = cls.settings_type()
    if not s.derivative_tol:
        return "off"
    return f"**on**: {s.derivative_tol:g} % over {s.derivative_window} generations"


def strategy_table() -> str:
    """What each strategy is and when to use it, the default first."""
    rows = ["| strategy | what it is | when | meta-model assistance |", "|---|---|---|---|"]
    for i, name in enumerate(STRATEGIES):
        cls = strategy_class(name)
        label = f"`{name}`" + (" (default)" if i == 0 else "")
        rows.append(f"| {label} | {_cell(cls.summary)} | {_cell(cls.use_when)} | "
                    f"{ASSIST[cls.surrogate_assist]} |")  # fmt: skip
    return "\n".join(rows)


def stop_table() -> str:
    """The derivative criterion's default and each strategy's own stop rules."""
    rows = ["| strategy | derivative criterion by default | its own stop rules (`stop_reason`) |",
            "|---|---|---|"]  # fmt: skip
    for name in STRATEGIES:
        cls = strategy_class(name)
        rows.append(f"| `{name}` | {_derivative(cls)} | {_cell(cls.stop_rules)} |")
    return "\n".join(rows)


def _limits(setting: dict) -> str:
    parts = [f"{sign} {setting[key]:g}" for key, sign in (
        ("minimum", "≥"), ("exclusive_minimum", ">"), ("maximum", "≤"), ("exclusive_maximum", "<"),
    ) if setting[key] is not None]  # fmt: skip
    if setting["choices"]:
        parts.append(" / ".join(f"`{c}`" for c in setting["choices"]))
    return ", ".join(parts) or "—"


def settings_tables() -> str:
    """One table per strategy: every setting with its default, limits and description."""
    parts = []
    for name in STRATEGIES:
        rows = ["| setting | default | limits | description |", "|---|---|---|---|"]
        for s in describe_settings(strategy_class(name).settings_type):
            rows.append(f"| `{s['name']}` | {_cell(_value(s['default']))} | "
                        f"{_cell(_limits(s))} | {_cell(s['description'])} |")  # fmt: skip
        parts.append(f"### `{name}`\n\n" + "\n".join(rows) + "\n")
    return "\n".join(parts)


def render() -> str:
    """The text of ``docs/optimizers.md``."""
    text = TEMPLATE.read_text(encoding="utf-8")
    for key, fill in (("@STRATEGY_TABLE@", strategy_table), ("@STOP_TABLE@", stop_table),
                      ("@SETTINGS_TABLES@", settings_tables)):  # fmt: skip
        text = text.replace(key, fill())
    return text


def write(docs_dir: Path) -> None:
    """Write ``optimizers.md`` into ``docs_dir``."""
    docs_dir.mkdir(parents=True, exist_ok=True)
    (docs_dir / "optimizers.md").write_text(render(), encoding="utf-8")


if __name__ == "__main__":  # pragma: no cover
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "docs")
