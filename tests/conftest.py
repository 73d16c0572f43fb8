"""Session checks: the shared reference data must be present (a missing input is a failure)."""

from __future__ import annotations

import pytest

from tests.paths import ALL_TIRS, MFEVAL_REFERENCE

pytest_plugins = ["tests.infra.fixtures"]


def pytest_sessionstart(session: pytest.Session) -> None:
    missing = [p for p in (*ALL_TIRS, MFEVAL_REFERENCE) if not p.exists()]
    if missing:
        raise pytest.UsageError(
            f"shared test data missing: {missing[0]} (expected ../shared beside the repository)"
        )
