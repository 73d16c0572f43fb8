"""``/v1/catalog/cvs|omc|maneuvers|optimizers``: the catalogues the job spec is validated
against."""

from __future__ import annotations

import math

from fastapi import APIRouter

from api.deps import CurrentUser
from api.responses import UNAUTHORIZED
from api.schemas import CVEntry, ManeuverEntry, OMCEntry, OptimizerEntry, SettingEntry

router = APIRouter(prefix="/v1/catalog", tags=["catalog"], responses=UNAUTHORIZED)


@router.get("/cvs", response_model=list[CVEntry])
def list_cvs_route(user: CurrentUser):
    """Every characteristic value: name, symbol, SI unit, group, description, default bounds."""
    from sim.tire.cv_catalogue import CATALOGUE

    return [
        CVEntry(
            name=c.name,
            symbol=c.symbol,
            unit=c.unit,
            group=c.group,
            description=c.description,
            default_bounds=[c.lb, c.ub],
            bounds_scale=c.scale,
            physical_bounds=[_finite(c.physical_lb), _finite(c.physical_ub)],
        )
        for c in CATALOGUE
    ]


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


@router.get("/omc", response_model=list[OMCEntry])
def list_omc_route(user: CurrentUser):
    """Every objective maneuver criterion with its SI unit, maneuver and exact definition."""
    from sim.omc import OMC_CATALOGUE
    from sim.omc.resolution import resolution_of

    return [
        OMCEntry(
            name=d.name,
            symbol=d.symbol,
            unit=d.unit,
            maneuver=d.maneuver,
            definition=d.definition,
            resolution_floor=resolution_of(d.name).floor,
            resolution_basis=resolution_of(d.name).basis,
        )
        for d in OMC_CATALOGUE.values()
    ]


@router.get("/maneuvers", response_model=list[ManeuverEntry])
def list_maneuvers_route(user: CurrentUser):
    """Every maneuver with its default settings and the OMC it yields."""
    from sim.maneuvers.catalogue import MANEUVERS
    from sim.omc import omc_names

    return [
        ManeuverEntry(
            name=n,
            title=cls.title,
            standard=cls.standard,
            settings=cls().model_dump(mode="json"),
            omc=omc_names([n]),
        )
        for n, cls in MANEUVERS.items()
    ]


#: Optimizer strategies of ``optimizer.strategy`` with their settings models and titles:
#: the strategy registry's (:func:`services.spec.strategy_catalogue`).
def _optimizers() -> list[tuple[str, str, type]]:
    from services.spec import strategy_catalogue

    return strategy_catalogue()


def _setting(name: str, prop: dict, default) -> SettingEntry:
    kind = prop.get("type")
    if kind is None:  # Optional[...] fields: anyOf [{type}, {type: null}]
        kinds = [a.get("type") for a in prop.get("anyOf", []) if a.get("type") != "null"]
        kind = kinds[0] if kinds else "string"
        limits = next((a for a in prop.get("anyOf", []) if a.get("type") == kind), {})
    else:
        limits = prop
    return SettingEntry(
        name=name, type=kind, default=default, minimum=limits.get("minimum"),
        maximum=limits.get("maximum"), exclusive_minimum=limits.get("exclusiveMinimum"),
        exclusive_maximum=limits.get("exclusiveMaximum"), choices=limits.get("enum"),
        description=prop.get("description", ""),
    )  # fmt: skip


@router.get("/optimizers", response_model=list[OptimizerEntry])
def list_optimizers_route(user: CurrentUser):
    """Every optimizer strategy with its settings: type, default (the method's), limits."""
    out = []
    for strategy, title, model in _optimizers():
        schema = model.model_json_schema()
        defaults = model().model_dump(mode="json")
        settings = [_setting(n, p, defaults.get(n)) for n, p in schema["properties"].items()]
        out.append(OptimizerEntry(strategy=strategy, title=title, settings=settings))
    return out
