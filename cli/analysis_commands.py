"""``tireopt sensitivity`` (Sobol indices of OMC w.r.t. CVs) and ``tireopt correlate``
(correlation of OMC over a CV design of experiments)."""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from cli.errors import fail, guarded

if TYPE_CHECKING:
    from rich.console import Console

    from sim.maneuvers.catalogue import ManeuverSettings
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

TireOpt = Annotated[Path, typer.Option("--tire", help="Base tire property file (.tir).")]
CvsOpt = Annotated[str, typer.Option("--cvs", help="Comma-separated CVs to vary (default bounds).")]
ManeuversOpt = Annotated[
    str | None,
    typer.Option("--maneuvers", help="Comma-separated maneuvers (default: those the OMC need)."),
]
SettingOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        help="Maneuver setting MANEUVER.FIELD=VALUE (repeatable), e.g. ramp_steer.rate_deg_s=8.",
    ),
]
VehicleOpt = Annotated[
    Path | None, typer.Option("--vehicle", help="Vehicle JSON (default: mid-size car).")
]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the scrambled Sobol' sample.")]
OutOpt = Annotated[Path, typer.Option("--out", help="Output directory (created).")]
#: Matrices ``correlate`` can take the minimal set from.
METHODS = ("pearson", "spearman")

DtOpt = Annotated[
    float, typer.Option("--dt-scale", help="Factor on every maneuver's step (1 = converged).")
]


def _split(text: str | None, option: str) -> list[str] | None:
    if text is None:
        return None
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        fail(f"{option}: empty list")
    return items


def _settings(items: list[str] | None) -> dict[str, dict[str, float]]:
    """``["ramp_steer.rate_deg_s=8", ...]`` -> ``{"ramp_steer": {"rate_deg_s": 8.0}}``."""
    out: dict[str, dict[str, float]] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        man, dot, fld = key.strip().partition(".")
        if not sep or not dot or not man or not fld:
            fail(f"--set: expected MANEUVER.FIELD=VALUE, got {item!r}")
        try:
            number = float(value)
        except ValueError:
            fail(f"--set: {key.strip()}: not a number: {value.strip()!r}")
        out.setdefault(man, {})[fld.strip()] = number
    return out


