"""State names of jobs, generations and individuals, and which are terminal."""

from __future__ import annotations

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

    A surrogate-assisted job (:mod:`services.coordinator.surrogate`) also has rows the
    meta-model stood in for: ``MODELED`` (final; ``meta_error`` set, ``error`` None, ``omc``
    holds only the criteria the simulator gave), and rows whose partial evaluation is followed
    by a full one (DONE with ``scope='partial'`` → PENDING with ``scope`` None).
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
