"""``tireopt simulate`` and ``tireopt catalog omc|cv|maneuvers``."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cli.errors import fail, guarded
from sim.maneuvers.catalogue import DEFAULT_MANEUVERS, MANEUVERS, maneuver_names
from sim.maneuvers.runner import resolve, run_maneuvers
from sim.omc import OMC_CATALOGUE, extract, get_omc, omc_names
from sim.tire.cv_catalogue import CATALOGUE as CV_CATALOGUE
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters


def _split(text: str | None) -> list[str] | None:
    if text is None:
        return None
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        fail("empty list")
    return items


@guarded
def simulate_command(
    tire: Annotated[Path, typer.Option("--tire", help="Tire property file (.tir), all wheels.")],
    vehicle: Annotated[
        Path | None, typer.Option("--vehicle", help="Vehicle JSON (default: mid-size car).")
    ] = None,
    maneuvers: Annotated[
        str | None,
        typer.Option(
            "--maneuvers",
            help=f"Comma-separated maneuvers (default {','.join(DEFAULT_MANEUVERS)}).",
        ),
    ] = None,
    omc: Annotated[
        str | None, typer.Option("--omc", help="Comma-separated OMC (default: all of the set).")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON (SI units).")] = False,
    plots: Annotated[
        Path | None, typer.Option("--plots", help="Directory for the standard plots (PNG).")
    ] = None,
    dt_scale: Annotated[
        float, typer.Option("--dt-scale", help="Factor on every maneuver's step (1 = converged).")
    ] = 1.0,
) -> None:
    """Simulate one tire on the vehicle through the maneuvers and print its OMC."""
    car = VehicleParameters.from_json(vehicle) if vehicle is not None else DEFAULT_VEHICLE
    params = read_tir(tire).to_batch()
    names = _split(maneuvers)
    wanted = _split(omc)
    if wanted is not None:
        wanted = [get_omc(n).name for n in wanted]
        if names is None:
            names = list(dict.fromkeys(get_omc(n).maneuver for n in wanted))
    specs = resolve(names or list(DEFAULT_MANEUVERS))
    run_names = [m.name for m in specs]
    selected = wanted if wanted is not None else omc_names(run_names)
    for n in selected:
        if get_omc(n).maneuver not in run_names:
            fail(f"--omc: '{n}' needs maneuver '{get_omc(n).maneuver}' in --maneuvers")
    if not dt_scale > 0:
        fail(f"--dt-scale: must be > 0 (got {dt_scale})")
    runs = run_maneuvers(params, car, specs, dt_scale=dt_scale)
    values: dict[str, float | None] = {}
    missing: dict[str, str] = {}
    status: dict[str, str] = {}
    for name, run in runs.items():
        status[name] = run.reasons[0] or "ok"
        cols = [n for n in selected if get_omc(n).maneuver == name]
        if not cols:
            continue
        res = extract(run, cols)
        for j, n in enumerate(cols):
            v = float(res.values[0, j])
            values[n] = None if np.isnan(v) else v
            if res.reasons[0, j]:
                missing[n] = str(res.reasons[0, j])
    values = {n: values[n] for n in selected}
    written = []
    if plots is not None:
        # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
        from analysis.maneuver_plots import write_standard_plots

        plots.mkdir(parents=True, exist_ok=True)
        written = write_standard_plots(runs, plots, labels=[tire.stem])
    if as_json:
        units = {n: get_omc(n).unit for n in selected}
        typer.echo(json.dumps({"omc": values, "missing": missing, "status": status,
                               "units": units, "tire": str(tire), "vehicle": car.name},
                              indent=2))  # fmt: skip
        return
    typer.echo(f"tire {tire.name} on '{car.name}', maneuvers: {', '.join(run_names)}")
    for name, st in status.items():
        if st != "ok":
            typer.echo(f"  {name}: {st}")
    width = max(len(n) for n in selected)
    for n in selected:
        d = get_omc(n)
        v = values[n]
        shown = f"{v * d.display_factor:12.4g}" if v is not None else f"{'—':>12}"
        note = f"  ({missing[n]})" if n in missing else ""
        typer.echo(f"  {n:<{width}} {shown} {d.display_unit:<14} {d.maneuver}{note}")
    for p in written:
        typer.echo(f"wrote {p}")


class CatalogKind(StrEnum):
    omc = "omc"
    cv = "cv"
    maneuvers = "maneuvers"


@guarded
def catalog_command(
    kind: Annotated[CatalogKind, typer.Argument(help="Which catalogue: omc, cv or maneuvers.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """List a catalogue: objective maneuver criteria, tire CVs or maneuvers."""
    rows: list[dict] = []
    if kind is CatalogKind.omc:
        for d in OMC_CATALOGUE.values():
            rows.append({"name": d.name, "symbol": d.symbol, "unit": d.unit,
                         "display_unit": d.display_unit, "display_factor": d.display_factor,
                         "maneuver": d.maneuver, "definition": d.definition})  # fmt: skip
    elif kind is CatalogKind.cv:
        for c in CV_CATALOGUE:
            rows.append({"name": c.name, "symbol": c.symbol, "unit": c.unit, "group": c.group,
                         "lb": c.lb, "ub": c.ub, "display_unit": c.display_unit,
                         "display_factor": c.display_factor, "versions": list(c.versions),
                         "description": c.description})  # fmt: skip
    else:
        for name in maneuver_names():
            cls = MANEUVERS[name]
            settings = {
                f: {"default": info.default, "description": info.description}
                for f, info in cls.model_fields.items()
            }
            rows.append({"name": name, "title": cls.title, "standard": cls.standard,
                         "description": (cls.__doc__ or "").strip(), "settings": settings,
                         "omc": omc_names([name])})  # fmt: skip
    if as_json:
        typer.echo(json.dumps(rows, indent=2))
        return
    for r in rows:
        if kind is CatalogKind.omc:
            typer.echo(f"{r['name']:<26} {r['display_unit']:<16} {r['maneuver']:<18} {r['symbol']}")
        elif kind is CatalogKind.cv:
            typer.echo(f"{r['name']:<26} {r['display_unit']:<10} {r['group']:<18} {r['symbol']}")
        else:
            typer.echo(f"{r['name']:<20} {r['standard']}  ({len(r['omc'])} OMC)")
