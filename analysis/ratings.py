"""From drivers' subjective ratings to target OMC (the method's Fig. 1 and Table IV).

The method links what test drivers say to what the simulation measures: for a set of tires
with subjective ratings (one rating per tire, e.g. the drivers' mean on a 1-10 scale), fit
``rating ~ OMC``, find which OMC carry the rating, and turn a desired rating into target OMC
for the optimizer.

Steps (:func:`analyse_ratings`):

1. **Correlations** of every OMC with the rating: Pearson's r and Spearman's ρ with their
   two-sided p-values (:func:`scipy.stats.pearsonr`, :func:`scipy.stats.spearmanr`).
   **Redundant OMC are set aside** before any fit: of each pair with |r| > 0.9 among the
   tires, the one less correlated with the rating
   (:func:`analysis.correlation.minimal_independent_set` with that priority). Few rated
   tires and collinear OMC otherwise give models that trade huge opposite coefficients, and
   proposals that move along directions no real tire takes.
2. **Models.** *Linear*: ridge least squares on the standardised OMC,
   ``rating = b0 + Σ_j b_j (x_j − mean_j) / σ_j``, the ridge term chosen by the least
   leave-one-out error (closed form); ``b_j`` is the rating change per standard deviation
   of OMC j (the standardised sensitivity). *ANN*: the meta-model pipeline of
   :func:`analysis.metamodel.make_model` (MLP, inputs scaled on the observed box). Both are
   judged out of sample (leave-one-out for up to 30 tires, else 5-fold) with the figures of
   :func:`analysis.metamodel.regression_quality` (R, slope, intercept, R², NRMSE).
3. **Sensitivities**: the linear ``b_j`` and their shares ``|b_j| / Σ|b|``; for the ANN the
   Sobol first-order and total indices of the fitted network over the observed OMC box
   (:func:`analysis.sensitivity.sobol_analysis`).
4. **Proposal** for a desired rating ``r*`` (Table IV): the OMC vector ``x`` closest to a
   reference tire in standard deviations, ``min Σ ((x_j − x_ref,j) / σ_j)²``, subject to
   ``model(x) = r*`` and ``min_j ≤ x_j ≤ max_j`` over the data (no extrapolation beyond the
   tires that were rated). For the linear model without active bounds this is the
   projection ``z = z_ref + (r* − r_ref) b / |b|²`` in standardised units; in general SLSQP
   from that point. A rating outside what the model reaches in the box is an error naming
   the reachable range.

Units: OMC in SI as in :mod:`sim.omc` (the targets go straight into a job spec); the rating
in whatever scale the drivers used.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import optimize, stats

from analysis.correlation import correlation_matrices, minimal_independent_set
from analysis.report.figures import _new_figure, figure_png
from analysis.sensitivity import sobol_analysis, to_json
from sim.evaluation import evaluate
from sim.omc import get_omc, omc_names
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import TirError, read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE

#: Leave-one-out cross-validation up to this many tires, else k-fold with k = 5.
LOO_MAX = 30
#: |r| above which of two OMC only the one more correlated with the rating is kept.
REDUNDANT_R = 0.9
#: |model(x) − r*| accepted for a proposal (in rating units, relative to the rating span).
PROPOSAL_TOL = 1e-6
#: Fewest tires a fit needs.
MIN_TIRES = 4


class RatingsError(ValueError):
    """Bad ratings data or request; the message names the file line, column or option."""


# ---------------------------------------------------------------------------- data
@dataclass
class RatingData:
    """``X`` (n, k) OMC values (SI), ``y`` (n,) ratings, ``names`` the k OMC, ``labels`` the
    n tires (a ``label`` column, the ``.tir`` file name, or ``row N``)."""

    names: list[str]
    X: np.ndarray
    y: np.ndarray
    labels: list[str]
    source: str = ""


def _float(text: str, where: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise RatingsError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise RatingsError(f"{where}: {text!r} is not finite")
    return v


def load_ratings_csv(
    path: str | Path,
    rating: str = "rating",
    omc: Sequence[str] | None = None,
    maneuvers: Sequence[str] | None = None,
    vehicle: Any = None,
) -> RatingData:
    """Read a ratings CSV: one row per tire, a ``rating`` column, and either OMC columns
    (names from :mod:`sim.omc`, SI values) or a ``tire`` column with ``.tir`` paths
    (relative to the CSV), whose OMC are simulated (one batch per MF version) on
    ``vehicle`` through ``maneuvers`` (default: the maneuvers of ``omc``, or ramp steer +
    step steer). An optional ``label`` column names the tires.

    Raises
    ------
    RatingsError
        Missing file or column, a non-numeric cell (naming line and column), an unknown OMC
        column, an unreadable ``.tir`` (naming the line of the CSV), or fewer than
        :data:`MIN_TIRES` rows.
    """

    p = Path(path)
    if not p.is_file():
        raise RatingsError(f"--data: no such file {p}")
    with p.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        header = [h.strip() for h in (reader.fieldnames or [])]
        rows = [{(k or "").strip(): (v or "").strip() for k, v in r.items()} for r in reader]
    if rating not in header:
        raise RatingsError(f"{p.name}: no column '{rating}' (columns: {', '.join(header)})")
    if len(rows) < MIN_TIRES:
        raise RatingsError(f"{p.name}: {len(rows)} tires; a fit needs at least {MIN_TIRES}")
    y = np.array([_float(r[rating], f"{p.name} line {i + 2}, column '{rating}'")
                  for i, r in enumerate(rows)])  # fmt: skip
    labels = [r.get("label") or r.get("tire") or f"row {i + 2}" for i, r in enumerate(rows)]
    skip = {rating, "label", "tire"}
    columns = [h for h in header if h not in skip]
    if "tire" in header:
        X, names = _simulate_tires(p, rows, omc, maneuvers, vehicle)
    else:
        if not columns:
            raise RatingsError(f"{p.name}: no OMC columns and no 'tire' column")
        for c in columns:
            try:
                get_omc(c)
            except (KeyError, ValueError):
                raise RatingsError(f"{p.name}: column '{c}' is not an OMC name") from None
        names = list(omc) if omc else columns
        for n in names:
            if n not in columns:
                raise RatingsError(f"--omc: '{n}' is not a column of {p.name}")
        X = np.array([[_float(r[n], f"{p.name} line {i + 2}, column '{n}'") for n in names]
                      for i, r in enumerate(rows)])  # fmt: skip
    return RatingData(names, X, y, labels, str(p))


def _simulate_tires(p, rows, omc, maneuvers, vehicle) -> tuple[np.ndarray, list[str]]:
    if maneuvers is None:
        maneuvers = (list(dict.fromkeys(get_omc(n).maneuver for n in omc)) if omc
                     else ["ramp_steer", "step_steer"])  # fmt: skip
    names = list(omc) if omc else omc_names(list(maneuvers))
    tires = []
    for i, r in enumerate(rows):
        where = f"{p.name} line {i + 2}, column 'tire'"
        if not r.get("tire"):
            raise RatingsError(f"{where}: empty")
        tp = (p.parent / r["tire"]).resolve()
        try:
            tires.append(MFParameterBatch.from_dict(dict(read_tir(tp).params)))
        except (OSError, TirError) as exc:
            raise RatingsError(f"{where}: {exc}") from None
    X = np.full((len(rows), len(names)), np.nan)
    by_key: dict[tuple, list[int]] = {}
    for i, t in enumerate(tires):
        by_key.setdefault((t.version, tuple(sorted(t.values))), []).append(i)
    for idx in by_key.values():  # one batched simulation per MF version
        batch = MFParameterBatch.concat([tires[i] for i in idx])
        ev = evaluate(batch, vehicle=vehicle or DEFAULT_VEHICLE, maneuvers=list(maneuvers),
                      omc=names)  # fmt: skip
        X[idx] = ev.omc
    bad = np.argwhere(~np.isfinite(X))
    if bad.size:
        i, j = bad[0]
        raise RatingsError(
            f"{p.name} line {i + 2}: OMC '{names[j]}' is missing for {rows[i]['tire']} "
            "(the maneuver did not reach it); choose --omc without it"
        )
    return X, names


# ---------------------------------------------------------------------------- models
@dataclass
class LinearRatingModel:
    """``rating = intercept + Σ coef_j (x_j − mean_j) / std_j`` (standardised least squares)."""

    mean: np.ndarray
    std: np.ndarray
    coef: np.ndarray
    intercept: float
    ridge: float = 0.0

    def predict(self, X: np.ndarray) -> np.ndarray:
        return self.intercept + ((np.atleast_2d(X) - self.mean) / self.std) @ self.coef


#: Ridge terms tried (times n, on standardised OMC); the one with the least leave-one-out
#: error is used (:func:`ridge_loo`).
RIDGE_GRID = tuple(10.0 ** np.arange(-6.0, 2.5, 0.5))


def _standardise(X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    mean, std = X.mean(axis=0), X.std(axis=0, ddof=1)
    std = np.where(std > 0, std, 1.0)
    return (X - mean) / std, mean, std


def ridge_loo(Z: np.ndarray, y: np.ndarray, lam: float) -> float:
    """Mean squared leave-one-out error of ridge regression with intercept on ``Z``
    (closed form: residual / (1 − h_ii), h the hat matrix incl. the intercept's 1/n)."""
    n, k = Z.shape
    Zc = Z - Z.mean(axis=0)
    G = np.linalg.solve(Zc.T @ Zc + lam * np.eye(k), Zc.T)
    H = Zc @ G + 1.0 / n
    r = y - H @ y
    return float(np.mean((r / (1.0 - np.diag(H))) ** 2))


def fit_linear(X: np.ndarray, y: np.ndarray, lam: float | None = None) -> LinearRatingModel:
    """Ridge least squares on standardised OMC, ``min |y − b0 − Z b|² + λ |b|²``.

    ``lam``: the ridge term; ``None`` picks it from :data:`RIDGE_GRID` × n by the least
    leave-one-out error (:func:`ridge_loo`) -- collinear OMC and few tires make plain least
    squares trade huge opposite coefficients; ``0`` is plain least squares.
    """
    X = np.asarray(X, dtype=float)
    Z, mean, std = _standardise(X)
    n, k = Z.shape
    if lam is None:
        lam = min((g * n for g in RIDGE_GRID), key=lambda v: ridge_loo(Z, y, v))
    coef = np.linalg.lstsq(  # Z has zero column means: the intercept is mean(y)
        np.vstack([Z, math.sqrt(lam) * np.eye(k)]),
        np.concatenate([y - y.mean(), np.zeros(k)]),
        rcond=None,
    )[0]
    return LinearRatingModel(mean, std, coef, float(y.mean()), float(lam))


def _ann(X: np.ndarray, seed: int):
    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from analysis.metamodel import make_model

    lo, hi = X.min(axis=0), X.max(axis=0)
    hi = np.where(hi > lo, hi, lo + 1.0)
    return make_model("mlp", lb=lo, ub=hi, random_state=seed)


def fit_ann(X: np.ndarray, y: np.ndarray, seed: int = 0):
    """The meta-model's MLP pipeline fitted on the ratings (inputs scaled on the data box)."""
    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from analysis.metamodel import quiet_fit

    return quiet_fit(_ann(X, seed), X, y)


def out_of_sample(kind: str, X: np.ndarray, y: np.ndarray, seed: int = 0) -> dict[str, Any]:
    """Leave-one-out (n ≤ :data:`LOO_MAX`) or 5-fold predictions and their figures."""
    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from sklearn.model_selection import KFold, LeaveOneOut

    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from analysis.metamodel import quiet_fit, regression_quality

    n = X.shape[0]
    split = LeaveOneOut() if n <= LOO_MAX else KFold(5, shuffle=True, random_state=seed)
    pred = np.empty(n)
    for train, test in split.split(X):  # the ridge term is chosen again on each training set
        if kind == "linear":
            m = fit_linear(X[train], y[train])
        else:
            m = quiet_fit(_ann(X, seed), X[train], y[train])
        pred[test] = m.predict(X[test])
    q = regression_quality(y, pred)
    return {"scheme": "leave-one-out" if n <= LOO_MAX else "5-fold", "predicted": pred.tolist(),
            **q.to_dict()}  # fmt: skip


# ---------------------------------------------------------------------------- proposal
@dataclass
class Proposal:
    """Target OMC for ``desired``: ``values`` (SI), the model's rating there, the reference."""

    desired: float
    values: np.ndarray
    predicted: float
    reference: str
    reference_values: np.ndarray
    change_sigma: np.ndarray = field(default_factory=lambda: np.zeros(0))
    active_bounds: list[str] = field(default_factory=list)


def reachable_range(predict, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray) -> tuple[float, float]:
    """Lowest and highest rating ``predict`` gives inside the box ``[lo, hi]`` (L-BFGS-B
    from ``x0`` and the box corners' centre; exact for a linear model)."""
    out = []
    for sign in (1.0, -1.0):
        best = math.inf
        for start in (x0, 0.5 * (lo + hi)):
            res = optimize.minimize(
                lambda x, s=sign: s * float(predict(x[None, :])[0]), start,
                method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)),
            )  # fmt: skip
            best = min(best, float(res.fun))
        out.append(sign * best)
    return out[0], out[1]


