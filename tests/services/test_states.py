"""The job, generation and individual state machines (services.states): the transition
tables are complete and consistent with the terminal sets, every status change in the
service goes through them (an AST check over the source), and an illegal change is refused
naming it."""

from __future__ import annotations

import ast
import itertools
from types import SimpleNamespace

import pytest
from sqlalchemy import column

from services.states import (
    FINAL_INDIVIDUAL,
    GENERATION_TRANSITIONS,
    INDIVIDUAL_TRANSITIONS,
    INITIAL_INDIVIDUAL,
    INITIAL_JOB,
    JOB_TRANSITIONS,
    TERMINAL_JOB,
    GenerationStatus,
    IllegalTransitionError,
    IndividualStatus,
    JobStatus,
    check_move,
    move,
    moving,
)
from tests.paths import REPO_ROOT

TABLES = [(JobStatus, JOB_TRANSITIONS), (IndividualStatus, INDIVIDUAL_TRANSITIONS),
          (GenerationStatus, GENERATION_TRANSITIONS)]  # fmt: skip


def _reachable(table: dict, start) -> set:
    seen, todo = set(start), list(start)
    while todo:
        for nxt in table[todo.pop()]:
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


@pytest.mark.parametrize(("enum", "table"), TABLES)
def test_every_pair_is_allowed_exactly_when_the_table_says(enum, table):
    assert set(table) == set(enum)
    for a, b in itertools.product(enum, enum):
        if a == b or b in table[a]:
            check_move(a, b)
        else:
            with pytest.raises(IllegalTransitionError, match=f"{a} -> {b} is not a transition"):
                check_move(a, b)


def test_the_tables_agree_with_the_terminal_sets_and_the_documented_machine():
    """Job: QUEUED → RUNNING → COMPLETED | FAILED; QUEUED/RUNNING → CANCELLING → CANCELLED
    (states.JobStatus); exactly the terminal states have no way out, and every state is
    reachable from creation. Individuals: ABANDONED is the only dead end (a failed job's row
    never becomes a result); every final state is reachable from creation."""
    J = JobStatus
    for a, b in [(J.QUEUED, J.RUNNING), (J.RUNNING, J.COMPLETED), (J.RUNNING, J.FAILED),
                 (J.QUEUED, J.CANCELLING), (J.RUNNING, J.CANCELLING),
                 (J.CANCELLING, J.CANCELLED)]:  # fmt: skip
        assert b in JOB_TRANSITIONS[a], (a, b)
    assert {s for s, out in JOB_TRANSITIONS.items() if not out} == TERMINAL_JOB
    assert _reachable(JOB_TRANSITIONS, INITIAL_JOB) == set(JobStatus)
    assert all(not (JOB_TRANSITIONS[t]) for t in TERMINAL_JOB)
    assert {s for s, out in INDIVIDUAL_TRANSITIONS.items() if not out} == {
        IndividualStatus.ABANDONED}  # fmt: skip
    assert _reachable(INDIVIDUAL_TRANSITIONS, INITIAL_INDIVIDUAL) == set(IndividualStatus)
    assert IndividualStatus.ABANDONED in FINAL_INDIVIDUAL
    assert IndividualStatus.LEASED not in INDIVIDUAL_TRANSITIONS[IndividualStatus.DONE]


def test_move_and_moving_refuse_an_illegal_change_and_change_nothing():
    job = SimpleNamespace(status=JobStatus.COMPLETED)
    with pytest.raises(IllegalTransitionError, match="JobStatus: COMPLETED -> RUNNING"):
        move(job, JobStatus.RUNNING)
    assert job.status == JobStatus.COMPLETED
    move(SimpleNamespace(status="QUEUED"), JobStatus.RUNNING)  # a stored string is a state
    cond = moving(column("status"), [IndividualStatus.LEASED], IndividualStatus.PENDING)
    assert "IN" in str(cond).upper()
    with pytest.raises(IllegalTransitionError, match="ABANDONED -> PENDING"):
        moving(column("status"), [IndividualStatus.LEASED, IndividualStatus.ABANDONED],
               IndividualStatus.PENDING)  # fmt: skip


def _status_changes(path):
    """(line, how) of every status change in a module: an assignment to ``.status``, or an
    SQL ``.values(status=…)`` — ``moving`` if its statement restricts the rows with
    :func:`moving`, ``per-row`` if the status is a bound parameter and the function checks
    each row with :func:`check_move`, else ``unchecked``."""
    text = path.read_text(encoding="utf-8")
    tree = ast.parse(text)
    parent = {c: n for n in ast.walk(tree) for c in ast.iter_child_nodes(n)}

    def enclosing(node, kind):
        while node in parent and not isinstance(node, kind):
            node = parent[node]
        return node

    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign | ast.AugAssign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Attribute) and t.attr == "status" for t in targets):
                out.append((node.lineno, "assignment"))
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "values"):  # fmt: skip
            kw = next((k for k in node.keywords if k.arg == "status"), None)
            if kw is None:
                continue
            stmt = ast.get_source_segment(text, enclosing(node, ast.stmt)) or ""
            func = ast.get_source_segment(text, enclosing(node, ast.FunctionDef)) or ""
            bound = isinstance(kw.value, ast.Call) and ast.unparse(kw.value.func) == "bindparam"
            how = ("moving" if "moving(" in stmt else
                   "per-row" if bound and "check_move(" in func else "unchecked")  # fmt: skip
            out.append((node.lineno, how))
    return out


def test_every_status_change_in_the_service_goes_through_the_tables():
    """Outside services/states.py nothing assigns ``.status`` directly, and every SQL update
    that sets a status restricts its rows with :func:`moving` (bulk result stores call
    :func:`check_move` per row, and insert rows in their initial states only)."""
    bad, checked = [], 0
    for package in ("services", "worker", "api"):
        for path in sorted((REPO_ROOT / package).rglob("*.py")):
            if path.name == "states.py":
                continue
            for line, how in _status_changes(path):
                checked += how == "moving"
                if how not in ("moving", "per-row"):
                    bad.append(f"{path.relative_to(REPO_ROOT)}:{line}: {how}")
    assert not bad, bad
    assert checked >= 5  # the cancel, the fail, the abandon, the reclaim, the retry
