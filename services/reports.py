"""The report of a finished job: simulate the found tire beside its reference, render HTML.

Reference tire: the job's target tire when it has one (``targets_from_tire`` — a validation),
else the base tire (the report then shows what the optimization changed). The found tire is
the base tire with the result's MF parameters (``result["mf_parameters"]``, stored once when
the result was built); a per-axle design's found car has its front and rear tire
(``result["mf_parameters_by_axle"]``). Both run through the job's maneuvers on the job's vehicle
(:func:`analysis.validation.compare.simulate_pair`); the report adds the convergence history,
the OMC table, the maneuver errors, the curve and time-history NRMS, the tire curves and the
CV identification (:mod:`analysis.report.html`).
"""

from __future__ import annotations

import math
import os
import platform
from dataclasses import dataclass

import numpy as np

from analysis.report.figures import convergence_png, maneuver_pngs, tire_curves_png
from analysis.report.html import render_report
from analysis.validation.compare import (
    NRMS_TOLERANCE,
    cv_identification,
    maneuver_errors,
    signal_nrms,
    simulate_pair,
    tire_curve_distance,
)
from services.context import JobContext
from sim.axle_designs import AXLES, TireSet, split_label
from sim.tire.parameters import MFParameterBatch
from sim.vehicle.parameters import VehicleParameters


@dataclass
class JobReport:
    """``html`` (self-contained), ``data`` (the raw JSON behind it) and the PNG ``images``."""

    html: str
    data: dict
    images: dict[str, bytes]

    def rerender(self) -> JobReport:
        """The report again after ``data`` was amended (e.g. a verdict added)."""

        self.html = render_report(self.data, self.images)
        return self


def found_tire(context: JobContext | dict, result: dict) -> TireSet:
    """The base tire with the result's changed MF parameters; a per-axle design's
    ``(front, rear)`` pair (``result["mf_parameters_by_axle"]``)."""
    ctx = JobContext.of(context)

    def on_base(changed: dict) -> MFParameterBatch:
        params = dict(ctx.base_tire.parameters)
        params.update(changed or {})
        return MFParameterBatch.from_dict(params)

    by_axle = result.get("mf_parameters_by_axle")
    if by_axle:
        return on_base(by_axle["front"]), on_base(by_axle["rear"])
    return on_base(result.get("mf_parameters") or {})


def _tire_curve_rows(reference: MFParameterBatch, found: TireSet) -> dict[str, float]:
    if not isinstance(found, tuple):
        return tire_curve_distance(reference, found)
    return {f"{k} ({axle})": v for axle, tire in zip(AXLES, found, strict=True)
            for k, v in tire_curve_distance(reference, tire).items()}  # fmt: skip


def _cv_rows(reference: MFParameterBatch, found: TireSet, ctx: JobContext) -> list[dict]:
    """:func:`analysis.validation.compare.cv_identification` of every design variable; a
    per-axle label is read off its axle's tire (a plain one off the front tire)."""

    labels, lb, ub = ctx.cv_names, ctx.lb, ctx.ub
    if not isinstance(found, tuple):
        return cv_identification(reference, found, labels, lb, ub)
    rows = []
    for label, lo, hi in zip(labels, lb, ub, strict=True):
        name, axle = split_label(label)
        tire = found[1] if axle == "rear" else found[0]
        row = cv_identification(reference, tire, [name], [lo], [hi])[0]
        rows.append({**row, "cv": label})
    return rows


def comparison(context: JobContext | dict, result: dict) -> dict:
    """Simulate reference and found tire; ``{runs, signals, tire_curves, cvs, labels, ...}``."""

    ctx = JobContext.of(context)
    if ctx.target_tire is not None:
        reference, labels = ctx.target_tire.batch(), ("target tire", "found tire")
    else:
        reference, labels = ctx.base_tire.batch(), ("base tire", "found tire")
    found = found_tire(ctx, result)
    vehicle = ctx.vehicle_model()
    runs = simulate_pair(reference, found, vehicle, list(ctx.maneuvers))
    signals = signal_nrms(runs)
    return {
        "reference": reference, "found": found, "labels": labels, "runs": runs,
        "signals": signals, "tire_curves": _tire_curve_rows(reference, found),
        "cv_identification": _cv_rows(reference, found, ctx),
        "maneuver_errors": maneuver_errors(result.get("omc_table") or []),
        "vehicle": vehicle,
    }  # fmt: skip


def _settings_table(spec: dict, ctx: JobContext, vehicle: VehicleParameters) -> dict:
    opt = spec.get("optimizer") or {}
    return {
        "optimizer": opt.get("strategy", "ga"),
        "optimizer settings": dict(opt.get("settings") or {}),
        "seed": spec.get("seed"),
        "design variables": {
            n: f"[{lo:.6g}, {hi:.6g}]"
            for n, lo, hi in zip(ctx.cv_names, ctx.lb, ctx.ub, strict=True)
        },
        "maneuvers": ", ".join(name for name, _ in ctx.maneuvers),
        "vehicle": vehicle.name,
        "base tire MF version": ctx.base_tire.version,
        "criteria": len(ctx.omc),
    }


def build_job_report(
    *,
    spec: dict,
    context: JobContext | dict,
    result: dict,
    generations: list[dict],
    title: str | None = None,
    verdict: dict | None = None,
    notes: list[str] | None = None,
    extra: dict | None = None,
) -> JobReport:
    """The report of a finished job (its stored spec, context, result and generations)."""

    ctx = JobContext.of(context)
    cmp = comparison(ctx, result)
    labels = cmp["labels"]
    images = {"convergence": convergence_png(generations, title or "")}
    images.update(maneuver_pngs(cmp["runs"], labels))
    images["tire_curves"] = tire_curves_png(cmp["reference"], cmp["found"], labels)
    signals = cmp["signals"]
    data = {
        "title": title or spec.get("name") or "tireopt job",
        "status": result.get("status"),
        "best_error": result.get("best_error"),
        "stop_reason": result.get("stop_reason"),
        "settings": _settings_table(spec, ctx, cmp["vehicle"]),
        "generations": generations,
        "omc_table": result.get("omc_table") or [],
        "maneuver_errors": cmp["maneuver_errors"],
        "signal_nrms": dict(signals.values),
        "signal_nrms_notes": dict(signals.notes),
        "nrms_tolerance": NRMS_TOLERANCE,
        "tire_curve_nrms": cmp["tire_curves"],
        "cv_identification": cmp["cv_identification"],
        "wall_s": result.get("wall_s"),
        "evaluations": result.get("evaluations"),
        "generations_count": result.get("generations"),
        "machine": {
            "host": platform.node(),
            "python": platform.python_version(),
            "cpus": _cpus(),
        },
        "notes": [f"reference = {labels[0]}, compared with the {labels[1]}", *(notes or [])],
    }
    if verdict is not None:
        data["verdict"] = verdict
    if extra:
        data.update(extra)
    return JobReport(render_report(data, images), data, images)


def json_safe(obj):
    """``obj`` with numpy scalars as Python numbers and non-finite floats as None (strict JSON:
    NaN marks a value that could not be computed, and the notes say why)."""

    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
