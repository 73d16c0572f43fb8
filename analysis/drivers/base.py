"""The driver interface: :class:`Plan` out, OMC in, exact JSON state (ADR 0021)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Self

import numpy as np


@dataclass(frozen=True)
class Plan:
    """One generation a driver wants evaluated.

    Attributes
    ----------
    designs:
        (n, d) design vectors in the design variables' units (catalogue SI), inside the box.
    phase, start:
        What the generation is, for the record (a composite optimizer's phase and
        least-squares start, :meth:`ga.base.Optimizer.asking`); ``None`` for a single one.
    """

    designs: np.ndarray
    phase: str | None = None
    start: int | None = None


class JobDriver(ABC):
    """A job as a sequence of plans: :meth:`plan` → evaluate → :meth:`tell`, until
    :attr:`done`; :meth:`state` is exact JSON and :func:`driver_from_state` restores it, so
    a driver restored after any tell continues bit-identically."""

    kind: ClassVar[str]

    @abstractmethod
    def plan(self) -> Plan:
        """The next generation to evaluate (the same until it is told)."""

    @abstractmethod
    def tell(self, omc: np.ndarray) -> None:
        """The last plan's criteria, (n, k) in the plan's row order; NaN where missing."""

    @property
    @abstractmethod
    def done(self) -> bool:
        """True once the job's result is known."""

    @abstractmethod
    def result(self) -> dict:
        """The job's result (JSON-compatible); only when :attr:`done`."""

    @abstractmethod
    def state(self) -> dict:
        """Exact JSON-compatible state, ``{"kind": …, …}``."""

    @classmethod
    @abstractmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state`."""