def _common(
    tire: Path,
    cvs: str,
    omc: str | None,
    maneuvers: str | None,
    setting: list[str] | None,
    vehicle: Path | None,
    dt_scale: float,
) -> tuple[
    MFParameterBatch, list[str], list[str] | None, list[ManeuverSettings], VehicleParameters
]:
    """Validated inputs shared by both commands: (base, cvs, omc or None, specs, vehicle)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.maneuvers.catalogue import DEFAULT_MANEUVERS
    from sim.maneuvers.runner import resolve
    from sim.omc import get_omc
    from sim.tire.cv_catalogue import validate_cv_selection
    from sim.tire.tir_io import read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters

    if not tire.is_file():
        fail(f"--tire: no such file: {tire}")
    if vehicle is not None and not vehicle.is_file():
        fail(f"--vehicle: no such file: {vehicle}")
    if not dt_scale > 0:
        fail(f"--dt-scale: must be > 0 (got {dt_scale})")
    base = read_tir(tire).to_batch()
    car = VehicleParameters.from_json(vehicle) if vehicle is not None else DEFAULT_VEHICLE
    cv_list = _split(cvs, "--cvs") or []
    try:
        names, _, _ = validate_cv_selection(cv_list, version=base.version)
    except ValueError as exc:
        fail(f"--cvs: {exc}")
    wanted = _split(omc, "--omc")
    if wanted is not None:
        try:
            wanted = [get_omc(n).name for n in wanted]
        except ValueError as exc:
            fail(f"--omc: {exc}")
        if len(set(wanted)) != len(wanted):
            fail("--omc: an OMC is listed more than once")
    man_names = _split(maneuvers, "--maneuvers")
    if man_names is None:
        man_names = (
            list(dict.fromkeys(get_omc(n).maneuver for n in wanted))
            if wanted is not None
            else list(DEFAULT_MANEUVERS)
        )
    settings = _settings(setting)
    for m in settings:
        if m not in man_names:
            fail(f"--set: maneuver '{m}' is not in the maneuver set ({', '.join(man_names)})")
    try:
        specs = resolve([(m, settings.get(m, {})) for m in man_names])
    except ValueError as exc:
        fail(f"--set: {exc}" if settings and "field" in str(exc) else f"--maneuvers: {exc}")
    run_names = [s.name for s in specs]
    for n in wanted or []:
        if get_omc(n).maneuver not in run_names:
            fail(f"--omc: '{n}' needs maneuver '{get_omc(n).maneuver}' in --maneuvers")
    return base, list(names), wanted, specs, car


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        fail(f"--out: not a directory: {out}")
    out.mkdir(parents=True, exist_ok=True)


def _notes(caught: list[warnings.WarningMessage]) -> None:
    for w in caught:
        print(f"tireopt: note: {str(w.message).splitlines()[0]}", file=sys.stderr)


def _console(columns: int) -> Console:
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.console import Console

    return Console(width=max(100, 30 + 10 * columns), highlight=False)


@guarded
def sensitivity_command(
    tire: TireOpt,
    cvs: CvsOpt,
    omc: Annotated[str, typer.Option("--omc", help="Comma-separated OMC (outputs).")],
    out: OutOpt,
    maneuvers: ManeuversOpt = None,
    setting: SettingOpt = None,
    n: Annotated[
        int, typer.Option("--n", help="Sobol base points, power of 2; n·(#CV+2) simulations.")
    ] = 64,
    seed: SeedOpt = 0,
    bootstrap: Annotated[int, typer.Option("--bootstrap", help="Bootstrap resamples.")] = 500,
    conf: Annotated[float, typer.Option("--conf", help="Confidence level of the CIs.")] = 0.95,
    threshold: Annotated[
        float, typer.Option("--threshold", help="S_T above which a CV counts as influential.")
    ] = 0.1,
    other_threshold: Annotated[
        float,
        typer.Option("--other-threshold", help="S_T below which a CV counts as 'little' (≤ it)."),
    ] = 0.05,
    max_missing: Annotated[
        float,
        typer.Option("--max-missing", help="Largest share of incomplete base points per OMC."),
    ] = 0.5,
    vehicle: VehicleOpt = None,
    dt_scale: DtOpt = 1.0,
) -> None:
    """Sobol first-order and total indices of OMC w.r.t. tire CVs (one batched simulation).

    Writes OUT/sobol.json, OUT/sobol.png (S_T table) and OUT/recommendation.txt.
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.sensitivity import (
        SobolMissingError,
        heatmap_png,
        recommend,
        simulator_sobol,
        to_json,
    )

    if n < 2 or (n & (n - 1)) != 0:
        fail(f"--n: must be a power of 2 >= 2 (e.g. 64, 256), got {n}")
    if bootstrap < 2:
        fail(f"--bootstrap: must be >= 2, got {bootstrap}")
    if not 0 < conf < 1:
        fail(f"--conf: must lie in (0, 1), got {conf}")
    if not 0 <= other_threshold <= threshold:
        fail(f"--other-threshold: need 0 <= {other_threshold} <= --threshold {threshold}")
    if not 0 <= max_missing < 1:
        fail(f"--max-missing: must lie in [0, 1), got {max_missing}")
    base, names, wanted, specs, car = _common(tire, cvs, omc, maneuvers, setting, vehicle,
                                              dt_scale)  # fmt: skip
    assert wanted is not None  # --omc is required
    _check_out(out)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = simulator_sobol(base, names, wanted, specs, n=n, seed=seed, vehicle=car,
                                  n_bootstrap=bootstrap, conf=conf, dt_scale=dt_scale,
                                  max_missing=max_missing)  # fmt: skip
        except SobolMissingError as exc:
            fail(f"--omc: {exc}")
    _notes([w for w in caught if issubclass(w.category, UserWarning)])
    res.meta["tire"] = str(tire)
    rec = recommend(res, threshold, other_threshold=other_threshold)
    data = to_json(res)
    data["recommendation"] = rec.data
    (out / "sobol.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    (out / "sobol.png").write_bytes(heatmap_png(res))
    (out / "recommendation.txt").write_text(rec.text, encoding="utf-8")

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.table import Table

    counts = res.meta.get("status_counts", {})
    typer.echo(f"{res.evaluations} simulations (n = {n}): "
               + ", ".join(f"{k} {v}" for k, v in counts.items() if v))  # fmt: skip
    table = Table(title=f"Total Sobol indices S_T ± {conf:.0%} CI (bold: S_T >= {threshold:g})")
    table.add_column("CV")
    for o in res.output_names:
        table.add_column(o, justify="right")
    for i, c in enumerate(res.input_names):
        cells = []
        for j in range(len(res.output_names)):
            v, h = res.ST[j, i], res.ST_conf[j, i]
            text = "—" if not np.isfinite(v) else f"{v:.2f}±{h:.2f}"
            cells.append(f"[bold]{text}[/bold]" if np.isfinite(v) and v >= threshold else text)
        table.add_row(c, *cells)
    _console(len(res.output_names)).print(table)
    for name in ("sobol.json", "sobol.png", "recommendation.txt"):
        typer.echo(f"wrote {out / name}")


@guarded
def correlate_command(
    tire: TireOpt,
    cvs: CvsOpt,
    out: OutOpt,
    omc: Annotated[
        str | None, typer.Option("--omc", help="Comma-separated OMC (default: all of the set).")
    ] = None,
    maneuvers: ManeuversOpt = None,
    setting: SettingOpt = None,
    n: Annotated[int, typer.Option("--n", help="Designs (Sobol' points; power of 2 best).")] = 64,
    seed: SeedOpt = 0,
    threshold: Annotated[
        float, typer.Option("--threshold", help="|r| above which two OMC are redundant.")
    ] = 0.9,
    method: Annotated[
        str,
        typer.Option("--method", help="Matrix the minimal set is taken from: spearman|pearson."),
    ] = "spearman",
    priority: Annotated[
        str | None,
        typer.Option("--priority", help="Comma-separated OMC to keep first (most important)."),
    ] = None,
    vehicle: VehicleOpt = None,
    dt_scale: DtOpt = 1.0,
) -> None:
    """Pearson/Spearman correlation of OMC over a Sobol' design of the CVs.

    Writes OUT/correlation.json (matrices, suggested minimal set, dropped pairs,
    per-maneuver mean |r|), OUT/pearson.png and OUT/spearman.png.
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.correlation import (
        correlation_matrices,
        doe_omc,
        group_correlations,
        groups_by_maneuver,
        heatmap_png,
        minimal_independent_set,
    )

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.evaluation import STATUS_LABELS

    if n < 2:
        fail(f"--n: must be >= 2, got {n}")
    if not 0 <= threshold <= 1:
        fail(f"--threshold: must lie in [0, 1], got {threshold}")
    if method not in METHODS:
        fail(f"--method: must be one of {', '.join(METHODS)}, got {method!r}")
    base, names, wanted, specs, car = _common(tire, cvs, omc, maneuvers, setting, vehicle,
                                              dt_scale)  # fmt: skip
    _check_out(out)
    doe = doe_omc(base, names, specs, n=n, seed=seed, vehicle=car, omc=wanted, dt_scale=dt_scale)
    omc_names = list(doe.names)
    first = _split(priority, "--priority") or []
    for p in first:
        if p not in omc_names:
            fail(f"--priority: '{p}' is not among the OMC ({', '.join(omc_names)})")
    mats = correlation_matrices(doe.omc, omc_names)
    both = correlation_matrices(np.hstack([doe.designs, doe.omc]), [*names, *omc_names])
    k = len(names)
    chosen = minimal_independent_set(mats[method], omc_names, threshold, first or None)
    groups = groups_by_maneuver(omc_names)
    grp = group_correlations(mats[method], omc_names, groups)
    ev = doe.evaluation
    undefined = [o for j, o in enumerate(omc_names) if not np.isfinite(mats[method][j, j])]
    missing = {o: int(np.sum(np.isnan(ev.omc[:, j]))) for j, o in enumerate(omc_names)}

    def mat(a: np.ndarray) -> list[list[float | None]]:
        return [[None if not math.isfinite(v) else round(float(v), 6) for v in row] for row in a]

    data: dict[str, Any] = {
        "names": omc_names,
        "pearson": mat(mats["pearson"]),
        "spearman": mat(mats["spearman"]),
        "n_pairs": mats["n_pairs"].tolist(),
        "method": method,
        "threshold": threshold,
        "minimal_set": list(chosen.kept),
        "dropped": [{"name": d.name, "kept": d.kept, "r": d.r} for d in chosen.dropped],
        "undefined": undefined,
        "maneuver_groups": {
            "groups": grp["groups"],
            "members": groups,
            "mean_abs_r": mat(grp["mean_abs_r"]),
        },
        "cv_omc": {
            "cvs": names,
            "pearson": mat(both["pearson"][:k, k:]),
            "spearman": mat(both["spearman"][:k, k:]),
        },
        "cvs": names,
        "n": n,
        "seed": seed,
        "evaluations": int(ev.omc.shape[0]),
        "status_counts": {lab: int(np.sum(ev.status == c)) for c, lab in STATUS_LABELS.items()},
        "missing_evaluations": missing,
        "maneuvers": list(ev.maneuvers),
        "tire": str(tire),
        "vehicle": car.name,
    }
    (out / "correlation.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    for kind in ("pearson", "spearman"):
        title = f"{kind.capitalize()} correlation of OMC (n = {n})"
        (out / f"{kind}.png").write_bytes(heatmap_png(mats[kind], omc_names, title))
    typer.echo(f"{len(omc_names)} OMC over {n} designs ({', '.join(names)}); "
               f"|{method} r| > {threshold:g} is redundant")  # fmt: skip
    typer.echo(f"minimal set ({len(chosen.kept)}): {', '.join(chosen.kept)}")
    for d in chosen.dropped:
        typer.echo(f"  dropped {d.name} (r = {d.r:+.3f} with {d.kept})")
    if undefined:
        typer.echo(f"  undefined (constant or too few values; kept): {', '.join(undefined)}")
    for name in ("correlation.json", "pearson.png", "spearman.png"):
        typer.echo(f"wrote {out / name}")


#: Both commands as a stand-alone app (``python -m cli.analysis_commands``); the
#: ``tireopt`` entry point registers the same functions in :mod:`cli.main`.
app = typer.Typer(
    help="tireopt analysis: Sobol sensitivity and OMC correlation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.command("sensitivity")(sensitivity_command)
app.command("correlate")(correlate_command)

if __name__ == "__main__":  # pragma: no cover
    app()
