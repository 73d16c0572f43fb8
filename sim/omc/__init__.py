"""Objective maneuver criteria (OMC): catalogue and vectorised extraction from time signals.

>>> from sim.omc import extract, omc_names
>>> values = extract(run, omc_names("step_steer"))  # doctest: +SKIP
>>> values.column("step_yaw_gain")  # (B,) [1/s], NaN where missing  # doctest: +SKIP

Values are SI; ``OMCDefinition.display_factor`` converts to the display unit.
"""

from sim.omc.catalogue import (
    MANEUVERS,
    OMC_CATALOGUE,
    UnknownOMCError,
    get_omc,
    omc_names,
    validate_omc_names,
)
from sim.omc.definition import Extractor, OMCDefinition
from sim.omc.extract import OMCValues, extract

__all__ = [
    "MANEUVERS",
    "OMC_CATALOGUE",
    "Extractor",
    "OMCDefinition",
    "OMCValues",
    "UnknownOMCError",
    "extract",
    "get_omc",
    "omc_names",
    "validate_omc_names",
]
