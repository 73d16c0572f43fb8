"""The driver interface: :class:`Plan` out, OMC in, :class:`Told` back, exact JSON state
(ADR 0021).

A job is a sequence of *generations*; a generation is a set of designs evaluated by one or
more plans. The first plan of a generation brings its designs; a further plan of the same
generation (``new_generation=False``) asks for more criteria of some of its rows (a
meta-model's check re-simulates the best ones). Whoever runs a driver (the library loop,
the service's coordinator) only evaluates what a plan names and stores what :class:`Told`
says; what the plans mean is the driver's.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Self

import numpy as np


class DriverError(Exception):
    """A job-level error of a driver (an analysis that cannot be computed, a meta-model that
    cannot be fitted): the job ends FAILED with this message."""


@dataclass(frozen=True)
class Plan:
    """What a driver wants evaluated next.

    Attributes
    ----------
    designs:
        (n, d) the generation's designs in the design variables' units (catalogue SI), inside
        the box (the same for every plan of one generation).
    phase, start:
        A composite optimizer's phase and least-squares start (:meth:`ga.base.Optimizer.
        asking`), for the record; ``None`` for a single one.
    rows:
        Rows of the generation to evaluate; ``None``: all.
    criteria:
        Criteria to simulate (the job's OMC names); ``None``: all of them; ``()``: none (the
        rows are the driver's to fill: they are *modeled*).
    step:
        The driver's name for the plan (a row's evaluation scope, shown per generation);
        ``None`` for a plain generation.
    new_generation:
        True for a generation's first plan; False for a further plan over its rows.
    record:
        The generation's record so far (JSON), stored with it; ``None``: none.
    """

    designs: np.ndarray
    phase: str | None = None
    start: int | None = None
    rows: tuple[int, ...] | None = None
    criteria: tuple[str, ...] | None = None
    step: str | None = None
    new_generation: bool = True
    record: dict | None = None

    def selected(self) -> np.ndarray:
        """The indices of :attr:`rows` (all rows when ``None``)."""
        n = len(self.designs)
        return np.arange(n) if self.rows is None else np.asarray(self.rows, dtype=int)


@dataclass(frozen=True)
class Told:
    """What a told plan changes, for the caller to store (arrays over the generation's rows).

    Attributes
    ----------
    closed:
        The generation is complete (its figures below are set); else the driver's next plan
        is over the same rows.
    fitness:
        (n,) the errors the search was told [%] (model-assisted rows: the model's).
    best_error:
        The generation's best *simulated* error [%].
    best_so_far, mutation_rate:
        The run's best told error so far and the GA's mutation rate (``None``: none).
    simulated:
        (n,) bool: rows simulated for every criterion; their ``errors`` are real.
    errors:
        (n,) real errors [%] (meaningful where ``simulated``).
    omc:
        (n, k) the rows' criteria as the driver assembled them from its plans (``None``: as
        evaluated); stored on the ``simulated`` rows.
    modeled:
        (n,) bool: rows the driver's model stood in for (no error of their own).
    meta_error, meta_omc:
        (n,), (n, k) the model's error and criteria of each row (``None``: no model).
    record:
        The generation's record (JSON), replacing the plan's; ``None``: keep it.
    """

    closed: bool = True
    fitness: np.ndarray | None = None
    best_error: float | None = None
    best_so_far: float | None = None
    mutation_rate: float | None = None
    simulated: np.ndarray | None = None
    errors: np.ndarray | None = None
    omc: np.ndarray | None = None
    modeled: np.ndarray | None = None
    meta_error: np.ndarray | None = None
    meta_omc: np.ndarray | None = None
    record: dict | None = None


class JobDriver(ABC):
    """A job as a sequence of plans: :meth:`plan` → evaluate → (:meth:`prepare`) →
    :meth:`tell`, until :attr:`done`; :meth:`state` is exact JSON and
    :func:`driver_from_state` restores it, so a driver restored after any tell continues
    bit-identically."""

    kind: ClassVar[str]

    @abstractmethod
    def plan(self) -> Plan:
        """The next plan to evaluate (the same until it is told)."""

    def prepare(self, omc: np.ndarray) -> Callable[[], Any] | None:
        """Slow work (seconds to minutes: a meta-model fit) that telling ``omc`` needs, as a
        function to run off the caller's thread; its value goes to :meth:`tell`. ``None``:
        none. It may raise :class:`DriverError` (the job fails with its message)."""
        return None

    @abstractmethod
    def tell(self, omc: np.ndarray, prepared: Any = None) -> Told:
        """The last plan's criteria, (len(plan rows), k) in the plan's row order, NaN where
        missing or not asked; ``prepared``: the value of :meth:`prepare`'s function."""

    @property
    @abstractmethod
    def done(self) -> bool:
        """True once the job's result is known."""

    @abstractmethod
    def result(self) -> dict:
        """The job's result (JSON-compatible); only when :attr:`done`."""

    @property
    def stop_reason(self) -> str | None:
        """Why the search ended (the optimizer's stop criterion); ``None``: no search."""
        return None

    def report(self) -> dict:
        """What the driver adds to the job's result at any time (e.g. a meta-model's
        figures); ``{}``: nothing."""
        return {}

    def set_elapsed(self, seconds: float) -> None:  # noqa: B027 - optional, no clock here
        """The job's wall-clock time so far (``max_wall_s`` counts it, evaluations
        included); ignored by drivers without a clock."""

    @abstractmethod
    def state(self) -> dict:
        """Exact JSON-compatible state, ``{"kind": …, …}``."""

    @classmethod
    @abstractmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state`."""


class SearchDriver(JobDriver):
    """A driver around an optimizer (``self.optimizer``, :mod:`ga`): its clock, its stop
    reason and the figures of its last told generation."""

    optimizer: Any

    @property
    def done(self) -> bool:
        return self.optimizer.done

    def set_elapsed(self, seconds: float) -> None:
        self.optimizer.set_elapsed(seconds)

    @property
    def stop_reason(self) -> str | None:
        return self.optimizer.stop_reason

    def figures(self) -> tuple[float | None, float | None]:
        """(best told error so far, mutation rate) of the optimizer's last generation."""
        opt = self.optimizer
        rec = opt.history[-1] if getattr(opt, "history", None) else None
        return (None, None) if rec is None else (rec.best_error, rec.mutation_rate)

    def optimizer_state(self) -> dict:
        """The optimizer's exact state (what :func:`ga.factory.optimizer_from_json` reads)."""
        return {"strategy": self.optimizer.strategy, **self.optimizer.state()}


def json_rows(a: np.ndarray | None) -> list | None:
    """An array as JSON lists, NaN/inf as ``None``."""
    if a is None:
        return None
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        return [float(v) if np.isfinite(v) else None for v in a]
    return [json_rows(r) for r in a]


def array_rows(v: Sequence | None) -> np.ndarray | None:
    """:func:`json_rows` back (``None`` → NaN)."""
    if v is None:
        return None
    return np.array(v, dtype=float)  # None → nan with dtype float
