"""Correlation of objective maneuver criteria (OMC) over a tire design of experiments.

The method keeps only OMC (and maneuvers) that carry independent information:
two criteria that move together over the CV design space steer the optimizer
the same way, so one of them is redundant. Here:

* :func:`doe_omc` -- a scrambled Sobol' design of the CVs within their default
  bounds, simulated in **one** :func:`sim.evaluate` call -> ``(n, k)`` OMC matrix;
* :func:`correlation_matrices` -- Pearson and Spearman matrices, NaN-safe
  (pairwise-complete rows);
* :func:`minimal_independent_set` -- greedy removal of one of each pair with
  ``|r| > threshold``;
* :func:`group_correlations` -- mean ``|r|`` between groups (maneuvers' OMC);
* :func:`heatmap_png` -- annotated matrix plot.

Coefficients
------------
For the ``m`` rows where both columns ``x, y`` are finite:

* Pearson ``r = sum (x - x̄)(y - ȳ) / sqrt(sum (x - x̄)^2 sum (y - ȳ)^2)``
  (Pearson 1895); it measures *linear* association;
* Spearman ``rho`` = Pearson ``r`` of the ranks (average ranks for ties,
  :func:`scipy.stats.rankdata`) of the same ``m`` rows (Spearman 1904); it
  measures *monotone* association and is robust to the non-linear but
  monotone relations common between OMC.

The ranks are taken over each pair's complete rows (not over the whole column),
so with no NaN the result equals ``numpy.corrcoef`` / ``scipy.stats.spearmanr``.
A pair with fewer than :data:`MIN_PAIRS` complete rows, or where a column is
constant on them, has ``r = NaN`` (undefined); the diagonal of a non-constant
column is 1.

References
----------
* Pearson, K. (1895): Notes on regression and inheritance in the case of two
  parents. Proc. R. Soc. Lond. 58, 240-242.
* Spearman, C. (1904): The proof and measurement of association between two
  things. Am. J. Psychol. 15(1), 72-101.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.stats import qmc, rankdata

from analysis.sensitivity import table_heatmap_png
from sim.evaluation import evaluate
from sim.omc import get_omc
from sim.tire.cv_catalogue import validate_cv_selection
from sim.vehicle.parameters import DEFAULT_VEHICLE

if TYPE_CHECKING:
    from sim.evaluation import Evaluation
    from sim.maneuvers.runner import ManeuverSpec
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

#: Fewest pairwise-complete rows for a defined coefficient.
MIN_PAIRS = 3
#: Default redundancy threshold on |r|.
THRESHOLD = 0.9


# ---------------------------------------------------------------------------------- coefficients
def _is_constant(x: np.ndarray) -> bool:
    """True if the spread of ``x`` is at rounding level of its magnitude (or zero)."""
    return bool(np.ptp(x) <= 1e-12 * np.abs(x).max())


def _pearson_pair(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson r of two equally long finite vectors; NaN if one is constant."""
    if _is_constant(x) or _is_constant(y):
        return float("nan")
    if np.array_equal(x, y):  # r = 1 by definition, without rounding
        return 1.0
    dx, dy = x - x.mean(), y - y.mean()
    r = float(dx @ dy) / np.sqrt(float(dx @ dx) * float(dy @ dy))
    return float(np.clip(r, -1.0, 1.0))


