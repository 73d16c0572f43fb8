"""``/v1/catalog/cvs|omc|maneuvers``: the catalogues the job spec is validated against."""

from __future__ import annotations

from fastapi import APIRouter

from api.deps import CurrentUser
from api.responses import UNAUTHORIZED
from api.schemas import CVEntry, ManeuverEntry, OMCEntry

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
        )
        for c in CATALOGUE
    ]


@router.get("/omc", response_model=list[OMCEntry])
def list_omc_route(user: CurrentUser):
    """Every objective maneuver criterion with its SI unit, maneuver and exact definition."""
    from sim.omc import OMC_CATALOGUE

    return [
        OMCEntry(
            name=d.name, symbol=d.symbol, unit=d.unit, maneuver=d.maneuver, definition=d.definition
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
