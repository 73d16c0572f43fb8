"""Registry of the objective maneuver criteria (OMC), in a stable order.

Order: maneuvers as in :data:`MANEUVERS`, criteria within a maneuver as defined in
its module. Names are stable identifiers (API, CLI, GA objectives).
"""

from __future__ import annotations

from collections.abc import Iterable

from sim.omc import (
    braking_in_turn,
    frequency_response,
    ramp_steer,
    single_sine,
    step_steer,
    straight_braking,
    straight_running,
    weave,
)
from sim.omc.definition import OMCDefinition

_MODULES = (
    ramp_steer,
    step_steer,
    single_sine,
    frequency_response,
    straight_braking,
    braking_in_turn,
    straight_running,
    weave,
)

#: Maneuvers with criteria, in catalogue order.
MANEUVERS: tuple[str, ...] = tuple(m.MANEUVER for m in _MODULES)

#: Every criterion by name, in catalogue order.
OMC_CATALOGUE: dict[str, OMCDefinition] = {d.name: d for m in _MODULES for d in m.DEFINITIONS}


class UnknownOMCError(KeyError, ValueError):
    """An OMC or maneuver name that is not in the catalogue (a ``KeyError`` and a
    ``ValueError``); the message lists the known names."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def _unknown(what: str, names: Iterable[str], known: Iterable[str]) -> UnknownOMCError:
    bad = ", ".join(repr(n) for n in names)
    return UnknownOMCError(f"unknown {what} {bad}; known: {', '.join(known)}")


def get_omc(name: str) -> OMCDefinition:
    """The catalogue entry ``name``.

    Raises
    ------
    UnknownOMCError
        (``KeyError`` and ``ValueError``) listing the known names.
    """
    try:
        return OMC_CATALOGUE[name]
    except (KeyError, TypeError):
        raise _unknown("OMC", [name], OMC_CATALOGUE) from None


def omc_names(maneuvers: str | Iterable[str] | None = None) -> list[str]:
    """Names of all criteria, or of those of ``maneuvers`` (one name or several), in
    catalogue order.

    Raises
    ------
    UnknownOMCError
        For an unknown maneuver, listing the known maneuvers.
    """
    if maneuvers is None:
        return list(OMC_CATALOGUE)
    wanted = {maneuvers} if isinstance(maneuvers, str) else set(maneuvers)
    bad = sorted(wanted - set(MANEUVERS))
    if bad:
        raise _unknown("maneuver", bad, MANEUVERS)
    return [n for n, d in OMC_CATALOGUE.items() if d.maneuver in wanted]


def signals_needed(maneuver: str) -> tuple[str, ...]:
    """The signals the criteria of ``maneuver`` are computed from (its extractor's; empty for
    a maneuver without criteria): what a run needs to record for them and nothing more."""
    for m in _MODULES:
        if maneuver == m.MANEUVER:
            return tuple(m.EXTRACTOR.signals)
    return ()


def validate_omc_names(names: Iterable[str]) -> tuple[str, ...]:
    """Check a selection of criteria and return it as a tuple (order kept).

    Raises
    ------
    ValueError
        If ``names`` is a single string or empty, or a name is repeated.
    UnknownOMCError
        Naming every unknown entry and listing the known names.
    """
    if isinstance(names, str):
        raise ValueError(f"OMC selection must be a sequence of names, not the string {names!r}")
    sel = tuple(names)
    if not sel:
        raise ValueError("the OMC selection is empty")
    bad = [n for n in sel if not isinstance(n, str) or n not in OMC_CATALOGUE]
    if bad:
        raise _unknown("OMC", bad, OMC_CATALOGUE)
    seen: set[str] = set()
    for n in sel:
        if n in seen:
            raise ValueError(f"OMC {n!r} is selected twice")
        seen.add(n)
    return sel
