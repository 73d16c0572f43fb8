"""A finished job's result: best CVs, their MF parameters, the OMC table and the ``.tir`` file."""

from __future__ import annotations

import numpy as np

from services.context import JobContext
from services.objective import criterion_errors, deviations_in_resolutions
from sim.axle_designs import design_tires
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import format_tir, parse_tir


def best_axle_parameters(context: JobContext | dict,
                         cvs: list[float]) -> dict[str, dict[str, float]]:  # fmt: skip
    """MF parameters (SI) of the base tire with the best CVs (``cv_to_mf``, verified):
    ``{"both": params}``, or ``{"front": ..., "rear": ...}`` for a per-axle design
    (:mod:`sim.axle_designs`)."""

    ctx = JobContext.of(context)
    tires, _ok, _why = design_tires(np.asarray([cvs], dtype=float), ctx.base_tire.batch(),
                                    ctx.cv_names)  # fmt: skip
    pairs = {"both": tires} if isinstance(tires, MFParameterBatch) else dict(
        zip(("front", "rear"), tires, strict=True))  # fmt: skip
    return {a: {k: float(v[0]) for k, v in t.values.items()} for a, t in pairs.items()}


def omc_table(objective: dict, omc: list[float | None] | None) -> list[dict]:
    """``[{omc, target, value, error, weight, range}]``; error = this criterion's Err term [%]."""
    k = len(objective["names"])
    row = np.array([np.nan if v is None else v for v in (omc or [None] * k)], dtype=float)
    errs = criterion_errors(objective, row)[0]
    dev = deviations_in_resolutions(objective, row)
    res = objective.get("resolutions")
    dropped = set(objective.get("dropped") or ())
    out = []
    for j, name in enumerate(objective["names"]):
        v = row[j]
        d = None if dev is None or not np.isfinite(dev[0, j]) else float(dev[0, j])
        out.append({
            "omc": name,
            "target": float(objective["targets"][j]),
            "value": None if not np.isfinite(v) else float(v),
            "error": None if not np.isfinite(errs[j]) else float(errs[j]),
            "weight": float(objective["weights"][j]),
            "range": float(objective["ranges"][j]),
            "resolution": None if res is None else float(res[j]),
            "deviation_resolutions": d,
            "dropped": name in dropped,
        })  # fmt: skip
    return out


def normalisation_summary(objective: dict, table: list[dict]) -> dict:
    """How ``Err`` was normalised (ADR 0018), so that figures compare across runs."""
    res = objective.get("resolutions")
    kept = [
        r["deviation_resolutions"]
        for r in table
        if not r["dropped"] and r["weight"] > 0 and r["deviation_resolutions"] is not None
    ]
    return {
        "method": "generation-0 spread, floored at k resolutions; spread < 1 resolution dropped"
        if res is not None
        else "generation-0 spread (the method's)",
        "range_floor": objective.get("range_floor") if res is not None else None,
        "dropped": dict(objective.get("dropped_spread") or {}),
        "mean_deviation_resolutions": float(np.mean(kept)) if kept else None,
        "max_deviation_resolutions": float(np.max(kept)) if kept else None,
    }


def build_result(
    *,
    status: str,
    context: JobContext | dict,
    objective: dict,
    best: dict | None,
    stop_reason: str | None,
    generations: int,
    evaluations: int,
    wall_s: float,
) -> dict:
    """The ``result`` JSON of a job (and of ``tireopt optimize``'s ``result.json``).

    ``best``: ``{'generation', 'index', 'genome', 'omc', 'error'}`` of the best individual.
    """
    out: dict = {
        "status": status,
        "best_error": None if best is None else best["error"],
        "stop_reason": stop_reason,
        "generations": generations,
        "evaluations": evaluations,
        "wall_s": wall_s,
        "cvs": {},
        "omc_table": [],
        "best_individual": None,
        "mf_parameters": {},
    }
    if best is None:
        return out
    ctx = JobContext.of(context)
    out["cvs"] = dict(zip(ctx.cv_names, best["genome"], strict=True))
    out["omc_table"] = omc_table(objective, best["omc"])
    out["normalisation"] = normalisation_summary(objective, out["omc_table"])
    out["best_individual"] = {"generation": best["generation"], "index": best["index"]}
    base = ctx.base_tire.parameters
    by_axle = {a: {k: v for k, v in params.items() if base.get(k) != v}
               for a, params in best_axle_parameters(ctx, best["genome"]).items()}  # fmt: skip
    if "both" in by_axle:
        out["mf_parameters"] = by_axle["both"]
    else:  # per-axle design: the front tire as the result's tire, both by axle
        out["mf_parameters"] = by_axle["front"]
        out["mf_parameters_by_axle"] = by_axle
    return out


def result_axles(result: dict) -> tuple[str, ...]:
    """``("both",)``, or ``("front", "rear")`` for a per-axle design's result."""
    return tuple(result["mf_parameters_by_axle"]) if result.get("mf_parameters_by_axle") else (
        "both",)  # fmt: skip


def result_tir_text(context: JobContext | dict, result: dict, axle: str = "both") -> str:
    """A ``.tir`` file: the base tire's text with the best tire's changed MF parameters
    (``result["mf_parameters"]``, computed once when the result was built) written in.

    ``axle``: ``"front"`` or ``"rear"`` for a per-axle design's tires (``"both"`` gives
    the front tire of such a design, as ``mf_parameters`` does).

    Raises
    ------
    ValueError
        ``axle`` names an axle the result has no tire for.
    """

    by_axle = result.get("mf_parameters_by_axle")
    if axle == "both":
        params = result["mf_parameters"]
    elif by_axle and axle in by_axle:
        params = by_axle[axle]
    else:
        raise ValueError(f"axle: '{axle}' has no tire of its own in this result (its tires: "
                         f"{', '.join(result_axles(result))})")  # fmt: skip
    base = parse_tir(JobContext.of(context).base_tire.tir)
    changed = {k: v for k, v in params.items() if k in base.params}
    return format_tir(base, changed)
