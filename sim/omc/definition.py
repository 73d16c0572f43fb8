"""One objective maneuver criterion (OMC): what it measures and which extractor computes it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc.checks import check_run, per_row
from sim.omc.table import CriterionTable


@dataclass(frozen=True)
class Extractor:
    """Computes all criteria of one maneuver from a run (the work is shared).

    Attributes
    ----------
    maneuver:
        The maneuver whose runs it reads.
    signals:
        Signal names it needs.
    meta:
        Meta keys it needs.
    row_meta:
        Of ``meta``, those that may differ per individual; a non-finite entry
        makes every criterion of that individual missing.
    compute:
        ``run -> CriterionTable`` (called on a validated run, floating-point
        warnings suppressed).
    """

    maneuver: str
    signals: tuple[str, ...]
    meta: tuple[str, ...]
    row_meta: tuple[str, ...]
    compute: Callable[[ManeuverRun], CriterionTable]

    def __call__(self, run: ManeuverRun) -> CriterionTable:
        """Validate ``run`` (``ValueError`` naming the problem) and compute the criteria."""
        check_run(run, self.maneuver, self.signals, self.meta)
        with np.errstate(all="ignore"):
            table = self.compute(run)
            for key in self.row_meta:
                bad = ~np.isfinite(per_row(run, key))
                table.invalidate(bad, f"meta {key!r} is not finite", override=True)
        return table


@dataclass(frozen=True)
class OMCDefinition:
    """Catalogue entry of one objective maneuver criterion.

    Attributes
    ----------
    name:
        Stable snake_case identifier (API, CLI, GA objectives).
    symbol:
        Typographic symbol, e.g. ``"dβ/da_y"``.
    unit:
        SI unit of the extracted value (``"-"`` dimensionless).
    display_unit:
        Unit shown to users.
    display_factor:
        ``display value = SI value * display_factor`` (e.g. rad -> deg: 180/π).
    maneuver:
        Maneuver the criterion is taken from.
    definition:
        Exact definition: formula, evaluation window/band, filtering, sign
        convention and when the criterion is missing.
    extractor:
        The maneuver's :class:`Extractor` (shared by all of its criteria).
    """

    name: str
    symbol: str
    unit: str
    display_unit: str
    display_factor: float
    maneuver: str
    definition: str
    extractor: Extractor

    def to_display(self, value: float | np.ndarray) -> float | np.ndarray:
        """SI value -> display unit."""
        return value * self.display_factor

    def from_display(self, value: float | np.ndarray) -> float | np.ndarray:
        """Display-unit value -> SI."""
        return value / self.display_factor


def definitions(
    extractor: Extractor,
    entries: tuple[tuple[str, str, str, str, float, str], ...],
) -> tuple[OMCDefinition, ...]:
    """Build the definitions of one maneuver from ``(name, symbol, unit, display_unit,
    display_factor, definition)`` rows, all bound to ``extractor``."""
    return tuple(
        OMCDefinition(name, sym, unit, du, df, extractor.maneuver, text, extractor)
        for name, sym, unit, du, df, text in entries
    )
