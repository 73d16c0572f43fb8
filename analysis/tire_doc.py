"""Generate ``docs/tire.md`` (from ``docs/templates/tire.md.in`` and the CV catalogue) and its plot.

Run ``make docs`` or ``python -m analysis.tire_doc [docs_dir]``. The CV table is rendered from
:data:`sim.tire.cv_catalogue.CATALOGUE` itself, so the documentation cannot drift from the code
(``tests/docs/test_tire_doc.py`` checks that the committed file is current).
"""

from __future__ import annotations

import sys
from pathlib import Path

from analysis.tire_curves import plot_pure_curves, pure_curves
from sim.tire import cv_catalogue as cat
from sim.tire.tir_io import read_tir

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "docs" / "templates" / "tire.md.in"
SAMPLE_TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"


def _fmt(value: float) -> str:
    return f"{value:.4g}"


def cv_intro() -> str:
    """Reference conditions of the catalogue, from its module constants."""
    return (
        f"{len(cat.CATALOGUE)} CVs in {len(cat.GROUPS)} groups. Reference conditions: the base "
        f"tire's FNOMIN and a second load of {cat.SECOND_LOAD_FACTOR:g}·FNOMIN (second-load CVs "
        "are ratios value(Fz2)/value(FNOMIN)), γ = 0, p = NOMPRES, Vx = LONGVL, pure slip unless "
        f"stated; lateral limit force at {cat.ALPHA_LIMIT_FACTOR:g}× the peak slip angle, "
        "longitudinal at κ = "
        f"{cat.KAPPA_LIMIT:g}; camber CVs at γ = {_fmt(cat.GAMMA_REF / cat._DEG)}°; pressure CVs "
        f"for +{cat.PRESSURE_STEP:.0%} NOMPRES. `cv_to_mf` writes the listed MF coefficients on "
        "top of a base tire (everything else is inherited); `mf_to_cv` reads the same CVs off any "
        "parameter set. Bounds are the GA defaults for passenger-car tires, in display units."
    )


def cv_table() -> str:
    """Markdown table of the catalogue."""
    head = (
        "| name | symbol | group | unit | default bounds | MF 6.x parameters | MF 5.2 parameters "
        "| description |\n|---|---|---|---|---|---|---|---|"
    )
    rows = []
    for cv in cat.CATALOGUE:
        lo, hi = sorted((cv.to_display(cv.lb), cv.to_display(cv.ub)))
        p6 = ", ".join(cv.parameters("6.1")) if cv.realisable("6.1") else "—"
        p52 = ", ".join(cv.parameters("5.2")) if cv.realisable("5.2") else "— (not in MF 5.2)"
        desc = cv.description.replace("|", "\\|").replace("\n", " ")
        rows.append(
            f"| `{cv.name}` | {cv.symbol} | {cv.group} | {cv.display_unit} | "
            f"{_fmt(lo)} … {_fmt(hi)} | {p6} | {p52} | {desc} |"
        )
    return "\n".join([head, *rows])


def render() -> str:
    """The text of ``docs/tire.md``."""
    text = TEMPLATE.read_text(encoding="utf-8")
    return text.replace("@CV_INTRO@", cv_intro()).replace("@CV_TABLE@", cv_table())


def write(docs_dir: Path) -> None:
    """Write ``tire.md`` and ``img/tire_curves_mf61.png`` into ``docs_dir``."""

    docs_dir.mkdir(parents=True, exist_ok=True)
    (docs_dir / "tire.md").write_text(render(), encoding="utf-8")
    tire = read_tir(SAMPLE_TIRE)
    fz0 = tire.params["FNOMIN"]
    curves = pure_curves(tire.to_batch(), [0.5 * fz0, fz0, 1.5 * fz0])
    plot_pure_curves(
        {"MF 6.1 sample": curves},
        docs_dir / "img" / "tire_curves_mf61.png",
        title="MagicFormula61_Paramerters.tir: pure-slip curves (ISO-W, γ = 0)",
    )


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "docs")
