"""``tireopt validate`` (reproduce a real tire from its OMC) and ``tireopt compensate``."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Annotated

import typer

from cli.errors import fail, guarded

QuickOption = Annotated[
    bool,
    typer.Option(
        "--quick",
        help="The same 29 CVs by the default strategy auto with a short budget (its Sobol' "
        "start handing over to least squares, ADR 0019): about a tenth of the full run's "
        "simulations.",
    ),
]
StrategyOption = Annotated[
    str | None,
    typer.Option(
        "--strategy",
        help="Optimizer strategy (auto, ga+lsq, ga, cmaes, de, lsq); default: the validation's "
        "(auto). Its settings are the validation's defaults for that strategy, or --settings.",
    ),
]
SettingsOption = Annotated[
    str | None,
    typer.Option("--settings", help="Optimizer settings as a JSON object (with --strategy)."),
]
CvsOption = Annotated[
    str | None,
    typer.Option(
        "--cvs",
        help="Design CVs, comma-separated (catalogue names: `tireopt tire cvs`); '+a,b' adds "
        "them to the validation's design set. Default: the validation's 29.",
    ),
]


def _cvs_option(cvs: str | None) -> tuple[str, ...] | None:
    """The design CVs of ``--cvs`` (None: the validation's); a one-line error naming the CV."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.validation.case import FULL_CVS
    from sim.tire.cv_catalogue import validate_cv_selection

    if cvs is None:
        return None
    text = cvs.strip()
    add = text.startswith("+")
    names = [n.strip() for n in text.lstrip("+").split(",") if n.strip()]
    if not names:
        fail("--cvs: no CV named")
    if add:
        again = [n for n in names if n in FULL_CVS]
        if again:
            fail(f"--cvs: {', '.join(again)} is already in the validation's design set")
    chosen = (*FULL_CVS, *names) if add else tuple(names)
    try:
        validate_cv_selection(chosen)
    except ValueError as exc:
        fail(f"--cvs: {exc.args[0] if exc.args else exc}")
    return chosen


def _optimizer_option(strategy: str | None, settings: str | None, quick: bool) -> dict | None:
    """The ``optimizer`` of a validation from ``--strategy`` / ``--settings`` (None: the
    validation's default); one-line errors naming the option."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.validation.case import default_optimizer

    if strategy is None:
        if settings is not None:
            fail("--settings: give --strategy too")
        return None
    if settings is None:
        _check_strategy(strategy, {})
        return default_optimizer(strategy, quick)
    try:
        data = json.loads(settings)
    except json.JSONDecodeError as exc:
        fail(f"--settings: invalid JSON: {exc.msg} (column {exc.colno})")
    if not isinstance(data, dict):
        fail("--settings: a JSON object is required")
    _check_strategy(strategy, data)
    return {"strategy": strategy, "settings": data}


def _check_strategy(strategy: str, settings: dict) -> None:
    """Refuse an unknown strategy or bad settings before anything is simulated."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from ga.base import SettingsError
    from ga.factory import validated_settings

    try:
        validated_settings(strategy, settings)
    except SettingsError as exc:
        fail(f"--strategy {strategy} --settings: {exc}" if settings else f"--strategy: {exc}")


def _read_text(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        fail(f"{what} {path}: {exc.strerror}")


def _vehicle_dict(path: Path | None, what: str = "--vehicle") -> dict | str:
    """A vehicle JSON file as the spec's ``vehicle`` field (validated; errors name the field)."""
    if path is None:
        return "default"
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.vehicle.parameters import vehicle_parameters

    try:
        data = json.loads(_read_text(path, what))
    except json.JSONDecodeError as exc:
        fail(f"{what} {path}: line {exc.lineno}: invalid JSON: {exc.msg}")
    if not isinstance(data, dict):
        fail(f"{what} {path}: a JSON object is required")
    try:
        vehicle_parameters(data)
    except ValueError as exc:
        fail(f"{what} {path}: {exc}")
    return data


def _spec(data: dict):
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from cli.service_commands import _spec_or_fail

    return _spec_or_fail(data)


def _write_json(path: Path, data: dict) -> None:
    """Strict JSON (numpy scalars as numbers, NaN/inf as null)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.reports import json_safe

    text = json.dumps(json_safe(data), indent=2, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")


def _warn_dialects(path: Path, text: str) -> None:
    """Print the dialect rules the reader applied (sim.tire.tir_dialect) to stderr."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.tire.tir_io import TirError, parse_tir

    try:
        warnings = parse_tir(text, path).warnings
    except TirError:
        return  # the spec's own parse reports it, naming the line
    for w in warnings:
        typer.echo(f"tireopt: warning: {path}: {w}", err=True)


def dropped_notes(result: dict) -> list[str]:
    """Report lines for the criteria the objective dropped on generation 0."""
    dropped = (result.get("normalisation") or {}).get("dropped") or {}
    return [f"criterion {n} dropped on generation 0: its spread {sp:.3g} (SI) over the first "
            "designs is below its resolution" for n, sp in dropped.items()]  # fmt: skip


def validation_verdict(result: dict, maneuver_errors: dict, signal_nrms: dict,
                       identification: list[dict]) -> dict:  # fmt: skip
    """The validation's verdict: the paper's criterion (total Err < 1 %) **and** every maneuver
    error < 1 % **and** every signal NRMS within tolerance; plus what the OMC could identify.

    ``summary`` says in one phrase which condition failed first."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.validation.compare import NRMS_TOLERANCE

    total = result.get("best_error")
    total_ok = total is not None and total < 1.0
    omc_ok = all(v is not None and v < 1.0 for v in maneuver_errors.values())
    sig_ok = all(v is not None and v <= NRMS_TOLERANCE for v in signal_nrms.values())
    rows = [r for r in identification if r.get("normalised_difference") is not None]
    unidentified = [r["cv"] for r in rows if not r["identified"]]
    outside = [r["cv"] for r in identification if r.get("reference_outside_bounds")]
    if not total_ok:
        summary = f"total Err {total:.3g} % is not < 1 %" if total is not None else "no result"
    elif not omc_ok:
        summary = "a maneuver error is not < 1 %"
    elif not sig_ok:
        summary = f"a signal NRMS exceeds {NRMS_TOLERANCE:.0%}"
    else:
        summary = "total Err and every maneuver < 1 %, signals within tolerance"
    return {
        "passed": bool(total_ok and omc_ok and sig_ok),
        "summary": summary,
        "total Err < 1 %": total_ok,
        "maneuver errors < 1 %": omc_ok,
        f"signal NRMS <= {NRMS_TOLERANCE:.0%}": sig_ok,
        "CVs identified": f"{len(rows) - len(unidentified)} of {len(rows)}",
        "CVs not identified from driving behaviour": unidentified,
        "true CVs outside the design bounds": outside,
    }


def _finite_or_none(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


@guarded
def validate_command(
    tire: Annotated[Path, typer.Option("--tire", help="The real (measured) tire, .tir.")],
    out: Annotated[Path, typer.Option("--out", help="Output directory.")],
    base: Annotated[
        Path | None, typer.Option("--base", help="Base tire .tir (default: generic).")
    ] = None,
    vehicle: Annotated[Path | None, typer.Option("--vehicle", help="Vehicle JSON.")] = None,
    quick: QuickOption = False,
    strategy: StrategyOption = None,
    settings: SettingsOption = None,
    cvs: CvsOption = None,
    seed: Annotated[int, typer.Option(help="Seed of the optimizer.")] = 0,
    database_url: Annotated[
        str | None, typer.Option("--database-url", help="Default: sqlite file in --out.")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
    surrogate: Annotated[
        bool,
        typer.Option(
            "--surrogate",
            help="Meta-model-assisted (a GP per OMC on a Sobol' DoE, gated; ADR 0013): with "
            "--quick it supplies the least-squares Jacobian rows of the criteria it is "
            "trusted with, else it ranks each generation and the best are re-simulated.",
        ),
    ] = False,
    doe_size: Annotated[
        int, typer.Option("--doe-size", help="Designs of the meta-model's DoE (--surrogate).")
    ] = 128,
) -> None:
    """Reproduce a real tire from its driving behaviour alone, and report how close it gets.

    Writes DIR/result.json (the keys of `tireopt optimize` plus maneuver_errors and
    signal_nrms), DIR/report.html, DIR/report.json, DIR/result.tir and DIR/convergence.png.
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.validation.case import validation_spec
    from analysis.validation.compare import NRMS_TOLERANCE
    from cli.service_commands import run_console, run_spec_locally
    from services.reports import build_job_report

    t0 = time.perf_counter()
    real_text = _read_text(tire, "--tire")
    base_text = _read_text(base, "--base") if base is not None else None
    _warn_dialects(tire, real_text)
    car = _vehicle_dict(vehicle)
    optimizer = _optimizer_option(strategy, settings, quick)
    try:
        design = _cvs_option(cvs)
        name = f"validation of {tire.name}" + (" (quick)" if quick else "")
        sur = {"model": "gp", "doe_size": doe_size} if surrogate else None
        data, crit = validation_spec(real_text, base_text, car, quick=quick, seed=seed,
                                     name=name, surrogate=sur, optimizer=optimizer,
                                     cvs=design)  # fmt: skip
    except ValueError as exc:
        fail(f"--tire {tire}: {exc}")
    spec = _spec(data)
    run = run_spec_locally(spec, out, database_url, workers, quiet)
    report = build_job_report(
        spec=run.spec, context=run.context, result=run.result, generations=run.generations,
        title=f"Validation: {tire.name} reproduced from its OMC"
        + (" (quick)" if quick else ""),
        notes=[f"base tire: {base.name if base else 'generic (neutral coefficients)'}"]
        + [f"criterion {n} dropped: {why}" for n, why in crit.dropped.items()]
        + dropped_notes(run.result),
    )  # fmt: skip
    rdata = report.data
    errors = {g: _finite_or_none(v) for g, v in rdata["maneuver_errors"].items()}
    signals = {k: _finite_or_none(v) for k, v in rdata["signal_nrms"].items()}
    verdict = validation_verdict(run.result, errors, signals, rdata["cv_identification"])
    verdict["criteria"] = len(crit.names)
    rdata["verdict"] = verdict
    report.rerender()
    result = dict(run.result)
    result.update({
        "maneuver_errors": errors, "signal_nrms": signals, "nrms_tolerance": NRMS_TOLERANCE,
        "validation": {
            "passed": verdict["passed"], "quick": quick, "real_tire": str(tire),
            "base_tire": str(base) if base else "generic",
            "criteria": crit.names, "dropped_criteria": crit.dropped,
            "verdict": verdict,
            "tire_curve_nrms": rdata["tire_curve_nrms"],
            "cv_identification": rdata["cv_identification"],
            "total_wall_s": time.perf_counter() - t0,
        },
    })  # fmt: skip
    _write_json(out / "result.json", result)
    _write_json(out / "report.json", rdata)
    (out / "report.html").write_text(report.html, encoding="utf-8")
    console = run_console()
    console.print(
        f"validation {'PASSED' if verdict['passed'] else 'FAILED'} ({verdict['summary']}): "
        "best Err "
        f"{run.result['best_error']:.4g} % over {len(crit.names)} criteria; per maneuver "
        + ", ".join(f"{g} {v:.3g} %" if v is not None else f"{g} -" for g, v in errors.items())
    )
    print(f"result: {out / 'result.json'}  report: {out / 'report.html'}")


@guarded
def compensate_command(
    tire: Annotated[Path, typer.Option("--tire", help="The baseline vehicle's tire, .tir.")],
    vehicle: Annotated[Path, typer.Option("--vehicle", help="Baseline vehicle JSON.")],
    modified: Annotated[Path, typer.Option("--modified", help="Modified vehicle JSON.")],
    out: Annotated[Path, typer.Option("--out", help="Output directory.")],
    seed: Annotated[int, typer.Option(help="Seed of the optimizer.")] = 0,
    database_url: Annotated[
        str | None, typer.Option("--database-url", help="Default: sqlite file in --out.")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Find tire CVs that give the modified vehicle the baseline vehicle's OMC.

    Writes DIR/result.json (the keys of `tireopt optimize` plus a `compensation` block with
    the modified vehicle's error against the baseline before and after), DIR/result.tir,
    DIR/report.html and DIR/report.json.
    """
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.validation.compensation import compensation_spec, unchanged_error
    from cli.service_commands import run_console, run_spec_locally
    from services.reports import build_job_report

    tire_text = _read_text(tire, "--tire")
    base_car = _vehicle_dict(vehicle, "--vehicle")
    mod_car = _vehicle_dict(modified, "--modified")
    if mod_car == base_car:
        fail("--modified: the modified vehicle equals the baseline; nothing to compensate")
    try:
        data, info = compensation_spec(tire_text, base_car, mod_car, seed=seed)
    except ValueError as exc:
        fail(f"--tire {tire}: {exc}")
    spec = _spec(data)
    run = run_spec_locally(spec, out, database_url, workers, quiet)
    before, before_omc = unchanged_error(tire_text, mod_car, run.result["omc_table"])
    after = float(run.result["best_error"])
    reduction = 1.0 - after / before if before > 0 else 0.0
    result = dict(run.result)
    result["compensation"] = {
        "baseline_vehicle": str(vehicle), "modified_vehicle": str(modified),
        "error_unchanged_tire": before, "error_found_tire": after,
        "error_reduction": reduction, "unchanged_tire_omc": before_omc,
        "dropped_criteria": info["dropped"],
    }  # fmt: skip
    report = build_job_report(
        spec=run.spec, context=run.context, result=run.result, generations=run.generations,
        title=f"Compensation: {modified.name} vs {vehicle.name} on {tire.name}",
        notes=[f"modified vehicle's Err against the baseline: unchanged tire {before:.3g} %, "
               f"found tire {after:.3g} % (reduction {reduction:.0%})"],
        verdict={"passed": reduction >= 0.8, "error reduction": f"{reduction:.1%}",
                 "unchanged tire Err %": round(before, 4), "found tire Err %": round(after, 4)},
    )  # fmt: skip
    _write_json(out / "result.json", result)
    _write_json(out / "report.json", report.data)
    (out / "report.html").write_text(report.html, encoding="utf-8")
    run_console().print(
        f"compensation: Err of the modified vehicle against the baseline {before:.3g} % with "
        f"the unchanged tire, {after:.3g} % with the found tire ({reduction:.0%} less)"
    )
    print(f"result: {out / 'result.json'}  tire: {out / 'result.tir'}")
