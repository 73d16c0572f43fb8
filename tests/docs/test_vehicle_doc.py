"""docs/maneuvers.md is generated from the maneuver and OMC catalogues and must be current."""

from __future__ import annotations

from analysis.vehicle_doc import render
from sim.maneuvers.catalogue import MANEUVERS
from sim.omc import OMC_CATALOGUE
from tests.paths import REPO_ROOT


def test_committed_maneuver_doc_matches_the_catalogues():
    committed = (REPO_ROOT / "docs" / "maneuvers.md").read_text(encoding="utf-8")
    assert committed == render(), "docs/maneuvers.md is stale: run `make docs`"
    for name, cls in MANEUVERS.items():
        assert f"### `{name}`" in committed
        for field in cls.model_fields:
            assert f"| `{field}` |" in committed
    for name in OMC_CATALOGUE:
        assert f"| `{name}` |" in committed
    assert len(OMC_CATALOGUE) >= 25


def test_convergence_study_is_committed_and_meets_the_rule():
    text = (REPO_ROOT / "docs" / "vehicle-convergence.md").read_text(encoding="utf-8")
    for name in OMC_CATALOGUE:
        assert f"| `{name}` |" in text, f"{name} missing from the convergence study"
    line = next(x for x in text.splitlines() if x.startswith("**Largest relative change"))
    worst = float(line.split(": ")[1].split("%")[0])
    assert worst < 0.5
