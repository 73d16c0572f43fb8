"""The job's objective (the method's Err) from its stored dict, with ranges completed on gen 0."""

from __future__ import annotations

import numpy as np

from ga.objective_record import complete_ranges, objective_of, omc_matrix

__all__ = [
    "complete_ranges",
    "criterion_errors",
    "deviations_in_resolutions",
    "objective_of",
    "omc_matrix",
]


def criterion_errors(data: dict, omc: np.ndarray) -> np.ndarray:
    """Per-criterion terms ``|(OMC − target)/range|·w·100`` of rows ``omc`` (n, k); NaN missing."""
    t = np.asarray(data["targets"], dtype=float)
    r = np.asarray(data["ranges"], dtype=float)
    w = np.asarray(data["weights"], dtype=float)
    return np.abs((np.atleast_2d(omc) - t) / r) * w * 100.0


def deviations_in_resolutions(data: dict, omc: np.ndarray) -> np.ndarray | None:
    """``|OMC − target| / resolution`` of rows ``omc`` (n, k), or None without resolutions:
    a figure independent of generation 0, comparable across runs, bounds and strategies."""
    res = data.get("resolutions")
    if res is None:
        return None
    t = np.asarray(data["targets"], dtype=float)
    return np.abs(np.atleast_2d(omc) - t) / np.asarray(res, dtype=float)