def propose_targets(predict, data: RatingData, desired: float,
                    reference: str | None = None) -> Proposal:  # fmt: skip
    """The OMC closest to the reference tire (in standard deviations) rated ``desired``.

    ``reference``: a label of the data (default: the data's mean OMC, "mean"). Bounds: each
    OMC within its observed range.

    Raises
    ------
    RatingsError
        Unknown reference label, or ``desired`` outside :func:`reachable_range`.
    """
    X, y = data.X, data.y
    lo, hi = X.min(axis=0), X.max(axis=0)
    sd = X.std(axis=0, ddof=1)
    sd = np.where(sd > 0, sd, 1.0)
    if reference is None:
        ref_name, x_ref = "mean", X.mean(axis=0)
    else:
        if reference not in data.labels:
            raise RatingsError(f"--reference: no tire labelled '{reference}' "
                               f"(labels: {', '.join(data.labels)})")  # fmt: skip
        ref_name, x_ref = reference, X[data.labels.index(reference)]
    r_lo, r_hi = reachable_range(predict, lo, hi, x_ref)
    span = max(float(np.ptp(y)), 1e-12)
    tol = PROPOSAL_TOL * span
    if not (r_lo - tol <= desired <= r_hi + tol):
        raise RatingsError(
            f"--desired: a rating of {desired:g} is not reachable within the rated tires' OMC "
            f"ranges (the model gives {r_lo:.4g} to {r_hi:.4g})"
        )

    def obj(z):  # an OMC that does not vary over the tires has z_lo = z_hi = 0
        return float(z @ z)

    def to_x(z):
        return x_ref + z * sd

    z_lo, z_hi = (lo - x_ref) / sd, (hi - x_ref) / sd
    cons = {"type": "eq", "fun": lambda z: float(predict(to_x(z)[None, :])[0]) - desired}
    # start: a step along the model's local gradient to the desired rating (the exact
    # answer of a linear model when no bound is active)
    g = optimize.approx_fprime(np.zeros_like(x_ref), lambda z: float(predict(to_x(z)[None, :])[0]),
                               1e-6)  # fmt: skip
    r0 = float(predict(x_ref[None, :])[0])
    z0 = np.clip((desired - r0) * g / max(float(g @ g), 1e-300), z_lo, z_hi)
    res = optimize.minimize(obj, z0, method="SLSQP", constraints=[cons],
                            bounds=list(zip(z_lo, z_hi, strict=True)),
                            options={"ftol": 1e-12, "maxiter": 500})  # fmt: skip
    z = np.clip(res.x, z_lo, z_hi)
    x = to_x(z)
    got = float(predict(x[None, :])[0])
    if abs(got - desired) > 1e3 * tol:
        raise RatingsError(f"--desired: no OMC set found with rating {desired:g} "
                           f"(best {got:.4g}: {res.message})")  # fmt: skip
    active = [n for n, zj, a, b in zip(data.names, z, z_lo, z_hi, strict=True)
              if min(zj - a, b - zj) <= 1e-9 * max(1.0, abs(b - a))]  # fmt: skip
    return Proposal(desired, x, got, ref_name, x_ref, z, active)


