"""The objective as stored (``ga.base.Objective.to_dict`` data plus ``given_ranges``): the
record a job and its driver share, its ranges completed on generation 0 (the method's
normalisation, :meth:`ga.base.Objective.with_ranges_from`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ga.base import RANGE_FLOOR_RESOLUTIONS, Objective


def omc_matrix(rows: list[list[float | None] | None], k: int) -> np.ndarray:
    """``(n, k)`` float array of stored OMC rows; ``None`` (missing/abandoned) → NaN."""
    out = np.full((len(rows), k), np.nan)
    for i, row in enumerate(rows):
        if row is not None:
            out[i] = [np.nan if v is None else v for v in row]
    return out


def objective_of(data: dict) -> Objective:
    """The :class:`ga.base.Objective` of a stored objective dict (ranges may be None)."""
    obj = Objective.create(
        data["targets"], data["weights"], data.get("ranges"), data["names"],
        data.get("resolutions"), data.get("range_floor", RANGE_FLOOR_RESOLUTIONS),
        data.get("groups"),
    )  # fmt: skip
    return replace(obj, dropped=tuple(data.get("dropped") or ()))


def complete_ranges(data: dict, omc0: np.ndarray) -> dict:
    """``data`` with ``ranges`` set: the user's where given, else measured on ``omc0``
    (generation 0, :meth:`Objective.with_ranges_from`: the spread of the finite values, at
    least ``range_floor`` resolutions; a criterion whose spread is below its resolution is
    dropped — weight 0, named in ``dropped`` with its spread, its weight shared by the rest of
    its maneuver — unless its range was given)."""
    if data.get("ranges") is not None:
        return data
    given = data.get("given_ranges") or [None] * len(data["targets"])
    base = objective_of({**data, "ranges": None})
    measured = base.with_ranges_from(omc0, protected=[g is not None for g in given])
    ranges = [float(g) if g is not None else float(m)
              for g, m in zip(given, measured.ranges, strict=True)]  # fmt: skip
    spread = dict(zip(data["names"], base.spread(omc0).tolist(), strict=True))
    return {**data, "ranges": ranges, "weights": measured.weights.tolist(),
            "dropped": list(measured.dropped),
            "dropped_spread": {n: spread[n] for n in measured.dropped}}  # fmt: skip
