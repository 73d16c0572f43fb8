"""``tireopt tire ...``: evaluate a .tir file, show its CVs and its header facts."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from cli.csv_io import read_columns, write_columns
from cli.errors import fail, guarded
from sim.tire.magic_formula import evaluate
from sim.tire.tir_io import TirFile, read_tir

app = typer.Typer(help="Tire (.tir) tools: evaluate the Magic Formula, list CVs, show facts.")

INPUT_COLUMNS = ("Fz", "kappa", "alpha", "gamma", "Vx")
OPTIONAL_COLUMNS = ("P", "phit", "omega")
OUTPUT_COLUMNS = (
    "Fx",
    "Fy",
    "Mx",
    "My",
    "Mz",
    "Kya",
    "Kxk",
    "mux",
    "muy",
    "t",
    "Mzr",
    "sigmax",
    "sigmay",
    "Re",
)

TirArg = Annotated[Path, typer.Argument(help="Tire property file (.tir).", show_default=False)]


def warn(message: str) -> None:
    typer.echo(f"tireopt: warning: {message}", err=True)


@app.command("eval")
@guarded
def eval_command(
    tir: TirArg,
    inputs: Annotated[
        Path,
        typer.Option(
            "--inputs",
            help="CSV with Fz,kappa,alpha,gamma,Vx "
            "[N,-,rad,rad,m/s]; optional P [Pa], phit [1/m], "
            "omega [rad/s].",
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="Output CSV (inputs + outputs, ISO-W, SI).")],
) -> None:
    """Steady-state forces and moments at every row of a CSV (MFeval 4.0 equations)."""
    tire = read_tir(tir)
    cols = read_columns(inputs, INPUT_COLUMNS, OPTIONAL_COLUMNS)
    if "phit" in cols and np.any(cols["phit"] != 0):
        line = int(np.flatnonzero(cols["phit"] != 0)[0]) + 2
        fail(f"{inputs}:{line}: column 'phit': turn slip is not modelled (use phit = 0)")
    batch = tire.to_batch()
    row = {c: cols[c][None, :] for c in cols}
    res = evaluate(
        batch,
        row["Fz"],
        row["kappa"],
        row["alpha"],
        row["gamma"],
        row["Vx"],
        row.get("P"),
        omega=row.get("omega"),
    )
    for msg in res.limits.messages():
        warn(f"{tir.name}: {msg}")
    values = res.as_dict()
    table = {c: cols[c] for c in (*INPUT_COLUMNS, *OPTIONAL_COLUMNS) if c in cols}
    table |= {c: values[c][0] for c in OUTPUT_COLUMNS}
    write_columns(out, table)
    typer.echo(f"wrote {len(cols['Fz'])} rows to {out}")


@app.command("cvs")
@guarded
def cvs_command(
    tir: TirArg,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """The characteristic values (CVs) of a tire, at its nominal load and speed."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.tire.cv_catalogue import CATALOGUE
    from sim.tire.cv_translate import mf_to_cv

    tire = read_tir(tir)
    entries = [e for e in CATALOGUE if tire.version in e.versions]
    values = mf_to_cv(tire.to_batch(), [e.name for e in entries])[0]
    if as_json:
        payload = {
            "tire": str(tir),
            "version": tire.version,
            "cvs": {
                e.name: {"value": float(v), "unit": e.unit, "symbol": e.symbol, "group": e.group}
                for e, v in zip(entries, values, strict=True)
            },
        }
        typer.echo(json.dumps(payload, indent=2))
        return
    typer.echo(f"{tir.name}  (MF {tire.version}, FNOMIN {tire.params['FNOMIN']:g} N)")
    width = max(len(e.name) for e in entries)
    for e, v in zip(entries, values, strict=True):
        shown = f"{v * e.display_factor:12.6g} {e.display_unit}"
        typer.echo(f"  {e.name:<{width}}  {shown:<22} {e.symbol}")


def info_lines(tire: TirFile, path: Path) -> list[str]:
    p = tire.params
    lines = [
        f"file: {path}",
        f"version: MF {tire.version} (FITTYP {tire.fittyp})",
        f"unloaded radius: {p['UNLOADED_RADIUS']:g} m, width: {p['WIDTH']:g} m, "
        f"aspect ratio: {p['ASPECT_RATIO']:g}, rim radius: {p['RIM_RADIUS']:g} m",
        f"nominal load FNOMIN: {p['FNOMIN']:g} N, nominal speed LONGVL: {p['LONGVL']:g} m/s",
        f"pressure: INFLPRES {p['INFLPRES']:g} Pa, NOMPRES {p['NOMPRES']:g} Pa",
        f"load range: {p['FZMIN']:g} .. {p['FZMAX']:g} N, slip angle range: "
        f"{np.rad2deg(p['ALPMIN']):.4g} .. {np.rad2deg(p['ALPMAX']):.4g} deg, slip ratio range: "
        f"{p['KPUMIN']:g} .. {p['KPUMAX']:g}",
        f"defaults filled in: {len(tire.defaults_filled)}",
    ]
    lines[2:2] = [f"warning: {w}" for w in tire.warnings]
    lines += [f"  {d.key} = {d.value:g}  [{d.section}] ({d.source})" for d in tire.defaults_filled]
    return lines


@app.command("info")
@guarded
def info_command(tir: TirArg) -> None:
    """Version, dimensions, nominal load and the defaults that were filled in."""
    for line in info_lines(read_tir(tir), tir):
        typer.echo(line)