# ---------------------------------------------------------------------------- the analysis
def rating_correlations(data: RatingData) -> list[dict[str, Any]]:
    """Pearson r, Spearman ρ and their p-values of each OMC with the rating."""
    out = []
    for j, n in enumerate(data.names):
        x = data.X[:, j]
        if np.ptp(x) == 0:
            out.append({"omc": n, "pearson": None, "pearson_p": None, "spearman": None,
                        "spearman_p": None})  # fmt: skip
            continue
        pr = stats.pearsonr(x, data.y)
        sr = stats.spearmanr(x, data.y)
        out.append({"omc": n, "pearson": float(pr.statistic), "pearson_p": float(pr.pvalue),
                    "spearman": float(sr.statistic), "spearman_p": float(sr.pvalue)})  # fmt: skip
    return out


def ann_sobol(model, data: RatingData, n: int = 256, seed: int = 0) -> dict[str, Any]:
    """Sobol S1/ST of the fitted ANN over the observed OMC box (the model, not the tires)."""

    lo, hi = data.X.min(axis=0), data.X.max(axis=0)
    keep = hi > lo
    names = [n for n, k in zip(data.names, keep, strict=True) if k]
    x_mid = 0.5 * (lo + hi)

    def f(Z):
        X = np.tile(x_mid, (Z.shape[0], 1))
        X[:, keep] = Z
        return model.predict(X)

    res = sobol_analysis(f, names, lo[keep], hi[keep], n=n, seed=seed, n_bootstrap=200,
                         output_names=["rating"])  # fmt: skip
    return to_json(res)["omc"]["rating"]


