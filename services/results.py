"""A finished job's result: best CVs, their MF parameters, the OMC table and the ``.tir`` file."""

from __future__ import annotations

import numpy as np

from services.objective import criterion_errors


def best_tire_parameters(context: dict, cvs: list[float]) -> dict[str, float]:
    """MF parameters (SI) of the base tire with the best CVs (``cv_to_mf``, verified)."""
    from sim.tire.cv_translate import cv_to_mf
    from sim.tire.parameters import MFParameterBatch

    base = MFParameterBatch.from_dict(context["base_tire"]["parameters"])
    tr = cv_to_mf(np.asarray([cvs], dtype=float), base, context["cv_names"])
    return {k: float(v[0]) for k, v in tr.params.values.items()}


def omc_table(objective: dict, omc: list[float | None] | None) -> list[dict]:
    """``[{omc, target, value, error, weight, range}]``; error = this criterion's Err term [%]."""
    k = len(objective["names"])
    row = np.array([np.nan if v is None else v for v in (omc or [None] * k)], dtype=float)
    errs = criterion_errors(objective, row)[0]
    out = []
    for j, name in enumerate(objective["names"]):
        v = row[j]
        out.append({
            "omc": name,
            "target": float(objective["targets"][j]),
            "value": None if not np.isfinite(v) else float(v),
            "error": None if not np.isfinite(errs[j]) else float(errs[j]),
            "weight": float(objective["weights"][j]),
            "range": float(objective["ranges"][j]),
        })  # fmt: skip
    return out


def build_result(
    *,
    status: str,
    context: dict,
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
    out["cvs"] = dict(zip(context["cv_names"], best["genome"], strict=True))
    out["omc_table"] = omc_table(objective, best["omc"])
    out["best_individual"] = {"generation": best["generation"], "index": best["index"]}
    params = best_tire_parameters(context, best["genome"])
    base = context["base_tire"]["parameters"]
    out["mf_parameters"] = {k: v for k, v in params.items() if base.get(k) != v}
    return out


def result_tir_text(context: dict, result: dict) -> str:
    """A ``.tir`` file: the base tire's text with the best tire's changed MF parameters
    (``result["mf_parameters"]``, computed once when the result was built) written in."""
    from sim.tire.tir_io import format_tir, parse_tir

    base = parse_tir(context["base_tire"]["tir"])
    changed = {k: v for k, v in result["mf_parameters"].items() if k in base.params}
    return format_tir(base, changed)
