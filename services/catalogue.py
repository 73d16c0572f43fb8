"""The catalogues a job spec is validated against, as plain records for the API
(``/v1/catalog/…``): characteristic values, objective maneuver criteria, maneuvers and
optimizer strategies. The API maps them onto its response schemas; this module is where the
service layer reads the libraries' catalogues (``sim``, ``ga``)."""

from __future__ import annotations

import math

from ga.stopping import describe_settings
from services.spec import strategy_catalogue
from sim.maneuvers.catalogue import MANEUVERS
from sim.omc import OMC_CATALOGUE, omc_names
from sim.omc.resolution import resolution_of
from sim.tire.cv_catalogue import CATALOGUE


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def cv_entries() -> list[dict]:
    """Every characteristic value: name, symbol, SI unit, group, description, bounds."""
    return [
        {"name": c.name, "symbol": c.symbol, "unit": c.unit, "group": c.group,
         "description": c.description, "default_bounds": [c.lb, c.ub], "bounds_scale": c.scale,
         "physical_bounds": [_finite(c.physical_lb), _finite(c.physical_ub)]}
        for c in CATALOGUE
    ]  # fmt: skip


def omc_entries() -> list[dict]:
    """Every criterion with its SI unit, maneuver, definition and resolution."""
    return [
        {"name": d.name, "symbol": d.symbol, "unit": d.unit, "maneuver": d.maneuver,
         "definition": d.definition, "resolution_floor": resolution_of(d.name).floor,
         "resolution_basis": resolution_of(d.name).basis}
        for d in OMC_CATALOGUE.values()
    ]  # fmt: skip


def maneuver_entries() -> list[dict]:
    """Every maneuver with its default settings and the criteria it yields."""
    return [
        {"name": n, "title": cls.title, "standard": cls.standard,
         "settings": cls().model_dump(mode="json"), "omc": omc_names([n])}
        for n, cls in MANEUVERS.items()
    ]  # fmt: skip


def optimizer_entries() -> list[dict]:
    """Every registered strategy (:data:`ga.factory.REGISTRY`) with its title and every
    setting (:func:`ga.stopping.describe_settings`)."""
    return [{"strategy": name, "title": title, "settings": describe_settings(model)}
            for name, title, model in strategy_catalogue()]  # fmt: skip
