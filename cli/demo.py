"""``tireopt demo``: what the product does today, on the embedded default.

Reads a shared tire, prints its facts and characteristic values, writes its
pure-slip curves (PNG + CSV) and the CVs (JSON) to ``--out``; then drives the
default car on it through the default maneuver set and writes the OMC
(``omc.json``, SI units) and the standard maneuver plots (``maneuvers/*.png``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from analysis.tire_curves import plot_pure_curves, pure_curves
from cli.csv_io import write_columns
from cli.errors import guarded
from cli.tire_commands import info_lines
from sim.tire.tir_io import read_tir

DEFAULT_TIRE = (
    Path(__file__).resolve().parents[1].parent
    / "shared"
    / "tires"
    / ("MagicFormula61_Paramerters.tir")
)


@guarded
def demo_command(
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("out/demo"),
    tire_path: Annotated[Path, typer.Option("--tire", help="Tire file.")] = DEFAULT_TIRE,
) -> None:
    """Read a tire, print its facts and CVs, write curve plots and tables."""
    tire = read_tir(tire_path)
    for line in info_lines(tire, tire_path)[:7]:
        typer.echo(line)
    fz0 = tire.params["FNOMIN"]
    loads = [0.5 * fz0, fz0, 1.5 * fz0]
    curves = pure_curves(tire.to_batch(), loads)
    png = plot_pure_curves(
        {tire_path.stem: curves}, out / "curves.png", title=f"{tire_path.name} (MF {tire.version})"
    )
    table = {"alpha_deg": np.rad2deg(curves.alpha)}
    for j, fz in enumerate(loads):
        table[f"Fy_N_at_{fz:.0f}N"] = curves.Fy[j]
        table[f"Mz_Nm_at_{fz:.0f}N"] = curves.Mz[j]
    write_columns(out / "lateral_curves.csv", table)
    long_table = {"kappa": curves.kappa}
    long_table |= {f"Fx_N_at_{fz:.0f}N": curves.Fx[j] for j, fz in enumerate(loads)}
    write_columns(out / "longitudinal_curves.csv", long_table)
    typer.echo(f"curves: {png}")
    try:
        # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
        # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
        from sim.tire.cv_catalogue import CATALOGUE
        from sim.tire.cv_translate import mf_to_cv
    except ImportError:  # pragma: no cover - until the CV catalogue lands
        return
    entries = [e for e in CATALOGUE if tire.version in e.versions]
    values = mf_to_cv(tire.to_batch(), [e.name for e in entries])[0]
    typer.echo("characteristic values:")
    for e, v in zip(entries, values, strict=True):
        typer.echo(f"  {e.name:<34} {v * e.display_factor:12.6g} {e.display_unit}")
    cvs = {
        e.name: {"value": float(v), "unit": e.unit} for e, v in zip(entries, values, strict=True)
    }
    (out / "cvs.json").write_text(json.dumps(cvs, indent=2))
    typer.echo(f"CVs: {out / 'cvs.json'}")
    _vehicle_part(tire.to_batch(), tire_path, out)


def _vehicle_part(batch, tire_path: Path, out: Path) -> None:
    """Default car, default maneuvers: OMC table, ``omc.json`` and the standard plots."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.maneuver_plots import write_standard_plots
    from sim.maneuvers.catalogue import DEFAULT_MANEUVERS
    from sim.maneuvers.runner import run_maneuvers
    from sim.omc import extract, get_omc
    from sim.vehicle.parameters import DEFAULT_VEHICLE

    runs = run_maneuvers(batch, DEFAULT_VEHICLE, DEFAULT_MANEUVERS)
    typer.echo(f"objective maneuver criteria ({DEFAULT_VEHICLE.name}):")
    omc: dict[str, dict] = {}
    for run in runs.values():
        res = extract(run)
        for j, name in enumerate(res.names):
            d = get_omc(name)
            v = float(res.values[0, j])
            shown = f"{v * d.display_factor:12.4g}" if np.isfinite(v) else f"{'—':>12}"
            typer.echo(f"  {name:<26} {shown} {d.display_unit:<16} {d.maneuver}")
            omc[name] = {"value": v if np.isfinite(v) else None, "unit": d.unit,
                         "missing": str(res.reasons[0, j]) or None}  # fmt: skip
    (out / "omc.json").write_text(json.dumps(omc, indent=2))
    plots = write_standard_plots(runs, out / "maneuvers", labels=[tire_path.stem])
    typer.echo(f"OMC: {out / 'omc.json'}; maneuver plots: {len(plots)} in {out / 'maneuvers'}")
