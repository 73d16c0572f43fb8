"""docs/tire.md is generated from the CV catalogue and must be current."""

from __future__ import annotations

from analysis.tire_doc import render
from sim.tire.cv_catalogue import CATALOGUE
from tests.paths import REPO_ROOT


def test_committed_tire_doc_matches_the_catalogue():
    committed = (REPO_ROOT / "docs" / "tire.md").read_text(encoding="utf-8")
    assert committed == render(), "docs/tire.md is stale: run `make docs`"
    for cv in CATALOGUE:
        assert f"| `{cv.name}` |" in committed


def test_curve_plot_is_committed():
    png = REPO_ROOT / "docs" / "img" / "tire_curves_mf61.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
