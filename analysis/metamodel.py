"""Neural-network / Gaussian-process meta-models CV -> OMC, their measured quality, a gate.

The method trains a meta-model of the simulator (tire characteristic values, CVs, in; objective
maneuver criteria, OMC, out) on a design of experiments and lets the optimizer use it only
where its measured quality is high enough. This module:

* :func:`make_model` -- the scikit-learn pipeline of one OMC (input scaling, output scaling,
  ``MLPRegressor`` or ``GaussianProcessRegressor``);
* :func:`regression_quality` -- the quality figures of predictions against actual values
  (the method's Table VIII "R values" and more, below);
* :func:`cross_validate_quality` -- those figures from k-fold out-of-fold predictions
  (:func:`sklearn.model_selection.cross_val_predict`) for every OMC;
* :class:`QualityGate` -- which OMC the meta-model may stand in for;
* :func:`fit_metamodel` / :func:`train` -- fit on given data / on a simulated Sobol' DoE
  (:func:`analysis.correlation.doe_omc`), -> :class:`TrainedMetaModel` with
  :meth:`~TrainedMetaModel.save` / :func:`load`.

One model per OMC
-----------------
Every OMC gets its own pipeline (not one multi-output model): the GP's anisotropic length
scales and the network's weights are fitted per criterion (a yaw-rate response time and a
stopping distance do not share smoothness), rows where *that* criterion is missing (NaN: a
failed maneuver, an unmeasurable criterion) are dropped for it alone, and the gate verdict is
per criterion. The cost is ``k`` fits instead of one, negligible at DoE sizes of 10^2-10^3.

Quality figures (for ``m`` finite pairs ``a_i`` actual, ``p_i`` predicted)
-------------------------------------------------------------------------
* Pearson ``R = Σ(a-ā)(p-p̄) / sqrt(Σ(a-ā)² Σ(p-p̄)²)`` -- MATLAB's ``regression(t, y)``
  R value, the method's Table VIII figure. It ignores bias and scale errors.
* Slope ``m`` and intercept ``b`` of the least-squares line ``p = m a + b`` (MATLAB's
  ``regression`` / ``plotregression``): ``m = Σ(a-ā)(p-p̄) / Σ(a-ā)²``, ``b = p̄ - m ā``
  (``b`` in the OMC's SI unit).
* Normalised intercept ``b* = (b + (m - 1) a_min) / (a_max - a_min)``: the intercept of the
  same line in range-normalised coordinates ``(x - a_min)/(a_max - a_min)`` (the method's
  ``Err`` normalisation), i.e. the line's offset from ``p = a`` at the low end of the range,
  as a fraction of the range. Unlike ``b`` it is free of the OMC's unit and offset: a model
  with slope 0.98 and no mean bias has ``b* ≈ 0.01`` whatever the OMC's mean.
* Coefficient of determination ``R² = 1 - Σ(a-p)² / Σ(a-ā)²`` (of the predictions as they
  are, not of a refitted line: ``R² <= R_pearson²``, negative for a model worse than the
  mean).
* ``NRMSE = sqrt(mean((p-a)²)) / (a_max - a_min)``.

With out-of-fold predictions the pooled figures are what MATLAB-style cross-validation
reports; scikit-learn warns that pooled out-of-fold predictions "may not be a valid way to
measure generalization performance", so the per-fold R² (minimum and mean over the folds of
the same split) are reported alongside.

References
----------
* MathWorks: ``regression`` -- linear regression of targets and outputs (R, m, b),
  https://uk.mathworks.com/help/deeplearning/ref/regression.html.
* scikit-learn 1.9: ``MLPRegressor`` ("for small datasets ... 'lbfgs' can converge faster and
  perform better"), ``GaussianProcessRegressor``, ``cross_val_predict``.
* Jin, Y. (2005): A comprehensive survey of fitness approximation in evolutionary
  computation. Soft Computing 9, 3-12 (never let a surrogate run unchecked).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import hashlib
import json
import math
import pickle
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import joblib
import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.compose import TransformedTargetRegressor
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from sklearn.model_selection import KFold, cross_val_predict
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

from analysis.correlation import doe_omc
from sim.evaluation import STATUS_LABELS
from sim.maneuvers.catalogue import DEFAULT_MANEUVERS
from sim.maneuvers.runner import resolve
from sim.omc import get_omc
from sim.tire.cv_catalogue import validate_cv_selection
from sim.vehicle.parameters import DEFAULT_VEHICLE

if TYPE_CHECKING:
    from sim.maneuvers.runner import ManeuverSpec
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

Kind = Literal["mlp", "gp"]
#: Model kinds :func:`make_model` builds.
KINDS: tuple[str, ...] = ("mlp", "gp")
#: File names written by :meth:`TrainedMetaModel.save`.
MODEL_FILE, QUALITY_FILE = "model.pkl", "quality.json"
#: Format version of the pickled :class:`TrainedMetaModel`.
FORMAT_VERSION = 1

#: Defaults of the MLP: one tanh layer (smooth targets), L-BFGS for small data (the notes'
#: scikit-learn quote), mild L2 penalty, enough iterations to converge on 10^2-10^3 rows.
MLP_DEFAULTS: dict[str, Any] = {
    "hidden_layer_sizes": (32,),
    "activation": "tanh",
    "solver": "lbfgs",
    "alpha": 1e-4,
    "max_iter": 5000,
    "tol": 1e-8,
}


# --------------------------------------------------------------------------------- pipeline
class BoundsScaler(TransformerMixin, BaseEstimator):
    """Map inputs from the box ``[lb, ub]`` to ``[-1, 1]``: ``u = 2 (x - lb)/(ub - lb) - 1``.

    Scaling to the CV bounds (not to the sample's own spread) keeps the input scale of a model
    independent of the DoE that trained it; every CV is O(1) whatever its SI unit.

    Parameters
    ----------
    lb, ub:
        Lower and upper bounds per input (any unit, ``lb < ub``).
    """

    def __init__(self, lb: Sequence[float] = (), ub: Sequence[float] = ()) -> None:
        self.lb = lb
        self.ub = ub

    def fit(self, X: np.ndarray, y: np.ndarray | None = None) -> BoundsScaler:
        """Check the bounds against ``X``'s columns (nothing is learned)."""
        lo, hi = np.asarray(self.lb, dtype=float), np.asarray(self.ub, dtype=float)
        X = np.asarray(X, dtype=float)
        if lo.shape != hi.shape or lo.shape != (X.shape[1],):
            raise ValueError(f"BoundsScaler: {lo.size} bounds for {X.shape[1]} inputs")
        if not np.all(hi > lo):
            raise ValueError("BoundsScaler: every ub must exceed its lb")
        self.n_features_in_ = X.shape[1]
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        """``2 (X - lb)/(ub - lb) - 1``."""
        lo, hi = np.asarray(self.lb, dtype=float), np.asarray(self.ub, dtype=float)
        return 2.0 * (np.asarray(X, dtype=float) - lo) / (hi - lo) - 1.0


def make_model(
    kind: Kind = "mlp",
    *,
    n_inputs: int | None = None,
    lb: Sequence[float] | np.ndarray | None = None,
    ub: Sequence[float] | np.ndarray | None = None,
    random_state: int = 0,
    **params: Any,
) -> Pipeline:
    """The (unfitted) pipeline of one OMC: input scaling -> output-scaled regressor.

    Parameters
    ----------
    kind:
        ``"mlp"``: :class:`~sklearn.neural_network.MLPRegressor` with :data:`MLP_DEFAULTS`
        (``params`` override them, e.g. ``max_iter=2``). ``"gp"``:
        :class:`~sklearn.gaussian_process.GaussianProcessRegressor` with the kernel
        ``C · RBF(ℓ_1..ℓ_d) + White`` (anisotropic: one length scale per input, bounds
        ``[1e-2, 1e2]`` in the scaled inputs; ``C`` in ``[1e-2, 1e4]`` -- a nearly linear
        OMC has long length scales and a large ``C``; white noise ``[1e-10, 1e-1]`` of the
        standardised output's variance -- simulator outputs are deterministic but carry
        integration and extraction noise), 3 optimizer restarts; ``params`` override the
        regressor's arguments (e.g. ``kernel=...``, ``n_restarts_optimizer=0``). The fit
        is O(n³): seconds per OMC at n = 256, so GP models suit DoEs of 10²-10³ rows.
    n_inputs:
        Number of inputs ``d`` (needed for the GP's length scales unless ``lb`` is given).
    lb, ub:
        Input bounds (SI): inputs are scaled to ``[-1, 1]`` on them (:class:`BoundsScaler`);
        without them a :class:`~sklearn.preprocessing.StandardScaler` fitted on the data.
    random_state:
        Seed of the network's initial weights / the GP's restarts.

    Returns
    -------
    Pipeline
        ``[("inputs", scaler), ("model", TransformedTargetRegressor(regressor,
        transformer=StandardScaler()))]``: the output is standardised (zero mean, unit
        variance over the training rows) before the fit and mapped back on prediction.

    Raises
    ------
    ValueError
        Unknown ``kind``, bounds of different lengths, or a GP without ``n_inputs``/``lb``.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    if (lb is None) != (ub is None):
        raise ValueError("lb, ub: give both or neither")
    if lb is not None:
        lo = np.asarray(lb, dtype=float).reshape(-1)
        hi = np.asarray(ub, dtype=float).reshape(-1)
        if lo.shape != hi.shape:
            raise ValueError(f"lb, ub: {lo.size} and {hi.size} values")
        if n_inputs is not None and n_inputs != lo.size:
            raise ValueError(f"n_inputs: {n_inputs}, but {lo.size} bounds")
        n_inputs = lo.size
        scaler: TransformerMixin = BoundsScaler(tuple(lo.tolist()), tuple(hi.tolist()))
    else:
        scaler = StandardScaler()
    if kind == "mlp":
        regressor: BaseEstimator = MLPRegressor(
            **{**MLP_DEFAULTS, "random_state": random_state, **params}
        )
    else:
        if n_inputs is None:
            raise ValueError("gp: n_inputs (or lb/ub) is needed for the anisotropic kernel")
        kernel = ConstantKernel(1.0, (1e-2, 1e4)) * RBF(
            np.ones(n_inputs), length_scale_bounds=(1e-2, 1e2)
        ) + WhiteKernel(1e-4, (1e-10, 1e-1))
        gp_args = {"kernel": kernel, "alpha": 1e-10, "n_restarts_optimizer": 3,
                   "normalize_y": False, "random_state": random_state}  # fmt: skip
        regressor = GaussianProcessRegressor(**{**gp_args, **params})
    return Pipeline([
        ("inputs", scaler),
        ("model", TransformedTargetRegressor(regressor=regressor, transformer=StandardScaler())),
    ])  # fmt: skip


# ---------------------------------------------------------------------------------- figures
@dataclass(frozen=True)
class Quality:
    """Quality figures of one OMC's predictions (module docstring for the definitions).

    Attributes
    ----------
    n:
        Finite (actual, predicted) pairs used.
    n_missing:
        Rows dropped because the actual value is missing (NaN/inf).
    r:
        Pearson R [-] (NaN if a side is constant or ``n < 3``).
    slope, intercept:
        Line ``predicted = slope · actual + intercept`` (intercept in the OMC's SI unit).
    intercept_frac:
        Normalised intercept ``b*`` [-] (fraction of the actual range).
    r2:
        Coefficient of determination [-].
    nrmse:
        RMSE / (max - min of actual) [-].
    rmse:
        Root-mean-square error [SI unit of the OMC].
    actual_range:
        ``max - min`` of the actual values [SI].
    fold_r2_min, fold_r2_mean:
        Minimum and mean of the per-fold R² (NaN when not from cross-validation).
    folds:
        Number of folds (0: not from cross-validation).
    """

    n: int
    n_missing: int
    r: float
    slope: float
    intercept: float
    intercept_frac: float
    r2: float
    nrmse: float
    rmse: float
    actual_range: float
    fold_r2_min: float = math.nan
    fold_r2_mean: float = math.nan
    folds: int = 0

    def to_dict(self) -> dict[str, float | int | None]:
        """JSON-ready (NaN -> ``None``)."""
        return {k: _num(v) for k, v in asdict(self).items()}


def _num(v: float | int) -> float | int | None:
    if isinstance(v, int | np.integer):
        return int(v)
    return None if not math.isfinite(float(v)) else float(v)


def _r2(a: np.ndarray, p: np.ndarray) -> float:
    ss_tot = float(np.sum((a - a.mean()) ** 2))
    if a.size < 2 or ss_tot <= 0.0:
        return math.nan
    return 1.0 - float(np.sum((a - p) ** 2)) / ss_tot


def regression_quality(
    actual: np.ndarray, predicted: np.ndarray, *, n_missing: int | None = None
) -> Quality:
    """Pearson R, regression slope/intercept, R², NRMSE of ``predicted`` against ``actual``.

    Parameters
    ----------
    actual, predicted:
        ``(m,)`` values (same unit); pairs where either is non-finite are dropped.
    n_missing:
        Recorded as :attr:`Quality.n_missing` (default: the number of dropped pairs).

    Returns
    -------
    Quality
        Figures as defined in the module docstring; undefined ones NaN (fewer than 3 pairs,
        constant actual values; R also for constant predictions).

    Examples
    --------
    Perfect predictions give R = 1, slope 1, intercept 0, R² = 1, NRMSE = 0; predictions
    ``2 a`` give slope 2 and intercept 0.
    """
    a = np.asarray(actual, dtype=float).reshape(-1)
    p = np.asarray(predicted, dtype=float).reshape(-1)
    if a.shape != p.shape:
        raise ValueError(f"actual and predicted: {a.size} and {p.size} values")
    ok = np.isfinite(a) & np.isfinite(p)
    dropped = int(a.size - ok.sum())
    a, p = a[ok], p[ok]
    nan = math.nan
    miss = dropped if n_missing is None else int(n_missing)
    if a.size < 3:
        return Quality(int(a.size), miss, nan, nan, nan, nan, nan, nan, nan, nan)
    span = float(a.max() - a.min())
    rmse = float(np.sqrt(np.mean((p - a) ** 2)))
    da, dp = a - a.mean(), p - p.mean()
    saa, spp, sap = float(da @ da), float(dp @ dp), float(da @ dp)
    if span <= 1e-12 * max(float(np.abs(a).max()), 1e-300) or saa <= 0.0:
        return Quality(int(a.size), miss, nan, nan, nan, nan, nan, nan, rmse, span)
    slope = sap / saa
    intercept = float(p.mean() - slope * a.mean())
    r = nan if spp <= 0.0 else float(np.clip(sap / math.sqrt(saa * spp), -1.0, 1.0))
    if np.array_equal(a, p):  # exact, without rounding
        r, slope, intercept = 1.0, 1.0, 0.0
    b_star = (intercept + (slope - 1.0) * float(a.min())) / span
    return Quality(int(a.size), miss, r, float(slope), intercept, float(b_star),
                   _r2(a, p), rmse / span, rmse, span)  # fmt: skip


def _one_blas_thread() -> threadpool_limits:
    """Context: BLAS on one thread. The matrices here are small (n <= a few 1000); with two
    OpenBLAS threads on a loaded 2-core machine a 128 x 128 Cholesky took ~100 ms instead of
    ~1 ms (measured: one GP fit 4.6 s -> 0.12 s)."""
    return threadpool_limits(limits=1, user_api="blas")


@functools.cache
def keep_freed_memory() -> bool:
    """Let this process keep the memory it frees (glibc ``mallopt``; once per process).

    A GP likelihood evaluation with an anisotropic kernel allocates its ``n × n × d``
    gradient (2.8 MB for a DoE of 128 in 21 CVs) and frees it again; glibc hands such blocks
    back to the kernel each time (its mmap and trim thresholds), and the page faults of the
    next allocation took as long as the fit itself here (4 OMC, 5 folds: 16.3 s, 7.5 s of
    them in the kernel; 8.2 s with the thresholds at 64 and 256 MiB). Returns False where
    ``mallopt`` is not available (not glibc): nothing changes there."""

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3  # glibc's malloc.h
    return bool(mallopt(m_mmap_threshold, 64 << 20)) and bool(mallopt(m_trim_threshold, 256 << 20))


def quiet_fit(model: BaseEstimator, X: np.ndarray, y: np.ndarray) -> BaseEstimator:
    """Fit with scikit-learn's convergence warnings silenced: the gate, not the optimizer's
    convergence flag, judges a model (an under-trained network is *meant* to fail it)."""
    keep_freed_memory()
    with warnings.catch_warnings(), _one_blas_thread():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return model.fit(X, y)


def cross_validate_quality(
    model: BaseEstimator,
    X: np.ndarray,
    Y: np.ndarray,
    names: Sequence[str],
    k: int = 5,
    seed: int = 0,
) -> dict[str, Quality]:
    """k-fold out-of-fold quality of ``model`` for every output column.

    For each column ``j`` separately, the rows with a finite ``Y[:, j]`` are split by
    ``KFold(k, shuffle=True, random_state=seed)``; a clone of ``model`` is fitted on ``k - 1``
    folds and predicts the held-out one (:func:`~sklearn.model_selection.cross_val_predict`
    with that split); :func:`regression_quality` of the pooled out-of-fold predictions, plus
    the per-fold R² of the same split.

    Missing outputs: rows where ``Y[:, j]`` is NaN/inf are excluded for column ``j`` only
    (counted in :attr:`Quality.n_missing`). A model trained that way predicts a finite value
    where the simulator fails; the gate's ``max_missing_frac`` keeps it away from OMC that
    fail often.

    Parameters
    ----------
    model:
        Unfitted single-output estimator (e.g. :func:`make_model`), cloned per fold.
    X:
        ``(n, d)`` inputs (CVs, SI).
    Y:
        ``(n, k_out)`` outputs (OMC, SI; NaN where missing).
    names:
        ``k_out`` output names.
    k:
        Folds (>= 2).
    seed:
        Seed of the fold shuffle.

    Returns
    -------
    dict[str, Quality]
        Per output; all-NaN figures when fewer than ``max(k, 3)`` rows are finite.
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 1:
        Y = Y[:, None]
    names = list(names)
    if X.ndim != 2 or Y.shape[0] != X.shape[0] or Y.shape[1] != len(names):
        raise ValueError(f"X {X.shape}, Y {Y.shape} and {len(names)} names do not match")
    if isinstance(k, bool) or int(k) != k or k < 2:
        raise ValueError(f"k: must be an integer >= 2, got {k}")
    nan = math.nan
    out: dict[str, Quality] = {}
    for j, name in enumerate(names):
        ok = np.isfinite(Y[:, j])
        xs, ys = X[ok], Y[ok, j]
        missing = int((~ok).sum())
        if ys.size < max(k, 3):
            out[name] = regression_quality(ys[:0], ys[:0], n_missing=missing)
            continue
        folds = list(KFold(int(k), shuffle=True, random_state=seed).split(xs))
        with warnings.catch_warnings(), _one_blas_thread():
            warnings.simplefilter("ignore", ConvergenceWarning)
            pred = cross_val_predict(clone(model), xs, ys, cv=folds)
        q = regression_quality(ys, pred, n_missing=missing)
        fold_r2 = np.array([_r2(ys[test], pred[test]) for _, test in folds])
        fold_r2 = fold_r2[np.isfinite(fold_r2)]
        lo, mean = (float(fold_r2.min()), float(fold_r2.mean())) if fold_r2.size else (nan, nan)
        out[name] = Quality(**{**asdict(q), "folds": int(k), "fold_r2_min": lo,
                               "fold_r2_mean": mean})  # fmt: skip
    return out


# ------------------------------------------------------------------------------------- gate
@dataclass(frozen=True)
class GateVerdict:
    """Whether the meta-model may stand in for one OMC, and why not."""

    accepted: bool
    reasons: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"accepted": self.accepted, "reasons": list(self.reasons)}


@dataclass(frozen=True)
class QualityGate:
    """Acceptance thresholds on cross-validated :class:`Quality` (all must hold per OMC).

    Defaults (strict on purpose; Table IX of the method: an ungated ANN claimed 0.99 % error
    where the simulator gave 15 %):

    * ``min_r = 0.99`` -- Pearson R, the method's Table VIII figure: a linear map of the
      predictions explains >= 98 % of the OMC's variance. Necessary, not sufficient (blind
      to bias and scale), hence the next four.
    * ``min_r2 = 0.98`` -- the predictions *as they are* explain >= 98 % (``R² <= R²_pearson``;
      catches a biased or mis-scaled model with R ≈ 1).
    * ``max_nrmse = 0.03`` -- RMSE <= 3 % of the OMC's range. For an OMC spread uniformly over
      its range (std = range/√12) this is RMSE <= 0.10 std, i.e. R² >= 0.99; for a skewed OMC
      (a few outliers stretch the range) R² is the binding figure. 3 % of the range is a
      3 %·w_i term of the method's ``Err``: the model can rank designs whose errors differ by
      more than that, not certify ``Err < 1 %`` -- the surrogate loop re-simulates the best
      individuals and the final answer (:mod:`analysis.surrogate_optimization`).
    * ``slope = (0.95, 1.05)`` -- out-of-fold predictions of a smoothing model shrink towards
      the mean (slope < 1); at most 5 % either way.
    * ``max_abs_intercept_frac = 0.03`` -- the normalised intercept ``b*`` (the regression
      line's offset at the low end of the range) <= 3 % of the range, the same scale as the
      NRMSE limit; with the slope limit this bounds the line's offset over the whole range.
    * ``min_samples = 16`` -- finite DoE rows: with k = 5 folds each held-out fold has >= 3
      rows, and the 95 % interval of R = 0.99 (Fisher z) at n = 16 is [0.97, 0.997].
    * ``max_missing_frac = 0.1`` -- at most 10 % of the DoE rows missing: the model predicts
      finite values where the simulator fails, so it must not stand in for a criterion that
      fails often.
    """

    min_r: float = 0.99
    min_r2: float = 0.98
    max_nrmse: float = 0.03
    slope: tuple[float, float] = (0.95, 1.05)
    max_abs_intercept_frac: float = 0.03
    min_samples: int = 16
    max_missing_frac: float = 0.1

    def verdict(self, q: Quality) -> GateVerdict:
        """The verdict on one OMC's figures (NaN figures fail)."""
        why: list[str] = []

        def low(value: float, limit: float, label: str) -> None:
            if not (math.isfinite(value) and value >= limit):
                why.append(f"{label} {value:.4g} < {limit:g}")

        def high(value: float, limit: float, label: str) -> None:
            if not (math.isfinite(value) and value <= limit):
                why.append(f"{label} {value:.4g} > {limit:g}")

        if q.n < self.min_samples:
            why.append(f"n {q.n} < {self.min_samples} finite rows")
        total = q.n + q.n_missing
        if total and q.n_missing / total > self.max_missing_frac:
            why.append(f"missing {q.n_missing}/{total} > {self.max_missing_frac:.0%}")
        low(q.r, self.min_r, "R")
        low(q.r2, self.min_r2, "R²")
        high(q.nrmse, self.max_nrmse, "NRMSE")
        lo, hi = self.slope
        if not (math.isfinite(q.slope) and lo <= q.slope <= hi):
            why.append(f"slope {q.slope:.4g} outside [{lo:g}, {hi:g}]")
        high(abs(q.intercept_frac), self.max_abs_intercept_frac, "|b*|")
        return GateVerdict(not why, tuple(why))

    def verdicts(self, quality: Mapping[str, Quality]) -> dict[str, GateVerdict]:
        """Verdict per OMC."""
        return {name: self.verdict(q) for name, q in quality.items()}

    def accepts(self, quality: Mapping[str, Quality]) -> dict[str, bool]:
        """``{omc: accepted}``."""
        return {name: v.accepted for name, v in self.verdicts(quality).items()}

    def reasons(self, quality: Mapping[str, Quality]) -> dict[str, list[str]]:
        """``{omc: [reasons of rejection]}`` (empty list when accepted)."""
        return {name: list(v.reasons) for name, v in self.verdicts(quality).items()}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready thresholds."""
        d = asdict(self)
        d["slope"] = list(self.slope)
        return d


# ------------------------------------------------------------------------------ trained model
@dataclass
class TrainedMetaModel:
    """Fitted per-OMC meta-models with their cross-validated quality and gate verdicts.

    Attributes
    ----------
    kind:
        ``"mlp"`` or ``"gp"``.
    cv_names, omc_names:
        Inputs and outputs (columns of :meth:`predict`).
    lb, ub:
        CV bounds of the DoE (SI); the model is not meant to extrapolate beyond them.
    models:
        ``{omc: fitted Pipeline}`` (each fitted on all finite rows of its OMC).
    quality:
        ``{omc: Quality}`` from k-fold cross-validation.
    verdicts:
        ``{omc: GateVerdict}`` of :attr:`gate`.
    gate:
        Thresholds used.
    n_doe:
        Rows of the training DoE (incl. rows with missing OMC).
    X, Y:
        Training data (kept for refits and the report).
    seed, folds:
        DoE/fold seed and number of folds.
    params:
        Extra regressor arguments given to :func:`make_model`.
    meta:
        Provenance (maneuvers and settings, vehicle, base tire digest, dt_scale, versions).
    """

    kind: str
    cv_names: tuple[str, ...]
    omc_names: tuple[str, ...]
    lb: np.ndarray
    ub: np.ndarray
    models: dict[str, Pipeline]
    quality: dict[str, Quality]
    verdicts: dict[str, GateVerdict]
    gate: QualityGate
    n_doe: int
    X: np.ndarray
    Y: np.ndarray
    seed: int = 0
    folds: int = 5
    params: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def gated(self) -> tuple[str, ...]:
        """The OMC the gate accepted (in :attr:`omc_names` order)."""
        return tuple(n for n in self.omc_names if self.verdicts[n].accepted)

    @property
    def omc_ranges(self) -> np.ndarray:
        """``max - min`` of each OMC over the finite DoE rows (NaN if none) [SI]."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanmax(self.Y, axis=0) - np.nanmin(self.Y, axis=0)

    def predict(self, X: np.ndarray, names: Sequence[str] | None = None) -> np.ndarray:
        """``(n, len(names))`` predicted OMC (SI) for CV rows ``X`` (default all OMC).

        An OMC without a model (fewer than 3 finite training rows) predicts NaN.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != len(self.cv_names):
            raise ValueError(f"X: expected {len(self.cv_names)} CV columns, got {X.shape[1]}")
        cols = list(self.omc_names if names is None else names)
        unknown = [c for c in cols if c not in self.omc_names]
        if unknown:
            raise ValueError(f"predict: not an output of this model: {', '.join(unknown)}")
        out = np.full((X.shape[0], len(cols)), np.nan)
        with _one_blas_thread():
            for j, c in enumerate(cols):
                if c in self.models:  # no model (too few finite rows): NaN
                    out[:, j] = self.models[c].predict(X)
        return out

    def refit(self, X: np.ndarray, Y: np.ndarray, *, cross_validate: bool = True,
              max_rows: int | None = None) -> TrainedMetaModel:  # fmt: skip
        """A new model fitted on this model's data plus ``(X, Y)`` (same kind, params, gate).

        ``max_rows`` keeps only the newest rows (the added ones last). With
        ``cross_validate`` the quality and the verdicts are measured again on the pooled data;
        without, the old figures are carried over (the caller then vouches for the model).
        """
        Xa = np.vstack([self.X, np.atleast_2d(np.asarray(X, dtype=float))])
        Ya = np.vstack([self.Y, np.atleast_2d(np.asarray(Y, dtype=float))])
        if max_rows is not None and Xa.shape[0] > max_rows:
            Xa, Ya = Xa[-max_rows:], Ya[-max_rows:]
        new = fit_metamodel(Xa, Ya, self.cv_names, self.omc_names, kind=self.kind,  # type: ignore[arg-type]
                            lb=self.lb, ub=self.ub, k=self.folds, seed=self.seed,
                            gate=self.gate, cross_validate=cross_validate,
                            meta=dict(self.meta), **self.params)  # fmt: skip
        if not cross_validate:
            new.quality, new.verdicts = dict(self.quality), dict(self.verdicts)
        return new

    def report(self) -> dict[str, Any]:
        """The JSON quality report (Table VIII figures and the gate verdict per OMC)."""
        # deferred: start-up: scikit-learn loads only when a meta-model is fitted
        import sklearn

        return {
            "format": FORMAT_VERSION,
            "kind": self.kind,
            "params": {k: repr(v) for k, v in self.params.items()},
            "cvs": list(self.cv_names),
            "lb": self.lb.tolist(),
            "ub": self.ub.tolist(),
            "omc": list(self.omc_names),
            "n_doe": self.n_doe,
            "seed": self.seed,
            "folds": self.folds,
            "gate": self.gate.to_dict(),
            "gated": list(self.gated),
            "quality": {
                n: {**self.quality[n].to_dict(), **self.verdicts[n].to_dict()}
                for n in self.omc_names
            },
            "meta": self.meta,
            "sklearn": sklearn.__version__,
        }

    def save(self, directory: str | Path) -> tuple[Path, Path]:
        """Write ``directory/model.pkl`` (joblib pickle) and ``directory/quality.json``.

        A pickle executes code when loaded: load only files you wrote (:func:`load`).
        """

        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        model_path, report_path = d / MODEL_FILE, d / QUALITY_FILE
        joblib.dump({"format": FORMAT_VERSION, "model": self}, model_path)
        report_path.write_text(json.dumps(self.report(), indent=2) + "\n", encoding="utf-8")
        return model_path, report_path


def load(path: str | Path) -> TrainedMetaModel:
    """The :class:`TrainedMetaModel` of :meth:`TrainedMetaModel.save` (a file or its directory).

    Raises
    ------
    ValueError
        Not a tireopt meta-model file, or another format version.
    OSError
        The file cannot be read.
    """

    p = Path(path)
    if p.is_dir():
        p = p / MODEL_FILE
    if not p.is_file():
        raise FileNotFoundError(f"no such model file: {p}")
    try:
        data = joblib.load(p)
    except (pickle.UnpicklingError, EOFError, ValueError, KeyError, AttributeError, ImportError,
            TypeError, IndexError) as exc:  # fmt: skip
        raise ValueError(f"{p}: not a tireopt meta-model ({type(exc).__name__})") from None
    if not isinstance(data, dict) or not isinstance(data.get("model"), TrainedMetaModel):
        raise ValueError(f"{p}: not a tireopt meta-model")
    if data.get("format") != FORMAT_VERSION:
        raise ValueError(f"{p}: format {data.get('format')}, expected {FORMAT_VERSION}")
    return data["model"]


def fit_metamodel(
    X: np.ndarray,
    Y: np.ndarray,
    cv_names: Sequence[str],
    omc_names: Sequence[str],
    *,
    kind: Kind = "mlp",
    lb: Sequence[float] | np.ndarray | None = None,
    ub: Sequence[float] | np.ndarray | None = None,
    k: int = 5,
    seed: int = 0,
    gate: QualityGate | None = None,
    cross_validate: bool = True,
    meta: dict[str, Any] | None = None,
    **params: Any,
) -> TrainedMetaModel:
    """Per-OMC models on given data, their k-fold quality and gate verdicts.

    Parameters
    ----------
    X, Y:
        ``(n, d)`` CVs and ``(n, k_out)`` OMC (SI, NaN where missing).
    cv_names, omc_names:
        Column names of ``X`` and ``Y``.
    kind, params:
        Passed to :func:`make_model` (``random_state = seed``).
    lb, ub:
        CV bounds; default the data's own min/max.
    k, seed:
        Folds and their shuffle seed (:func:`cross_validate_quality`).
    gate:
        Thresholds (default :class:`QualityGate()`).
    cross_validate:
        False: skip the k-fold figures (all NaN, every verdict a rejection).
    meta:
        Provenance stored with the model.

    Returns
    -------
    TrainedMetaModel
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 1:
        Y = Y[:, None]
    cv_names, omc_names = tuple(cv_names), tuple(omc_names)
    if X.shape[1] != len(cv_names) or Y.shape != (X.shape[0], len(omc_names)):
        raise ValueError(f"X {X.shape}, Y {Y.shape}: expected {len(cv_names)} CV and "
                         f"{len(omc_names)} OMC columns on the same rows")  # fmt: skip
    if not np.isfinite(X).all():
        raise ValueError("X: CV values must be finite")
    lo = X.min(axis=0) if lb is None else np.asarray(lb, dtype=float).reshape(-1)
    hi = X.max(axis=0) if ub is None else np.asarray(ub, dtype=float).reshape(-1)
    gate = gate or QualityGate()
    template = make_model(kind, lb=lo, ub=hi, random_state=seed, **params)
    keep_freed_memory()
    if cross_validate:
        quality = cross_validate_quality(template, X, Y, omc_names, k=k, seed=seed)
    else:
        quality = {n: regression_quality(np.empty(0), np.empty(0)) for n in omc_names}
    models: dict[str, Pipeline] = {}
    for j, name in enumerate(omc_names):
        ok = np.isfinite(Y[:, j])
        if ok.sum() < 3:
            continue  # no model: nothing to learn from
        models[name] = quiet_fit(clone(template), X[ok], Y[ok, j])
    verdicts = gate.verdicts(quality)
    for name in omc_names:
        if name not in models:
            verdicts[name] = GateVerdict(False, ("fewer than 3 finite rows: no model",))
    return TrainedMetaModel(kind, cv_names, omc_names, lo, hi, models, quality, verdicts, gate,
                            int(X.shape[0]), X, Y, int(seed), int(k), dict(params),
                            dict(meta or {}))  # fmt: skip


def tire_digest(tire: MFParameterBatch) -> str:
    """SHA-256 (hex, first 16 digits) of a tire's version and parameter values (provenance)."""
    h = hashlib.sha256(str(tire.version).encode())
    for name in sorted(tire.values):
        h.update(name.encode())
        h.update(np.ascontiguousarray(tire.values[name], dtype="<f8").tobytes())
    return h.hexdigest()[:16]


def maneuver_records(maneuvers: Sequence[ManeuverSpec]) -> list[list[Any]]:
    """``[[name, settings], ...]`` (JSON-ready, every field) of resolved maneuvers."""

    return [[m.name, m.model_dump()] for m in resolve(list(maneuvers))]


def train(
    base_tire: MFParameterBatch,
    cvs: Sequence[str],
    omc: Sequence[str] | None = None,
    maneuvers: Sequence[ManeuverSpec] | None = None,
    n: int = 128,
    seed: int = 0,
    kind: Kind = "mlp",
    vehicle: VehicleParameters | None = None,
    *,
    k: int = 5,
    gate: QualityGate | None = None,
    dt_scale: float = 1.0,
    **params: Any,
) -> TrainedMetaModel:
    """Simulate a Sobol' DoE of the CVs (default bounds) and fit the gated meta-model.

    Parameters
    ----------
    base_tire:
        Base tire (batch of 1) the CVs are translated onto.
    cvs:
        CV names (inputs).
    omc:
        OMC names (outputs; default every OMC of the maneuvers).
    maneuvers:
        Maneuver names or ``(name, settings)`` pairs (default those the OMC need).
    n:
        DoE size (Sobol' points, a power of 2 keeps the balance); ``n`` simulations.
    seed:
        Seed of the Sobol' scramble, the folds and the models.
    kind, params:
        Model kind and regressor arguments (:func:`make_model`).
    vehicle:
        Vehicle (default mid-size car).
    k:
        Cross-validation folds.
    gate:
        Thresholds (default :class:`QualityGate()`).
    dt_scale:
        Factor on the maneuvers' integration steps.

    Returns
    -------
    TrainedMetaModel
        ``meta`` records the maneuvers with all settings, the vehicle (name and parameters),
        the base tire's :func:`tire_digest`, ``dt_scale`` and the DoE's status counts.
    """

    car = DEFAULT_VEHICLE if vehicle is None else vehicle
    if maneuvers is None:
        maneuvers = (list(dict.fromkeys(get_omc(o).maneuver for o in omc)) if omc is not None
                     else list(DEFAULT_MANEUVERS))  # fmt: skip
    records = maneuver_records(maneuvers)
    names, lo, hi = validate_cv_selection(
        list(cvs), version=base_tire.version, base=base_tire.values
    )
    doe = doe_omc(base_tire, names, records, n=n, seed=seed, vehicle=car, omc=omc,
                  dt_scale=dt_scale)  # fmt: skip
    ev = doe.evaluation
    meta = {
        "maneuvers": records,
        "vehicle": car.name,
        "vehicle_params": car.model_dump(mode="json"),
        "base_tire": tire_digest(base_tire),
        "mf_version": str(base_tire.version),
        "dt_scale": float(dt_scale),
        "status_counts": {lab: int(np.sum(ev.status == c)) for c, lab in STATUS_LABELS.items()},
    }
    return fit_metamodel(doe.designs, doe.omc, names, doe.names, kind=kind, lb=lo, ub=hi, k=k,
                         seed=seed, gate=gate, meta=meta, **params)  # fmt: skip


def out_of_sample_quality(
    model: TrainedMetaModel, X: np.ndarray, Y: np.ndarray
) -> dict[str, Quality]:
    """:func:`regression_quality` of ``model`` on fresh data ``(X, Y)`` per OMC (no refit)."""
    pred = model.predict(X)
    Y = np.asarray(Y, dtype=float)
    return {n: regression_quality(Y[:, j], pred[:, j], n_missing=int(np.sum(~np.isfinite(Y[:, j]))))
            for j, n in enumerate(model.omc_names)}  # fmt: skip
