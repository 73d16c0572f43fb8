"""State names of jobs, generations and individuals, which are terminal, and the one table of
transitions every status change goes through (:func:`move`, :func:`moving`)."""

from __future__ import annotations

from collections.abc import Iterable
from enum import StrEnum


class JobStatus(StrEnum):
    """QUEUED → RUNNING → COMPLETED | FAILED; QUEUED/RUNNING → CANCELLING → CANCELLED."""

    QUEUED = "QUEUED"
    RUNNING = "RUNNING"
    CANCELLING = "CANCELLING"
    COMPLETED = "COMPLETED"
    FAILED = "FAILED"
    CANCELLED = "CANCELLED"


class GenerationStatus(StrEnum):
    EVALUATING = "EVALUATING"
    EVALUATED = "EVALUATED"


class IndividualStatus(StrEnum):
    """PENDING → LEASED → DONE | INVALID (diverged/infeasible: penalty error) | ABANDONED.

    ABANDONED rows belong to a FAILED job: their batch raised, or got no result, in every
    attempt (or another batch of the job did); they carry the cause and no error value.

    A job whose driver has a model (:mod:`analysis.drivers.surrogate`) also has rows the
    model stood in for: ``MODELED`` (final; ``meta_error`` set, ``error`` None, ``omc`` holds
    only the criteria the simulator gave), and rows a further plan of their generation
    evaluates again for more criteria (DONE/MODELED → PENDING in the plan's ``scope``).
    """

    PENDING = "PENDING"
    LEASED = "LEASED"
    DONE = "DONE"
    INVALID = "INVALID"
    ABANDONED = "ABANDONED"
    MODELED = "MODELED"


#: Jobs in these states never change again.
TERMINAL_JOB = frozenset({JobStatus.COMPLETED, JobStatus.FAILED, JobStatus.CANCELLED})
#: Jobs a coordinator works on.
ACTIVE_JOB = frozenset({JobStatus.QUEUED, JobStatus.RUNNING, JobStatus.CANCELLING})
#: Individuals whose result is final (first writer wins).
FINAL_INDIVIDUAL = frozenset(
    {
        IndividualStatus.DONE,
        IndividualStatus.INVALID,
        IndividualStatus.ABANDONED,
        IndividualStatus.MODELED,
    }
)


# ---------------------------------------------------------------------------- transitions
#: Every job status change the service makes: state -> the states it may move to. Every
#: change goes through :func:`move` (ORM rows) or :func:`moving` (SQL updates), which refuse
#: anything else (``tests/services/test_states.py`` enumerates the table).
JOB_TRANSITIONS: dict[JobStatus, frozenset[JobStatus]] = {
    JobStatus.QUEUED: frozenset({JobStatus.RUNNING, JobStatus.CANCELLING, JobStatus.FAILED}),
    JobStatus.RUNNING: frozenset({JobStatus.COMPLETED, JobStatus.CANCELLING, JobStatus.FAILED}),
    JobStatus.CANCELLING: frozenset({JobStatus.CANCELLED, JobStatus.FAILED}),
    JobStatus.COMPLETED: frozenset(),
    JobStatus.FAILED: frozenset(),
    JobStatus.CANCELLED: frozenset(),
}
#: The same for individuals. PENDING → DONE/INVALID: a late result of an expired lease
#: whose row was re-opened is still the first writer. DONE/MODELED/INVALID → PENDING: a
#: further plan of the row's generation evaluates it for more criteria. DONE → MODELED: the
#: driver's model stood in for a partially simulated row. ABANDONED is final: a failed
#: job's row never becomes a result.
INDIVIDUAL_TRANSITIONS: dict[IndividualStatus, frozenset[IndividualStatus]] = {
    IndividualStatus.PENDING: frozenset({IndividualStatus.LEASED, IndividualStatus.DONE,
                                         IndividualStatus.INVALID,
                                         IndividualStatus.ABANDONED}),
    IndividualStatus.LEASED: frozenset({IndividualStatus.DONE, IndividualStatus.INVALID,
                                        IndividualStatus.PENDING,
                                        IndividualStatus.ABANDONED}),
    IndividualStatus.DONE: frozenset({IndividualStatus.MODELED, IndividualStatus.PENDING}),
    IndividualStatus.MODELED: frozenset({IndividualStatus.PENDING}),
    IndividualStatus.INVALID: frozenset({IndividualStatus.PENDING}),
    IndividualStatus.ABANDONED: frozenset(),
}  # fmt: skip
#: A generation is asked (EVALUATING) and closed once every row is final (EVALUATED).
GENERATION_TRANSITIONS: dict[GenerationStatus, frozenset[GenerationStatus]] = {
    GenerationStatus.EVALUATING: frozenset({GenerationStatus.EVALUATED}),
    GenerationStatus.EVALUATED: frozenset(),
}
#: The states a row is created in.
INITIAL_JOB = frozenset({JobStatus.QUEUED})
INITIAL_INDIVIDUAL = frozenset({IndividualStatus.PENDING, IndividualStatus.MODELED})


class IllegalTransitionError(RuntimeError):
    """A status change the transition tables do not allow (a bug, never user input)."""


def _table(new: StrEnum) -> dict:
    if isinstance(new, JobStatus):
        return JOB_TRANSITIONS
    if isinstance(new, IndividualStatus):
        return INDIVIDUAL_TRANSITIONS
    if isinstance(new, GenerationStatus):
        return GENERATION_TRANSITIONS
    raise TypeError(f"not a job, generation or individual status: {new!r}")


def check_move(old: StrEnum | str, new: StrEnum) -> None:
    """Raise :class:`IllegalTransitionError` unless ``old → new`` is in the table (staying in
    the same state is no change and always allowed)."""
    table = _table(new)
    old = type(new)(old)
    if old != new and new not in table[old]:
        raise IllegalTransitionError(f"{type(new).__name__}: {old} -> {new} is not a transition")


def move(row, new: StrEnum) -> None:
    """Set ``row.status`` (an ORM job, generation or individual) to ``new`` through the
    table."""
    check_move(row.status, new)
    row.status = new


def moving(column, old: Iterable[StrEnum], new: StrEnum):
    """The SQL condition ``column IN old`` of an ``UPDATE … SET status = new``, after
    checking each ``old → new`` against the table: the statement changes only rows whose
    status allows it."""
    old = tuple(old)
    for o in old:
        check_move(o, new)
    return column.in_(old)
