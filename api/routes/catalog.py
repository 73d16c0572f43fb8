"""``/v1/catalog/cvs|omc|maneuvers|optimizers``: the catalogues the job spec is validated
against."""

from __future__ import annotations

from fastapi import APIRouter

from api.deps import CurrentUser
from api.responses import UNAUTHORIZED
from api.schemas import CVEntry, ManeuverEntry, OMCEntry, OptimizerEntry, SettingEntry
from services.catalogue import cv_entries, maneuver_entries, omc_entries, optimizer_entries

router = APIRouter(prefix="/v1/catalog", tags=["catalog"], responses=UNAUTHORIZED)


@router.get("/cvs", response_model=list[CVEntry])
def list_cvs_route(user: CurrentUser):
    """Every characteristic value: name, symbol, SI unit, group, description, default bounds."""
    return [CVEntry(**e) for e in cv_entries()]


@router.get("/omc", response_model=list[OMCEntry])
def list_omc_route(user: CurrentUser):
    """Every objective maneuver criterion with its SI unit, maneuver and exact definition."""
    return [OMCEntry(**e) for e in omc_entries()]


@router.get("/maneuvers", response_model=list[ManeuverEntry])
def list_maneuvers_route(user: CurrentUser):
    """Every maneuver with its default settings and the OMC it yields."""
    return [ManeuverEntry(**e) for e in maneuver_entries()]


@router.get("/optimizers", response_model=list[OptimizerEntry])
def list_optimizers_route(user: CurrentUser):
    """Every optimizer strategy with its settings: type, default (the method's), limits."""
    return [OptimizerEntry(strategy=e["strategy"], title=e["title"],
                           settings=[SettingEntry(**s) for s in e["settings"]])
            for e in optimizer_entries()]  # fmt: skip
