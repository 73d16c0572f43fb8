"""Extraction of selected OMC from one maneuver run, for all individuals at once."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc.catalogue import MANEUVERS, get_omc, omc_names, validate_omc_names
from sim.omc.table import CriterionTable


@dataclass(frozen=True, eq=False)
class OMCValues:
    """Criteria of ``B`` individuals.

    Attributes
    ----------
    names:
        The ``k`` criteria (columns), catalogue names.
    values:
        ``(B, k)`` float, SI units (see :class:`~sim.omc.definition.OMCDefinition`),
        NaN where missing.
    reasons:
        ``(B, k)`` str, ``""`` where the value is present, otherwise why it is
        missing (``"<name>: <cause>"``, or the run's failure reason).
    """

    names: tuple[str, ...]
    values: np.ndarray
    reasons: np.ndarray

    def __post_init__(self) -> None:
        k = len(self.names)
        if self.values.ndim != 2 or self.values.shape[1] != k:
            raise ValueError(f"values must have shape (B, {k}), got {self.values.shape}")
        if self.reasons.shape != self.values.shape:
            raise ValueError(
                f"reasons shape {self.reasons.shape} differs from values {self.values.shape}"
            )

    @property
    def size(self) -> int:
        """Number of individuals B."""
        return int(self.values.shape[0])

    def index(self, name: str) -> int:
        """Column of criterion ``name`` (``KeyError`` listing the columns if absent)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(
                f"OMC {name!r} not extracted; columns: {', '.join(self.names)}"
            ) from None

    def column(self, name: str) -> np.ndarray:
        """``(B,)`` SI values of ``name``."""
        return self.values[:, self.index(name)]

    def reasons_of(self, name: str) -> np.ndarray:
        """``(B,)`` missing-value reasons of ``name``."""
        return self.reasons[:, self.index(name)]

    def display(self) -> np.ndarray:
        """``(B, k)`` values in the display units of the catalogue."""
        factors = np.array([get_omc(n).display_factor for n in self.names])
        return self.values * factors

    @classmethod
    def concatenate(cls, parts: Iterable[OMCValues]) -> OMCValues:
        """Join the columns of several extractions of the same ``B`` individuals."""
        parts = list(parts)
        if not parts:
            raise ValueError("nothing to concatenate")
        names = tuple(n for p in parts for n in p.names)
        if len(set(names)) != len(names):
            raise ValueError("an OMC appears in more than one part")
        if len({p.size for p in parts}) != 1:
            raise ValueError("parts have different numbers of individuals")
        return cls(
            names,
            np.concatenate([p.values for p in parts], axis=1),
            np.concatenate([p.reasons for p in parts], axis=1),
        )


def extract(run: ManeuverRun, names: Sequence[str] | None = None) -> OMCValues:
    """Extract criteria ``names`` from ``run`` for all its individuals at once.

    Parameters
    ----------
    run:
        Signals of ``B`` individuals of one maneuver (SI, ISO 8855).
    names:
        Catalogue names, all of ``run.maneuver``; ``None``: every criterion of that
        maneuver in catalogue order.

    Returns
    -------
    OMCValues
        ``(B, k)`` SI values and reasons. The maneuver's extractor is called once
        (its criteria share the work). An individual with ``status != 0`` gets NaN
        for every criterion with the run's reason (``"run failed (status s)"`` if
        that is empty); a criterion that cannot be measured is NaN with
        ``"<name>: <cause>"``.

    Raises
    ------
    ValueError
        For an invalid selection, criteria of another maneuver, or a run lacking
        signals/meta or with a malformed time vector. Unknown names raise
        :class:`~sim.omc.catalogue.UnknownOMCError` (also a ``ValueError``).
    """
    if run.maneuver not in MANEUVERS:
        raise ValueError(f"run of unknown maneuver {run.maneuver!r}; known: {', '.join(MANEUVERS)}")
    sel = tuple(omc_names(run.maneuver)) if names is None else validate_omc_names(names)
    defs = [get_omc(n) for n in sel]
    foreign = [d.name for d in defs if d.maneuver != run.maneuver]
    if foreign:
        raise ValueError(
            f"OMC {', '.join(repr(n) for n in foreign)} not defined for a {run.maneuver!r} "
            f"run (they belong to {', '.join(sorted({get_omc(n).maneuver for n in foreign}))})"
        )
    tables: dict[int, CriterionTable] = {}
    for d in defs:  # one call per extractor: its criteria share the work
        if id(d.extractor) not in tables:
            tables[id(d.extractor)] = d.extractor(run)

    b = run.size
    values = np.empty((b, len(sel)))
    reasons = np.empty((b, len(sel)), dtype=object)
    for j, d in enumerate(defs):
        table = tables[id(d.extractor)]
        values[:, j] = table.value(d.name)
        reasons[:, j] = table.reason(d.name)

    status = np.asarray(run.status)
    failed = status != 0
    if np.any(failed):
        run_reason = np.array(list(run.reasons), dtype=object)
        fallback = np.char.add(np.char.add("run failed (status ", status.astype(str)), ")")
        why = np.where(run_reason == "", fallback.astype(object), run_reason)[failed]
        values[failed, :] = np.nan
        reasons[failed, :] = why[:, None]
    return OMCValues(sel, values, reasons.astype(str))
