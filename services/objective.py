"""The job's objective (the method's Err) from its stored dict, with ranges completed on gen 0."""

from __future__ import annotations

import numpy as np

from ga.base import Objective


def omc_matrix(rows: list[list[float | None] | None], k: int) -> np.ndarray:
    """``(n, k)`` float array of stored OMC rows; ``None`` (missing/abandoned) → NaN."""
    out = np.full((len(rows), k), np.nan)
    for i, row in enumerate(rows):
        if row is not None:
            out[i] = [np.nan if v is None else v for v in row]
    return out


def objective_of(data: dict) -> Objective:
    """The :class:`ga.base.Objective` of a stored objective dict (ranges may be None)."""
    return Objective.create(data["targets"], data["weights"], data.get("ranges"), data["names"])


def complete_ranges(data: dict, omc0: np.ndarray) -> dict:
    """``data`` with ``ranges`` set: the user's where given, else measured on ``omc0``
    (generation 0: max − min of the finite values, :meth:`Objective.with_ranges_from`)."""
    if data.get("ranges") is not None:
        return data
    measured = objective_of({**data, "ranges": None}).with_ranges_from(omc0).ranges
    given = data.get("given_ranges") or [None] * len(data["targets"])
    ranges = [float(g) if g is not None else float(m) for g, m in zip(given, measured, strict=True)]
    return {**data, "ranges": ranges}


def criterion_errors(data: dict, omc: np.ndarray) -> np.ndarray:
    """Per-criterion terms ``|(OMC − target)/range|·w·100`` of rows ``omc`` (n, k); NaN missing."""
    t = np.asarray(data["targets"], dtype=float)
    r = np.asarray(data["ranges"], dtype=float)
    w = np.asarray(data["weights"], dtype=float)
    return np.abs((np.atleast_2d(omc) - t) / r) * w * 100.0
