"""``tireopt metamodel train`` (fit a gated CV -> OMC meta-model on a Sobol' DoE) and
``tireopt metamodel check`` (its quality on a fresh, out-of-sample DoE).

Both print the method's Table VIII figures per OMC -- Pearson R, slope and normalised
intercept of predicted vs actual, R², NRMSE -- and the :class:`analysis.metamodel.QualityGate`
verdict (:mod:`analysis.metamodel` defines them). Errors are one line, exit code 2.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from cli.analysis_commands import (
    CvsOpt,
    DtOpt,
    ManeuversOpt,
    SettingOpt,
    TireOpt,
    VehicleOpt,
    _check_out,
    _common,
)
from cli.errors import fail, guarded

if TYPE_CHECKING:
    from analysis.metamodel import GateVerdict, Quality

KindOpt = Annotated[str, typer.Option("--kind", help="Meta-model: mlp (neural net) or gp.")]


def _fmt(v: float, digits: int = 4) -> str:
    return "—" if not math.isfinite(v) else f"{v:.{digits}f}"


def _table(
    title: str,
    quality: dict[str, Quality],
    verdicts: dict[str, GateVerdict],
    extra: dict[str, str] | None = None,
    extra_label: str = "",
) -> None:
    """Print the per-OMC figures and verdicts as a rich table."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for col in ("OMC", "n", "R", "slope", "b*", "R²", "NRMSE", "gate"):
        table.add_column(col, justify="left" if col in ("OMC", "gate") else "right")
    if extra is not None:
        table.add_column(extra_label)
    for name, q in quality.items():
        v = verdicts[name]
        row = [name, str(q.n), _fmt(q.r), _fmt(q.slope, 3), _fmt(q.intercept_frac, 3),
               _fmt(q.r2), _fmt(q.nrmse), "ok" if v.accepted else "; ".join(v.reasons)]  # fmt: skip
        if extra is not None:
            row.append(extra.get(name, ""))
        table.add_row(*row)
    Console(width=160, highlight=False).print(table)


def _check_kind(kind: str) -> None:
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.metamodel import KINDS

    if kind not in KINDS:
        fail(f"--kind: must be one of {', '.join(KINDS)}, got {kind!r}")