def correlation_matrices(
    X: np.ndarray, names: Sequence[str], *, min_pairs: int = MIN_PAIRS
) -> dict[str, Any]:
    """Pearson and Spearman correlation matrices, pairwise-complete.

    Parameters
    ----------
    X:
        ``(n, k)`` observations (rows) of ``k`` variables (columns), NaN/inf
        where missing; any units (both coefficients are scale-free).
    names:
        The ``k`` column names.
    min_pairs:
        Fewest complete rows a pair needs (else NaN).

    Returns
    -------
    dict
        ``{"pearson": (k, k), "spearman": (k, k), "n_pairs": (k, k) int,
        "names": [...]}``; symmetric, coefficients in ``[-1, 1]`` or NaN (see
        the module docstring).

    Raises
    ------
    ValueError
        ``X`` not 2-D, or ``names`` not one per column.
    """
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        raise ValueError(f"X: expected an (n, k) array, got shape {X.shape}")
    names = list(names)
    n, k = X.shape
    if len(names) != k:
        raise ValueError(f"names: {len(names)} names for {k} columns")
    finite = np.isfinite(X)
    pearson = np.full((k, k), np.nan)
    spearman = np.full((k, k), np.nan)
    counts = np.zeros((k, k), dtype=int)
    complete = bool(finite.all())
    ranks = rankdata(X, axis=0) if complete and n else X  # same rows for every pair
    for i in range(k):
        for j in range(i, k):
            m = finite[:, i] & finite[:, j]
            c = int(m.sum())
            counts[i, j] = counts[j, i] = c
            if c < max(min_pairs, 2):
                continue
            x, y = X[m, i], X[m, j]
            p = _pearson_pair(x, y)
            if complete:
                rx, ry = ranks[:, i], ranks[:, j]
            else:
                rx, ry = rankdata(x), rankdata(y)
            s = _pearson_pair(rx, ry) if np.isfinite(p) else float("nan")
            pearson[i, j] = pearson[j, i] = p
            spearman[i, j] = spearman[j, i] = s
    return {"pearson": pearson, "spearman": spearman, "n_pairs": counts, "names": names}


# ------------------------------------------------------------------------------- independent set
@dataclass(frozen=True)
class DroppedPair:
    """A variable dropped because it correlates with a kept one.

    Attributes
    ----------
    name:
        The dropped variable.
    kept:
        The kept variable it is most strongly correlated with.
    r:
        Their (signed) coefficient.
    """

    name: str
    kept: str
    r: float


@dataclass(frozen=True)
class IndependentSet:
    """Result of :func:`minimal_independent_set`.

    Attributes
    ----------
    kept:
        Variables kept, in the order they were considered.
    dropped:
        Dropped variables with their partner and ``r``, in the order dropped.
    threshold:
        The ``|r|`` threshold used.
    """

    kept: tuple[str, ...]
    dropped: tuple[DroppedPair, ...]
    threshold: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"kept": list(self.kept), "threshold": self.threshold,
                "dropped": [{"name": d.name, "kept": d.kept, "r": d.r}
                            for d in self.dropped]}  # fmt: skip


def minimal_independent_set(
    matrix: np.ndarray,
    names: Sequence[str],
    threshold: float = THRESHOLD,
    priority: Sequence[str] | None = None,
) -> IndependentSet:
    """Greedy subset in which no two variables have ``|r| > threshold``.

    Rule: the variables are visited in priority order -- first the names in
    ``priority`` (most important first), then the remaining ones in the order
    of ``names``. A visited variable is kept if ``|r| <= threshold`` with every
    variable kept so far, otherwise dropped and recorded with the kept variable
    of largest ``|r|`` (tie: the one kept first). So of each redundant pair the
    earlier / higher-priority one survives. A NaN coefficient (constant column,
    too few complete rows) never counts as redundancy.

    The result is a maximal independent set for this order, not necessarily the
    largest possible one (that is the NP-hard maximum independent set of the
    ``|r| > threshold`` graph); the order makes it reproducible and lets the
    user protect the criteria they care about.

    Parameters
    ----------
    matrix:
        ``(k, k)`` correlation matrix (Pearson or Spearman).
    names:
        The ``k`` variable names.
    threshold:
        Redundancy threshold on ``|r|``, in ``[0, 1]``.
    priority:
        Names to visit first, most important first (each must be in ``names``).

    Returns
    -------
    IndependentSet
        ``kept`` and ``dropped`` (with partners and ``r``).

    Raises
    ------
    ValueError
        Shape mismatch, threshold outside ``[0, 1]``, unknown or duplicated
        priority names.
    """
    matrix = np.asarray(matrix, dtype=float)
    names = list(names)
    k = len(names)
    if matrix.shape != (k, k):
        raise ValueError(f"matrix: expected ({k}, {k}) for {k} names, got {matrix.shape}")
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold: must lie in [0, 1], got {threshold}")
    index = {n: i for i, n in enumerate(names)}
    first = list(priority or [])
    unknown = [p for p in first if p not in index]
    if unknown:
        raise ValueError(f"priority: unknown name(s) {', '.join(map(repr, unknown))}")
    if len(set(first)) != len(first):
        raise ValueError("priority: a name is listed more than once")
    order = [index[p] for p in first] + [i for i in range(k) if names[i] not in set(first)]
    kept: list[int] = []
    dropped: list[DroppedPair] = []
    for i in order:
        r = matrix[i, kept] if kept else np.empty(0)
        a = np.where(np.isfinite(r), np.abs(r), -np.inf)
        if a.size and a.max() > threshold:
            p = int(np.argmax(a))  # first maximum = kept first
            dropped.append(DroppedPair(names[i], names[kept[p]], float(r[p])))
        else:
            kept.append(i)
    return IndependentSet(tuple(names[i] for i in kept), tuple(dropped), float(threshold))