def independent_omc(data: RatingData, correlations: list[dict[str, Any]],
                    threshold: float = REDUNDANT_R):  # fmt: skip
    """The OMC kept for the fits: no two with |r| > ``threshold`` over the tires; of a
    redundant pair the one more correlated with the rating survives."""

    strength = {c["omc"]: abs(c["pearson"] or 0.0) for c in correlations}
    order = sorted(data.names, key=lambda n: -strength[n])
    mats = correlation_matrices(data.X, data.names)
    return minimal_independent_set(mats["pearson"], data.names, threshold, priority=order)


def analyse_ratings(data: RatingData, desired: float | None = None, kind: str = "linear",
                    reference: str | None = None, seed: int = 0,
                    threshold: float = REDUNDANT_R) -> dict[str, Any]:  # fmt: skip
    """Correlations, the independent OMC, both models with out-of-sample figures,
    sensitivities and (if ``desired``) the proposed targets of the ``kind`` model over the
    independent OMC; JSON-ready."""
    if kind not in ("linear", "mlp"):
        raise RatingsError(f"--kind: 'linear' or 'mlp', got {kind!r}")
    correlations = rating_correlations(data)
    independent = independent_omc(data, correlations, threshold)
    full = data  # every OMC (correlations, the dropped ones); ``data`` keeps the independent
    data = RatingData(list(independent.kept), data.X[:, [data.names.index(n)
                      for n in independent.kept]], data.y, data.labels, data.source)  # fmt: skip
    lin = fit_linear(data.X, data.y)
    ann = fit_ann(data.X, data.y, seed)
    shares = np.abs(lin.coef) / max(float(np.abs(lin.coef).sum()), 1e-300)
    out: dict[str, Any] = {
        "source": data.source,
        "tires": data.labels,
        "omc": full.names,
        "ratings": data.y.tolist(),
        "correlations": correlations,
        "independent": independent.to_dict(),
        "models": {
            "linear": {
                "omc": data.names,
                "ridge": lin.ridge,
                "intercept": lin.intercept,
                "coefficients_per_sigma": dict(zip(data.names, lin.coef.tolist(), strict=True)),
                "sigma": dict(zip(data.names, lin.std.tolist(), strict=True)),
                "shares": dict(zip(data.names, shares.tolist(), strict=True)),
                "out_of_sample": out_of_sample("linear", data.X, data.y, seed),
            },
            "mlp": {
                "sobol": ann_sobol(ann, data, seed=seed),
                "out_of_sample": out_of_sample("mlp", data.X, data.y, seed),
            },
        },
    }
    if desired is not None:
        predict = lin.predict if kind == "linear" else ann.predict
        prop = propose_targets(predict, data, desired, reference)
        out["proposal"] = {
            "model": kind,
            "desired": desired,
            "predicted": prop.predicted,
            "predicted_by_other_model": float(
                (ann.predict if kind == "linear" else lin.predict)(prop.values[None, :])[0]
            ),
            "reference": prop.reference,
            "targets": [
                {"omc": n, "value": float(v), "reference": float(r), "change_sigma": float(c)}
                for n, v, r, c in zip(
                    data.names, prop.values, prop.reference_values, prop.change_sigma, strict=True
                )
            ],
            "at_observed_bound": prop.active_bounds,
        }
    return out


