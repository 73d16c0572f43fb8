"""Analyses run as service jobs ("studies"): the sample to simulate and the result from its OMC.

A study job is one generation whose individuals are the sample designs, evaluated by the same
coordinator and executors as an optimization (batched ``sim.evaluate``). When every row is
stored, :func:`study_result` computes the analysis from the OMC in row order:

* ``sensitivity`` — :func:`analysis.sensitivity.sobol_analysis` on the stacked Saltelli sample
  :func:`sample` returned (``n (d + 2)`` rows, the same seed): the function it calls returns
  the stored OMC, so the indices equal those of a direct library run with that seed;
* ``correlation`` — :func:`analysis.correlation.correlation_matrices` of the OMC over the
  ``n`` Sobol designs and :func:`analysis.correlation.minimal_independent_set` (Spearman).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def sample(kind: str, lb: Sequence[float], ub: Sequence[float], n: int, seed: int) -> np.ndarray:
    """The designs of a study ``(rows, d)`` within ``[lb, ub]`` (catalogue SI units)."""
    lo, hi = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    if kind == "sensitivity":
        from analysis.sensitivity import saltelli_sample

        return lo + saltelli_sample(lo.size, n, seed) * (hi - lo)
    if kind == "correlation":
        from analysis.correlation import sobol_design

        return sobol_design(lo, hi, n, seed)
    raise ValueError(f"kind: unknown study '{kind}'")


def _plain(a: np.ndarray) -> list:
    return [[None if not math.isfinite(v) else float(v) for v in row] for row in np.asarray(a)]


def study_result(
    kind: str,
    designs: np.ndarray,
    omc: np.ndarray,
    omc_names: Sequence[str],
    cv_names: Sequence[str],
    lb: Sequence[float],
    ub: Sequence[float],
    *,
    n: int,
    seed: int,
    n_bootstrap: int = 200,
    conf: float = 0.95,
    threshold: float = 0.9,
) -> dict:
    """The analysis of a study from its designs and OMC (rows in :func:`sample` order).

    Raises ValueError if ``designs`` is not the sample of ``kind``, ``n`` and ``seed``.
    """
    expected = sample(kind, lb, ub, n, seed)
    if not np.array_equal(expected, designs):
        raise ValueError("the stored designs are not the study's sample")
    if kind == "sensitivity":
        from analysis.sensitivity import recommend, sobol_analysis, to_json

        res = sobol_analysis(lambda _x: omc, list(cv_names), lb, ub, n=n, seed=seed,
                             n_bootstrap=n_bootstrap, conf=conf,
                             output_names=list(omc_names))  # fmt: skip
        out = to_json(res)
        rec = recommend(res)
        out["recommendation"] = rec.text
        return out
    from analysis.correlation import correlation_matrices, minimal_independent_set

    mats = correlation_matrices(omc, list(omc_names))
    chosen = minimal_independent_set(mats["spearman"], list(omc_names), threshold)
    return {
        "names": list(omc_names),
        "pearson": _plain(mats["pearson"]),
        "spearman": _plain(mats["spearman"]),
        "threshold": threshold,
        "minimal_set": list(chosen.kept),
        "dropped": [{"name": d.name, "kept": d.kept, "r": d.r} for d in chosen.dropped],
        "cvs": list(cv_names),
        "n": n,
    }
