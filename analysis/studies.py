"""Analyses run as service jobs ("studies"): the sample to simulate and the result from its OMC.

A study job is one generation whose individuals are the sample designs, evaluated by the same
coordinator and executors as an optimization (batched ``sim.evaluate``). When every row is
stored, :func:`study_result` computes the analysis from the OMC in row order:

* ``sensitivity`` — :func:`analysis.sensitivity.sobol_analysis` on the stacked Saltelli sample
  :func:`sample` returned (``n (d + 2)`` rows, the same seed): the function it calls returns
  the stored OMC, so the indices equal those of a direct library run with that seed;
* ``correlation`` — :func:`analysis.correlation.correlation_matrices` of the OMC over the
  ``n`` Sobol designs and :func:`analysis.correlation.minimal_independent_set` (Spearman);
* ``metamodel`` — :func:`analysis.metamodel.fit_metamodel` on the ``n`` Sobol designs (CV
  bounds as the input scaling): the k-fold figures per OMC (Table VIII) and the quality
  gate's verdict, i.e. for which OMC of this design space a meta-model may stand in for
  the simulator. The trained networks are not stored (``tireopt metamodel train`` writes
  them); the job answers whether training one is worth it and what it achieves.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from analysis.correlation import correlation_matrices, minimal_independent_set, sobol_design
from analysis.sensitivity import recommend, saltelli_sample, sobol_analysis, to_json


def sample(kind: str, lb: Sequence[float], ub: Sequence[float], n: int, seed: int) -> np.ndarray:
    """The designs of a study ``(rows, d)`` within ``[lb, ub]`` (catalogue SI units)."""
    lo, hi = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    if kind == "sensitivity":
        return lo + saltelli_sample(lo.size, n, seed) * (hi - lo)
    if kind in ("correlation", "metamodel"):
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
    model: str = "mlp",
    folds: int = 5,
) -> dict:
    """The analysis of a study from its designs and OMC (rows in :func:`sample` order).

    Raises ValueError if ``designs`` is not the sample of ``kind``, ``n`` and ``seed``.
    """
    expected = sample(kind, lb, ub, n, seed)
    if not np.array_equal(expected, designs):
        raise ValueError("the stored designs are not the study's sample")
    if kind == "sensitivity":
        res = sobol_analysis(lambda _x: omc, list(cv_names), lb, ub, n=n, seed=seed,
                             n_bootstrap=n_bootstrap, conf=conf,
                             output_names=list(omc_names))  # fmt: skip
        out = to_json(res)
        rec = recommend(res)
        out["recommendation"] = rec.text
        return out
    if kind == "metamodel":
        # deferred: start-up: scikit-learn loads only when a meta-model is fitted
        from analysis.metamodel import fit_metamodel

        mm = fit_metamodel(designs, omc, list(cv_names), list(omc_names), kind=model,
                           lb=lb, ub=ub, k=folds, seed=seed)  # fmt: skip
        return {
            "model": model,
            "folds": folds,
            "n": n,
            "cvs": list(cv_names),
            "quality": {o: mm.quality[o].to_dict() for o in omc_names},
            "verdicts": {o: mm.verdicts[o].to_dict() for o in omc_names},
            "gated": [o for o in omc_names if mm.verdicts[o].accepted],
            "gate": mm.gate.to_dict(),
        }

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
