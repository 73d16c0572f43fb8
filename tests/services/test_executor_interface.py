"""One Executor contract (issue 24, item 3): the coordinator uses only the interface's
methods and the lease owner — no property that tells it which backend it drives — and each
executor states its dispatch lease itself (local: starts now, attempt counted; queues: leased
to the queue, the worker claims). The behaviour over every backend is the contract suite,
``tests/distributed/test_contract.py``."""

from __future__ import annotations

import ast
from datetime import UTC, datetime, timedelta

from services.config import Settings
from services.executors import LocalExecutor
from services.executors.base import Executor
from services.executors.celery import CeleryExecutor
from services.results_store import QUEUE_OWNER
from tests.paths import REPO_ROOT

#: What the coordinator may use of an executor.
INTERFACE = {"slots", "submit", "completed", "wait", "close", "lease", "take_over", "owner"}


def _used_on_executors(path) -> set[str]:
    """Attributes read on ``self.executor`` or on a local bound to it in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    aliases = {"executor"}
    for node in ast.walk(tree):  # ex = self.executor
        if (isinstance(node, ast.Assign) and isinstance(node.value, ast.Attribute)
                and node.value.attr == "executor"):  # fmt: skip
            aliases |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            v = node.value
            if ((isinstance(v, ast.Attribute) and v.attr == "executor")
                    or (isinstance(v, ast.Name) and v.id in aliases)):  # fmt: skip
                used.add(node.attr)
    return used


def test_the_coordinator_reads_only_the_interface():
    used = set()
    for path in sorted((REPO_ROOT / "services" / "coordinator").glob("*.py")):
        used |= _used_on_executors(path)
    assert used and used <= INTERFACE, used - INTERFACE
    public = {n for n in vars(Executor) if not n.startswith("_")}
    assert public <= INTERFACE, public - INTERFACE  # no flags on the interface itself


def test_each_executor_states_its_dispatch_lease():
    settings = Settings(database_url="sqlite://", lease_s=60.0, queue_lease_s=900.0)
    now = datetime(2026, 12, 25, tzinfo=UTC)
    local = LocalExecutor(1)
    try:
        lease = local.lease(now, settings)
    finally:
        local.close()
    assert lease["lease_owner"] == local.owner and local.owner.startswith("local-")
    assert lease["lease_expires_at"] == now + timedelta(seconds=60.0)
    assert lease["started_at"] == now and "attempt" in lease  # the attempt counts now
    queued = CeleryExecutor.lease(object.__new__(CeleryExecutor), now, settings)
    assert queued == {"lease_owner": QUEUE_OWNER,
                      "lease_expires_at": now + timedelta(seconds=900.0)}  # fmt: skip