def targets_spec(analysis: dict[str, Any]) -> dict[str, Any]:
    """The proposal as the ``targets`` block of a job spec (weights 1)."""
    return {"targets": [{"omc": t["omc"], "value": t["value"], "weight": 1.0}
                        for t in analysis["proposal"]["targets"]]}  # fmt: skip


def ratings_png(analysis: dict[str, Any]) -> bytes:
    """Left: Pearson/Spearman of each OMC with the rating; right: out-of-sample predicted vs
    rated (both models)."""

    fig, axes = _new_figure(1, 2, (12.0, 4.6))
    ax0, ax1 = axes[0]
    c = analysis["correlations"]
    idx = np.arange(len(c))
    val = lambda k: [np.nan if r[k] is None else r[k] for r in c]  # noqa: E731
    ax0.barh(idx - 0.2, val("pearson"), 0.4, label="Pearson r")
    ax0.barh(idx + 0.2, val("spearman"), 0.4, label="Spearman ρ")
    ax0.set_yticks(idx, [r["omc"] for r in c], fontsize=7)
    ax0.axvline(0, color="k", lw=0.6)
    ax0.set_xlim(-1, 1)
    ax0.set_xlabel("correlation with the rating")
    ax0.legend(fontsize=8)
    y = np.asarray(analysis["ratings"])
    for name, m in analysis["models"].items():
        ax1.plot(y, m["out_of_sample"]["predicted"], "o", ms=4,
                 label=f"{name} (R² {m['out_of_sample']['r2']:.2f})")  # fmt: skip
    lo, hi = float(y.min()), float(y.max())
    ax1.plot([lo, hi], [lo, hi], "k--", lw=0.8)
    ax1.set_xlabel("rating given")
    ax1.set_ylabel("rating predicted (out of sample)")
    ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    return figure_png(fig)
