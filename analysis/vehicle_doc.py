"""Generate ``docs/maneuvers.md`` from its template and the maneuver and OMC catalogues.

Run ``make docs`` or ``python -m analysis.vehicle_doc [docs_dir]``;
``tests/docs/test_vehicle_doc.py`` checks that the committed file is current.
"""

from __future__ import annotations

import sys
from pathlib import Path

from sim.maneuvers.catalogue import DEFAULT_MANEUVERS, MANEUVERS
from sim.omc import OMC_CATALOGUE, omc_names
from sim.omc.resolution import REPEATABILITY, resolution_of

REPO = Path(__file__).resolve().parents[1]
TEMPLATE = REPO / "docs" / "templates" / "maneuvers.md.in"


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def maneuver_tables() -> str:
    """One section per maneuver: standard, description, settings with defaults, its OMC."""
    parts = []
    for name, cls in MANEUVERS.items():
        default = " (in the default set)" if name in DEFAULT_MANEUVERS else ""
        rows = ["| setting | default | description |", "|---|---|---|"]
        for field, info in cls.model_fields.items():
            value = "—" if info.default is None else f"{info.default:g}"
            rows.append(f"| `{field}` | {value} | {_cell(info.description)} |")
        omc = ", ".join(f"`{n}`" for n in omc_names([name]))
        doc = " ".join((cls.__doc__ or "").split())
        parts.append(
            f"### `{name}` — {cls.title}{default}\n\n{doc} Standard: {cls.standard}.\n\n"
            + "\n".join(rows)
            + f"\n\nOMC: {omc}\n"
        )
    return "\n".join(parts)


def omc_table() -> str:
    """Markdown table of every OMC."""

    rows = [
        f"{len(OMC_CATALOGUE)} criteria. *Resolution*: the smallest difference that matters, "
        f"max({REPEATABILITY:.0%} · |value|, floor), the floor in the display unit and how it "
        "follows from the ISO 15037-1 transducer errors (`sim/omc/resolution.py`, ADR 0018).\n",
        "| name | symbol | unit (display) | maneuver | definition | resolution floor |",
        "|---|---|---|---|---|---|",
    ]
    for d in OMC_CATALOGUE.values():
        r = resolution_of(d.name)
        floor = f"{d.to_display(r.floor):.3g} {d.display_unit}" if r.floor > 1e-6 else "–"
        rows.append(
            f"| `{d.name}` | {_cell(d.symbol)} | {_cell(d.display_unit)} | {d.maneuver} | "
            f"{_cell(d.definition)} | {_cell(floor)}: {_cell(r.basis)} |"
        )
    return "\n".join(rows)


def render() -> str:
    """The text of ``docs/maneuvers.md``."""
    text = TEMPLATE.read_text(encoding="utf-8")
    return text.replace("@MANEUVER_TABLES@", maneuver_tables()).replace("@OMC_TABLE@", omc_table())


def write(docs_dir: Path) -> None:
    """Write ``maneuvers.md`` into ``docs_dir``."""
    docs_dir.mkdir(parents=True, exist_ok=True)
    (docs_dir / "maneuvers.md").write_text(render(), encoding="utf-8")


if __name__ == "__main__":  # pragma: no cover
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "docs")