@guarded
def train_command(
    tire: TireOpt,
    cvs: CvsOpt,
    out: Annotated[Path, typer.Option("--out", help="Output directory (created).")],
    omc: Annotated[
        str | None,
        typer.Option("--omc", help="Comma-separated OMC (outputs; default: all of the set)."),
    ] = None,
    maneuvers: ManeuversOpt = None,
    setting: SettingOpt = None,
    n: Annotated[int, typer.Option("--n", help="DoE size (Sobol' points; power of 2 best).")] = 128,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the DoE, folds and models.")] = 0,
    kind: KindOpt = "mlp",
    folds: Annotated[int, typer.Option("--folds", help="Cross-validation folds k.")] = 5,
    vehicle: VehicleOpt = None,
    dt_scale: DtOpt = 1.0,
) -> None:
    """Fit one meta-model per OMC on a simulated Sobol' DoE of the CVs (default bounds).

    Writes OUT/model.pkl (a joblib pickle: load only files you wrote) and OUT/quality.json
    (the k-fold Table VIII figures and the gate verdict per OMC).
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.metamodel import train

    _check_kind(kind)
    if n < 2:
        fail(f"--n: must be >= 2, got {n}")
    if folds < 2:
        fail(f"--folds: must be >= 2, got {folds}")
    if n < folds:
        fail(f"--n: {n} designs cannot be split into {folds} folds")
    base, names, wanted, specs, car = _common(tire, cvs, omc, maneuvers, setting, vehicle,
                                              dt_scale)  # fmt: skip
    _check_out(out)
    model = train(base, names, wanted, specs, n=n, seed=seed, kind=kind, vehicle=car,  # type: ignore[arg-type]
                  k=folds, dt_scale=dt_scale)  # fmt: skip
    model.meta["tire"] = str(tire)
    model_path, report_path = model.save(out)
    counts = model.meta.get("status_counts", {})
    typer.echo(f"{n} simulations ({', '.join(f'{k} {v}' for k, v in counts.items() if v)}); "
               f"{kind}, {folds}-fold cross-validation")  # fmt: skip
    _table(f"Cross-validated quality ({kind}, n = {n})", model.quality, model.verdicts)
    typer.echo(f"gate accepts {len(model.gated)} of {len(model.omc_names)} OMC"
               + (f": {', '.join(model.gated)}" if model.gated else ""))  # fmt: skip
    typer.echo(f"wrote {model_path}")
    typer.echo(f"wrote {report_path}")


@guarded
def check_command(
    model_path: Annotated[Path, typer.Option("--model", help="model.pkl (or its directory).")],
    tire: TireOpt,
    n: Annotated[int, typer.Option("--n", help="Fresh DoE size (Sobol' points).")] = 64,
    seed: Annotated[
        int | None,
        typer.Option("--seed", help="Seed of the fresh DoE (default: the model's seed + 1)."),
    ] = None,
    vehicle: VehicleOpt = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Write check.json here (directory, created).")
    ] = None,
) -> None:
    """Out-of-sample quality of a trained meta-model on a fresh Sobol' DoE.

    The DoE uses the model's CVs, bounds, maneuvers (with their settings), OMC and dt scale;
    the vehicle is the model's unless --vehicle is given. A Sobol' sequence scrambled with
    another seed gives other points than the training DoE.
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.correlation import doe_omc
    from analysis.metamodel import load, out_of_sample_quality, tire_digest
    from sim.tire.tir_io import read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters

    if not model_path.exists():
        fail(f"--model: no such file: {model_path}")
    if not tire.is_file():
        fail(f"--tire: no such file: {tire}")
    if vehicle is not None and not vehicle.is_file():
        fail(f"--vehicle: no such file: {vehicle}")
    if n < 3:
        fail(f"--n: must be >= 3, got {n}")
    try:
        model = load(model_path)
    except ValueError as exc:
        fail(f"--model: {exc}")
    base = read_tir(tire).to_batch()
    notes: list[str] = []
    if model.meta.get("base_tire") not in (None, tire_digest(base)):
        notes.append("--tire is not the model's base tire: the figures measure a transfer")
    if vehicle is not None:
        car = VehicleParameters.from_json(vehicle)
    elif "vehicle_params" in model.meta:
        car = VehicleParameters.validated(model.meta["vehicle_params"], source="model vehicle")
    else:
        car = DEFAULT_VEHICLE
    fresh_seed = model.seed + 1 if seed is None else seed
    if fresh_seed == model.seed:
        notes.append("--seed equals the training seed: the DoE repeats training points")
    maneuvers = [(m, s) for m, s in model.meta.get("maneuvers", [])] or None
    try:
        doe = doe_omc(base, model.cv_names, maneuvers, n=n, seed=fresh_seed, vehicle=car,
                      omc=list(model.omc_names), lb=model.lb, ub=model.ub,
                      dt_scale=float(model.meta.get("dt_scale", 1.0)))  # fmt: skip
    except ValueError as exc:
        fail(f"--tire: {exc}")
    for note in notes:
        typer.echo(f"tireopt: note: {note}", err=True)
    oos = out_of_sample_quality(model, doe.designs, doe.omc)
    verdicts = model.gate.verdicts(oos)
    cv_gate = {o: "ok" if model.verdicts[o].accepted else "rejected" for o in model.omc_names}
    _table(f"Out-of-sample quality ({model.kind}, trained on n = {model.n_doe}, "
           f"fresh n = {n}, seed {fresh_seed})", oos, verdicts, cv_gate,
           "k-fold gate")  # fmt: skip
    both = [o for o in model.omc_names if verdicts[o].accepted and model.verdicts[o].accepted]
    fresh_ok = sum(v.accepted for v in verdicts.values())
    typer.echo(f"gate: {len(model.gated)} of {len(model.omc_names)} OMC accepted on k-fold, "
               f"{fresh_ok} out of sample, {len(both)} on both")  # fmt: skip
    if out is not None:
        _check_out(out)
        data: dict[str, Any] = {
            "model": str(model_path), "tire": str(tire), "n": n, "seed": fresh_seed,
            "vehicle": car.name, "notes": notes,
            "out_of_sample": {o: {**oos[o].to_dict(), **verdicts[o].to_dict()}
                              for o in model.omc_names},
            "k_fold": {o: {**model.quality[o].to_dict(), **model.verdicts[o].to_dict()}
                       for o in model.omc_names},
            "gate": model.gate.to_dict(),
            "missing_evaluations": {o: int(np.sum(~np.isfinite(doe.omc[:, j])))
                                    for j, o in enumerate(model.omc_names)},
        }  # fmt: skip
        path = out / "check.json"
        path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
        typer.echo(f"wrote {path}")


#: The sub-app; :mod:`cli.main` registers it as ``tireopt metamodel``.
metamodel_app = typer.Typer(
    help="Meta-models CV -> OMC: train on a Sobol' DoE, check out of sample (quality gate).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
metamodel_app.command("train")(train_command)
metamodel_app.command("check")(check_command)

if __name__ == "__main__":  # pragma: no cover
    metamodel_app()
