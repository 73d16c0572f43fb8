"""docs/optimizers.md is generated from the strategy registry and must be current."""

from __future__ import annotations

from analysis.optimizer_doc import render
from ga.factory import STRATEGIES, strategy_class
from tests.paths import REPO_ROOT


def test_committed_optimizer_doc_matches_the_registry():
    committed = (REPO_ROOT / "docs" / "optimizers.md").read_text(encoding="utf-8")
    assert committed == render(), "docs/optimizers.md is stale: run `make docs`"
    for name in STRATEGIES:
        assert f"### `{name}`" in committed
        assert f"| `{name}` " in committed
        for field in strategy_class(name).settings_type.model_fields:
            assert f"| `{field}` |" in committed, (name, field)