# --------------------------------------------------------------------------------------- groups
def groups_by_maneuver(names: Sequence[str]) -> dict[str, list[str]]:
    """OMC names grouped by their maneuver (catalogue order of first appearance)."""

    groups: dict[str, list[str]] = {}
    for n in names:
        groups.setdefault(get_omc(n).maneuver, []).append(n)
    return groups


def group_correlations(
    matrix: np.ndarray, names: Sequence[str], groups: Mapping[str, Sequence[str]]
) -> dict[str, Any]:
    """Mean ``|r|`` between and within groups of variables (e.g. maneuvers' OMC).

    Between groups ``g != h``: the mean of ``|r_ij|`` over all ``i`` in ``g``,
    ``j`` in ``h``; within ``g`` (diagonal): the mean over distinct pairs of
    ``g`` (NaN for a one-member group). NaN coefficients are skipped; a block
    with none defined is NaN. A high between-group value says one maneuver's
    criteria largely repeat another's.

    Parameters
    ----------
    matrix:
        ``(k, k)`` correlation matrix.
    names:
        The ``k`` variable names.
    groups:
        Group name -> member names (each member must be in ``names``).

    Returns
    -------
    dict
        ``{"groups": [...], "mean_abs_r": (g, g) array}``.

    Raises
    ------
    ValueError
        Shape mismatch, an unknown member or an empty group.
    """
    matrix = np.asarray(matrix, dtype=float)
    names = list(names)
    k = len(names)
    if matrix.shape != (k, k):
        raise ValueError(f"matrix: expected ({k}, {k}) for {k} names, got {matrix.shape}")
    index = {n: i for i, n in enumerate(names)}
    labels = list(groups)
    members: list[list[int]] = []
    for g in labels:
        idx = []
        for n in groups[g]:
            if n not in index:
                raise ValueError(f"groups: {g!r} member {n!r} is not among the names")
            idx.append(index[n])
        if not idx:
            raise ValueError(f"groups: {g!r} is empty")
        members.append(idx)
    a = np.abs(matrix)
    out = np.full((len(labels), len(labels)), np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN blocks
        for p, gi in enumerate(members):
            for q, gj in enumerate(members):
                block = a[np.ix_(gi, gj)]
                if p == q:
                    block = block[np.triu_indices(len(gi), k=1)]
                out[p, q] = np.nanmean(block) if block.size else np.nan
    return {"groups": labels, "mean_abs_r": out}


# ---------------------------------------------------------------------------------------- plots
def heatmap_png(matrix: np.ndarray, names: Sequence[str], title: str = "correlation") -> bytes:
    """PNG of a correlation matrix, diverging colours on ``[-1, 1]``, values in the
    cells (written while ``k <= 30``)."""
    matrix = np.asarray(matrix, dtype=float)
    return table_heatmap_png(matrix, list(names), list(names), title=title, vmin=-1.0, vmax=1.0,
                             cmap="RdBu_r", colorbar_label="r [-]",
                             annotate=len(names) <= 30)  # fmt: skip


# ------------------------------------------------------------------------------------------ DOE
@dataclass(frozen=True)
class OMCDesign:
    """A simulated design of experiments.

    Attributes
    ----------
    designs:
        ``(n, n_cv)`` CV vectors (catalogue SI units).
    cv_names:
        Their columns.
    evaluation:
        The :class:`sim.evaluation.Evaluation` of all rows (``omc`` SI, NaN
        where missing).
    """

    designs: np.ndarray
    cv_names: tuple[str, ...]
    evaluation: Evaluation

    @property
    def omc(self) -> np.ndarray:
        """``(n, k)`` OMC matrix (SI, NaN where missing)."""
        return self.evaluation.omc

    @property
    def names(self) -> tuple[str, ...]:
        """OMC names (columns of :attr:`omc`)."""
        return self.evaluation.names


def sobol_design(lb: np.ndarray, ub: np.ndarray, n: int, seed: int) -> np.ndarray:
    """``n`` scrambled Sobol' points (``qmc.Sobol(d, rng=seed)``) scaled to ``[lb, ub]``.

    For ``n`` not a power of 2 the first ``n`` points are taken (the balance
    warning of scipy is silenced on purpose: a correlation estimate does not
    need the exact ``2^m`` stratification).
    """
    lb = np.asarray(lb, dtype=float)
    ub = np.asarray(ub, dtype=float)
    eng = qmc.Sobol(d=lb.size, scramble=True, rng=seed)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The balance properties", category=UserWarning)
        u = eng.random(n)
    return lb + u * (ub - lb)


def doe_omc(
    base_tire: MFParameterBatch,
    cvs: Sequence[str],
    maneuvers: Sequence[ManeuverSpec] | None = None,
    n: int = 64,
    seed: int = 0,
    vehicle: VehicleParameters | None = None,
    *,
    omc: Sequence[str] | None = None,
    lb: Sequence[float] | np.ndarray | None = None,
    ub: Sequence[float] | np.ndarray | None = None,
    dt_scale: float = 1.0,
) -> OMCDesign:
    """Sobol' design of the CVs within their bounds, simulated in one call.

    Parameters
    ----------
    base_tire:
        Base tire (batch of 1).
    cvs:
        CV names varied (validated for the base's MF version).
    maneuvers:
        Maneuver names or ``(name, settings)`` pairs; default the maneuvers of
        ``omc``, or :data:`sim.maneuvers.catalogue.DEFAULT_MANEUVERS`.
    n:
        Designs (>= 2; a power of 2 keeps the Sobol' balance).
    seed:
        Seed of the scrambled Sobol' sequence.
    vehicle:
        Vehicle (default mid-size car).
    omc:
        OMC names (default every OMC of the maneuvers).
    lb, ub:
        CV bounds (SI), default the catalogue's.
    dt_scale:
        Factor on the maneuvers' integration steps.

    Returns
    -------
    OMCDesign
        Designs and their evaluation (``.omc`` the ``(n, k)`` matrix).
    """

    if isinstance(n, bool) or int(n) != n or n < 2:
        raise ValueError(f"n: must be an integer >= 2, got {n}")
    names, lo, hi = validate_cv_selection(
        list(cvs), lb, ub, version=base_tire.version, base=base_tire.values
    )
    x = sobol_design(lo, hi, int(n), seed)
    car = DEFAULT_VEHICLE if vehicle is None else vehicle
    ev = evaluate(x, base_tire, car, maneuvers, omc, cv_names=names, dt_scale=dt_scale)
    return OMCDesign(x, names, ev)
