"""Variance-based (Sobol) global sensitivity of OMC to tire characteristic values.

The method chooses the characteristic values (CVs) a tire design varies, and the
objective maneuver criteria (OMC) it steers by, from the Sobol indices of every
OMC with respect to every CV over the CV design box. This module estimates them
with one batched simulator call for the whole sample matrix.

Indices
-------
For a model ``Y = f(X_1 .. X_d)`` with independent inputs (here: uniform on the
box ``[lb, ub]``) and ``V = Var(Y)``:

* first-order index ``S_i = Var(E[Y | X_i]) / V`` -- the share of the variance
  that ``X_i`` explains alone;
* total index ``S_Ti = E[Var(Y | X_~i)] / V`` -- the share that involves ``X_i``
  at all (alone or in interactions); ``S_Ti >= S_i``, ``S_Ti - S_i`` measures the
  interactions (Homma & Saltelli 1996).

Design and estimators
---------------------
Saltelli et al. (2010) radial design: a scrambled Sobol' sequence of dimension
``2 d`` (:class:`scipy.stats.qmc.Sobol`, ``rng=seed``) gives ``n`` base points;
its first ``d`` columns form ``A``, the last ``d`` form ``B`` (Saltelli et al.
2010, §5), ``AB_i`` is ``A`` with column ``i`` taken from ``B``. The model is run
on the stacked matrix ``[A; B; AB_1; ...; AB_d]`` -- ``n (d + 2)`` rows -- in
**one** call. With ``f`` centred by the mean of ``f(A)`` and ``f(B)``
(variance-reducing shift, Sobol' & Levitan 1999) and
``V = var([f(A), f(B)])`` (population variance of the ``2 n`` independent
values):

* ``S_i = mean_j f(B)_j (f(AB_i)_j - f(A)_j) / V`` -- Saltelli et al. 2010,
  Table 2 (b) (Eq. (b), the estimator of ``V_i``);
* ``S_Ti = mean_j (f(A)_j - f(AB_i)_j)^2 / (2 V)`` -- Jansen 1999; Saltelli et
  al. 2010, Table 2 (f).

These are the estimators of ``scipy.stats.sobol_indices(method="saltelli_2010")``
and of SALib's ``analyze.sobol``; scipy's function is not used because it calls
the model three times (``A``, ``B``, ``AB``) and has no missing-value handling.

Confidence intervals
--------------------
Bootstrap over the ``n`` base points (each resample draws base indices ``j``
with replacement and keeps the ``(A_j, B_j, AB_ij)`` tuples together), ``n_bootstrap``
resamples; reported as the half-width ``z sigma_boot`` with
``z = Phi^-1(1/2 + conf/2)`` and ``sigma_boot`` the standard deviation of the
bootstrap indices (the normal-approximation interval SALib reports as
``S1_conf``/``ST_conf``). The bootstrap treats the base points as i.i.d.; on a
scrambled Sobol' sample the true error is usually smaller, so the intervals are
conservative.

Missing outputs (policy)
------------------------
A design whose OMC is missing (infeasible CVs, a diverged maneuver, a criterion
that could not be measured) gives NaN. Each estimator term needs the tuple
``f(A)_j, f(B)_j, f(AB_1)_j .. f(AB_d)_j``, so for each output separately the
base points ``j`` with any non-finite value in that tuple are dropped and the
indices are computed on the remaining ``n_used`` complete tuples, with a
:class:`SobolMissingWarning` stating how many were dropped. If more than
``max_missing`` (default 0.5) of the base points of an output are incomplete, or
fewer than :data:`MIN_COMPLETE` remain, :class:`SobolMissingError` names the
output instead. Caveat: if missingness depends on the inputs (e.g. an infeasible
corner of the CV box) the indices describe the model restricted to the complete
tuples, not the full box; the warning says so.

References
----------
* Ishigami, T., Homma, T. (1990): An importance quantification technique in
  uncertainty analysis for computer models. ISUMA '90, doi:10.1109/ISUMA.1990.151285.
* Homma, T., Saltelli, A. (1996): Importance measures in global sensitivity
  analysis of nonlinear models. Reliab. Eng. Syst. Saf. 52(1), 1-17.
* Jansen, M.J.W. (1999): Analysis of variance designs for model output. Comput.
  Phys. Commun. 117(1-2), 35-43.
* Sobol', I.M., Levitan, Y.L. (1999): On the use of variance reducing multipliers
  in Monte Carlo computations of a global sensitivity index. Comput. Phys.
  Commun. 117(1-2), 52-61.
* Saltelli, A. et al. (2008): Global Sensitivity Analysis. The Primer. Wiley.
* Saltelli, A., Annoni, P., Azzini, I., Campolongo, F., Ratto, M., Tarantola, S.
  (2010): Variance based sensitivity analysis of model output. Design and
  estimator for the total sensitivity index. Comput. Phys. Commun. 181(2),
  259-270, doi:10.1016/j.cpc.2009.09.018.
"""

from __future__ import annotations

import io
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.stats import norm, qmc

from sim.evaluation import STATUS_LABELS, evaluate
from sim.omc import OMC_CATALOGUE, get_omc
from sim.tire.cv_catalogue import validate_cv_selection
from sim.vehicle.parameters import DEFAULT_VEHICLE

if TYPE_CHECKING:
    from sim.evaluation import Evaluation
    from sim.maneuvers.runner import ManeuverSpec
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

#: Fewest complete base points an output may be estimated from.
MIN_COMPLETE = 4
#: Default share of incomplete base points above which an output is an error.
MAX_MISSING = 0.5
#: Default total index above which a CV counts as influential for an OMC.
INFLUENCE_THRESHOLD = 0.1
#: Default total index below which a CV counts as having "little" influence.
OTHER_THRESHOLD = 0.05
#: Bootstrap elements (resamples x points x inputs) handled per chunk.
_CHUNK_ELEMENTS = 4_000_000


class SobolMissingWarning(UserWarning):
    """Some base points were dropped because an output was missing (NaN)."""


class SobolMissingError(ValueError):
    """Too many missing values for an output to estimate its indices.

    Attributes
    ----------
    output:
        Index of the output (column of the model's result).
    name:
        Its name.
    """

    def __init__(self, message: str, output: int, name: str) -> None:
        super().__init__(message)
        self.output = output
        self.name = name


@dataclass(frozen=True)
class SobolResult:
    """Sobol indices of ``n_outputs`` outputs with respect to ``n_inputs`` inputs.

    Attributes
    ----------
    S1, ST:
        ``(n_outputs, n_inputs)`` first-order and total indices [-]; NaN for an
        output with zero variance on the complete points.
    S1_conf, ST_conf:
        ``(n_outputs, n_inputs)`` half-widths of the ``conf`` bootstrap
        confidence intervals [-] (``index ± conf``).
    output_names, input_names:
        Row and column names.
    n:
        Base points (power of 2).
    evaluations:
        Model evaluations ``n (d + 2)`` (rows of the one batched call).
    n_used:
        ``(n_outputs,)`` complete base points each output was estimated from.
    conf:
        Confidence level of the intervals.
    n_bootstrap:
        Bootstrap resamples.
    seed:
        Seed of the Sobol' sample and of the bootstrap.
    lb, ub:
        ``(n_inputs,)`` bounds of the uniform input box (model units).
    meta:
        Free-form provenance (filled by :func:`simulator_sobol`: status counts,
        maneuvers, vehicle).
    """

    S1: np.ndarray
    S1_conf: np.ndarray
    ST: np.ndarray
    ST_conf: np.ndarray
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    n: int
    evaluations: int
    n_used: np.ndarray
    conf: float
    n_bootstrap: int
    seed: int
    lb: np.ndarray
    ub: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)


# ------------------------------------------------------------------------------------- sampling
def saltelli_sample(d: int, n: int, seed: int) -> np.ndarray:
    """The stacked Saltelli design ``[A; B; AB_1; ...; AB_d]`` on the unit cube.

    Parameters
    ----------
    d:
        Number of inputs.
    n:
        Base points, a power of 2 (balance of the Sobol' sequence).
    seed:
        Seed of the scrambled Sobol' sequence (``qmc.Sobol(2 d, rng=seed)``).

    Returns
    -------
    np.ndarray
        ``(n (d + 2), d)`` points in ``[0, 1)^d``; rows ``k n .. (k + 1) n - 1``
        are ``A`` (k = 0), ``B`` (k = 1) and ``AB_i`` (k = i + 2), Saltelli et
        al. 2010, §5.
    """
    _check_n(n)
    base = qmc.Sobol(d=2 * d, scramble=True, rng=seed).random_base2(int(math.log2(n)))
    a, b = base[:, :d], base[:, d:]
    ab = np.repeat(a[None, :, :], d, axis=0)  # (d, n, d)
    i = np.arange(d)
    ab[i, :, i] = b[:, i].T
    return np.concatenate([a, b, ab.reshape(d * n, d)], axis=0)


def _check_n(n: int) -> None:
    if isinstance(n, bool) or int(n) != n or n < 2 or (int(n) & (int(n) - 1)) != 0:
        raise ValueError(f"n: must be a power of 2 >= 2 (e.g. 64, 256, 1024), got {n}")


# ----------------------------------------------------------------------------------- estimators
def _indices(fa: np.ndarray, fb: np.ndarray, fab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Saltelli-2010 first-order and Jansen total indices over the last axis.

    Parameters
    ----------
    fa, fb:
        ``(..., m)`` outputs at ``A`` and ``B``.
    fab:
        ``(d, ..., m)`` outputs at ``AB_i``.

    Returns
    -------
    tuple of np.ndarray
        ``S1, ST`` of shape ``(d, ...)``; NaN where the variance is zero.
    """
    mean = 0.5 * (fa.mean(axis=-1) + fb.mean(axis=-1))[..., None]
    fa, fb, fab = fa - mean, fb - mean, fab - mean  # Sobol' & Levitan 1999
    var = 0.5 * ((fa**2).mean(axis=-1) + (fb**2).mean(axis=-1))  # var([fA, fB]), ddof 0
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(var > 0.0, var, np.nan)
        s1 = np.mean(fb * (fab - fa), axis=-1) / v  # Saltelli et al. 2010, Table 2 (b)
        st = 0.5 * np.mean((fa - fab) ** 2, axis=-1) / v  # Jansen 1999; Table 2 (f)
    return s1, st


def _bootstrap(
    fa: np.ndarray, fb: np.ndarray, fab: np.ndarray, n_bootstrap: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Standard deviations of ``S1`` and ``ST`` over base-point bootstrap resamples.

    ``fa, fb`` are ``(m,)``, ``fab`` ``(d, m)`` (complete points of one output);
    returns two ``(d,)`` arrays.
    """
    d, m = fab.shape
    chunk = max(1, _CHUNK_ELEMENTS // max(1, d * m))
    s1s, sts = [], []
    done = 0
    while done < n_bootstrap:
        r = min(chunk, n_bootstrap - done)
        idx = rng.integers(0, m, size=(r, m))
        s1, st = _indices(fa[idx], fb[idx], fab[:, idx])
        s1s.append(s1)
        sts.append(st)
        done += r
    s1_all = np.concatenate(s1s, axis=1)
    st_all = np.concatenate(sts, axis=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN (zero-variance) rows
        return np.nanstd(s1_all, axis=1, ddof=1), np.nanstd(st_all, axis=1, ddof=1)


def sobol_analysis(
    func: Callable[[np.ndarray], np.ndarray],
    names: Sequence[str],
    lb: Sequence[float] | np.ndarray,
    ub: Sequence[float] | np.ndarray,
    n: int = 1024,
    seed: int = 0,
    n_bootstrap: int = 500,
    conf: float = 0.95,
    *,
    output_names: Sequence[str] | None = None,
    max_missing: float = MAX_MISSING,
) -> SobolResult:
    """First-order and total Sobol indices with bootstrap confidence intervals.

    Parameters
    ----------
    func:
        The model, called **once** with the whole ``(n (d + 2), d)`` design in
        the inputs' units (uniform on ``[lb, ub]``); returns ``(N,)`` or
        ``(N, k)`` outputs, NaN where missing.
    names:
        The ``d`` input names (columns).
    lb, ub:
        ``(d,)`` bounds of the uniform input distributions.
    n:
        Base points, a power of 2 >= 2; the model sees ``n (d + 2)`` rows.
        Saltelli et al. suggest ``n`` in the thousands for accurate indices;
        small ``n`` gives wide intervals.
    seed:
        Seed of the scrambled Sobol' sample and of the bootstrap.
    n_bootstrap:
        Bootstrap resamples for the confidence intervals (>= 2).
    conf:
        Confidence level in (0, 1).
    output_names:
        Names of the ``k`` outputs (default ``y0, y1, ...``).
    max_missing:
        Largest share of incomplete base points accepted per output (see the
        module docstring, "Missing outputs").

    Returns
    -------
    SobolResult
        Indices (``S1`` Saltelli et al. 2010 Table 2 (b), ``ST`` Jansen 1999)
        and half-widths of their ``conf`` intervals.

    Raises
    ------
    ValueError
        Bad ``n``, bounds, ``conf``, ``n_bootstrap``, names, or a model result
        of the wrong shape.
    SobolMissingError
        An output is missing on too many base points.

    Warns
    -----
    SobolMissingWarning
        Base points dropped because of missing outputs.
    """
    names = tuple(names)
    d = len(names)
    if d == 0:
        raise ValueError("names: at least one input is required")
    if len(set(names)) != d:
        raise ValueError(f"names: duplicated input names in {', '.join(names)}")
    lo = np.asarray(lb, dtype=float).reshape(-1)
    hi = np.asarray(ub, dtype=float).reshape(-1)
    if lo.shape != (d,) or hi.shape != (d,):
        raise ValueError(f"lb, ub: need {d} entries each, got {lo.size} and {hi.size}")
    ok = np.isfinite(lo) & np.isfinite(hi) & (lo < hi)
    if not ok.all():
        bad = int(np.argmin(ok))
        raise ValueError(f"bounds of {names[bad]!r}: need finite lb < ub, got {lo[bad]}, {hi[bad]}")
    _check_n(n)
    n = int(n)
    if not 0.0 < conf < 1.0:
        raise ValueError(f"conf: must lie in (0, 1), got {conf}")
    if int(n_bootstrap) != n_bootstrap or n_bootstrap < 2:
        raise ValueError(f"n_bootstrap: must be an integer >= 2, got {n_bootstrap}")
    if not 0.0 <= max_missing < 1.0:
        raise ValueError(f"max_missing: must lie in [0, 1), got {max_missing}")

    unit = saltelli_sample(d, n, seed)
    x = lo + unit * (hi - lo)
    y = np.asarray(func(x), dtype=float)
    rows = n * (d + 2)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2 or y.shape[0] != rows:
        raise ValueError(f"func: expected an ({rows},) or ({rows}, k) result, got shape {y.shape}")
    k = y.shape[1]
    out_names = (
        tuple(output_names) if output_names is not None else tuple(f"y{j}" for j in range(k))
    )
    if len(out_names) != k:
        raise ValueError(f"output_names: {len(out_names)} names for {k} outputs")

    blocks = y.reshape(d + 2, n, k)  # [A, B, AB_1 .. AB_d] x base point x output
    complete = np.all(np.isfinite(blocks), axis=0)  # (n, k)
    n_used = complete.sum(axis=0)
    for j in range(k):
        if n_used[j] < MIN_COMPLETE or (n - n_used[j]) > max_missing * n:
            raise SobolMissingError(
                f"output {out_names[j]!r}: missing on {n - n_used[j]} of {n} base points "
                f"(allowed: {math.floor(max_missing * n)}, at least {MIN_COMPLETE} complete)",
                j,
                out_names[j],
            )
    dropped = [(out_names[j], int(n - n_used[j])) for j in range(k) if n_used[j] < n]
    if dropped:
        listing = ", ".join(f"{name}: {c}/{n}" for name, c in dropped)
        warnings.warn(
            f"Sobol indices computed on complete base points only, dropped {listing} "
            "(indices then describe the model where it is defined)",
            SobolMissingWarning,
            stacklevel=2,
        )

    s1 = np.full((k, d), np.nan)
    st = np.full((k, d), np.nan)
    s1c = np.full((k, d), np.nan)
    stc = np.full((k, d), np.nan)
    z = float(norm.ppf(0.5 + conf / 2.0))
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    for j in range(k):
        m = complete[:, j]
        fa, fb, fab = blocks[0, m, j], blocks[1, m, j], blocks[2:, m, j]
        s1[j], st[j] = _indices(fa, fb, fab)
        sd1, sdt = _bootstrap(fa, fb, fab, int(n_bootstrap), rng)
        s1c[j], stc[j] = z * sd1, z * sdt
    return SobolResult(s1, s1c, st, stc, out_names, names, n, rows, n_used.astype(int),
                       float(conf), int(n_bootstrap), int(seed), lo, hi)  # fmt: skip


# ------------------------------------------------------------------------------------ simulator
def simulator_sobol(
    base_tire: MFParameterBatch,
    cvs: Sequence[str],
    omc: Sequence[str],
    maneuvers: Sequence[ManeuverSpec] | None = None,
    n: int = 64,
    seed: int = 0,
    vehicle: VehicleParameters | None = None,
    *,
    lb: Sequence[float] | np.ndarray | None = None,
    ub: Sequence[float] | np.ndarray | None = None,
    n_bootstrap: int = 500,
    conf: float = 0.95,
    dt_scale: float = 1.0,
    max_missing: float = MAX_MISSING,
) -> SobolResult:
    """Sobol indices of OMC with respect to tire CVs, one :func:`sim.evaluate` call.

    Parameters
    ----------
    base_tire:
        Base tire (batch of 1); the CVs are set on top of it
        (:func:`sim.tire.cv_translate.cv_to_mf`).
    cvs:
        CV names (inputs), uniform on their catalogue default bounds unless
        ``lb``/``ub`` are given (catalogue SI units).
    omc:
        OMC names (outputs, SI units).
    maneuvers:
        Maneuver names or ``(name, settings)`` pairs; default the maneuvers the
        OMC need.
    n:
        Base points (power of 2); ``n (len(cvs) + 2)`` designs are simulated.
    seed:
        Seed of the sample and the bootstrap.
    vehicle:
        Vehicle (default :data:`sim.vehicle.parameters.DEFAULT_VEHICLE`).
    lb, ub:
        Optional CV bounds (SI); validated against the catalogue's physical limits.
    n_bootstrap, conf, max_missing:
        As in :func:`sobol_analysis`.
    dt_scale:
        Factor on every maneuver's integration step.

    Returns
    -------
    SobolResult
        With ``meta`` = status counts of the designs (``ok``, ``infeasible``,
        ``failed``, ``incomplete``), per-OMC missing counts, the maneuvers and
        the vehicle.

    Raises
    ------
    ValueError
        Unknown/duplicated CV, a CV not realisable in the base tire's MF
        version, unknown OMC or maneuver, bad bounds or ``n``.
    SobolMissingError
        An OMC missing on too many base points (message with the most frequent
        reason).
    """

    car = DEFAULT_VEHICLE if vehicle is None else vehicle
    names, lo, hi = validate_cv_selection(
        list(cvs), lb, ub, version=base_tire.version, base=base_tire.values
    )
    omc = [get_omc(o).name for o in omc]
    if not omc:
        raise ValueError("omc: at least one OMC is required")
    if len(set(omc)) != len(omc):
        raise ValueError(f"omc: listed more than once in {', '.join(omc)}")
    holder: dict[str, Evaluation] = {}

    def model(x: np.ndarray) -> np.ndarray:
        ev = evaluate(x, base_tire, car, maneuvers, omc, cv_names=names, dt_scale=dt_scale)
        holder["ev"] = ev
        return ev.omc

    try:
        res = sobol_analysis(model, names, lo, hi, n=n, seed=seed, n_bootstrap=n_bootstrap,
                             conf=conf, output_names=omc, max_missing=max_missing)  # fmt: skip
    except SobolMissingError as exc:
        ev = holder.get("ev")
        if ev is None:
            raise
        reasons = [r for r in ev.missing[:, exc.output] if r]
        common = max(set(reasons), key=reasons.count) if reasons else "?"
        raise SobolMissingError(f"{exc} -- most frequent reason: {common}", exc.output,
                                exc.name) from None  # fmt: skip
    ev = holder["ev"]
    counts = {label: int(np.sum(ev.status == code)) for code, label in STATUS_LABELS.items()}
    missing = {o: int(np.sum(np.isnan(ev.omc[:, j]))) for j, o in enumerate(omc)}
    res.meta.update({"status_counts": counts, "missing_evaluations": missing,
                     "maneuvers": list(ev.maneuvers), "vehicle": car.name,
                     "dt_scale": dt_scale})  # fmt: skip
    return res


# -------------------------------------------------------------------------------------- outputs
def _num(v: float) -> float | None:
    return None if not np.isfinite(v) else float(v)


def to_json(result: SobolResult) -> dict[str, Any]:
    """JSON-ready dictionary of a result (NaN as ``null``).

    Returns
    -------
    dict
        ``{"omc": {name: {"S1": {cv: v}, "S1_conf": {...}, "ST": {...},
        "ST_conf": {...}, "n_used": int}}, "cvs": [...], "n": n,
        "evaluations": N, "conf": ..., "n_bootstrap": ..., "seed": ...,
        "bounds": {cv: [lb, ub]}, "estimators": ..., "meta": {...}}``.
    """
    out: dict[str, Any] = {}
    for j, o in enumerate(result.output_names):
        entry: dict[str, Any] = {}
        for key in ("S1", "S1_conf", "ST", "ST_conf"):
            arr = getattr(result, key)
            entry[key] = {c: _num(arr[j, i]) for i, c in enumerate(result.input_names)}
        entry["n_used"] = int(result.n_used[j])
        out[o] = entry
    return {
        "omc": out,
        "cvs": list(result.input_names),
        "n": result.n,
        "evaluations": result.evaluations,
        "conf": result.conf,
        "n_bootstrap": result.n_bootstrap,
        "seed": result.seed,
        "bounds": {
            c: [float(lo), float(hi)]
            for c, lo, hi in zip(result.input_names, result.lb, result.ub, strict=True)
        },
        "estimators": "S1: Saltelli et al. 2010 Table 2 (b); ST: Jansen 1999; "
        "conf: bootstrap half-width z*sd",
        "meta": result.meta,
    }


def table_heatmap_png(
    values: np.ndarray,
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    *,
    title: str,
    vmin: float,
    vmax: float,
    cmap: str,
    colorbar_label: str,
    annotate: bool = True,
) -> bytes:
    """PNG of an annotated ``(rows, cols)`` table heatmap (Agg canvas, no pyplot).

    NaN cells are blank and labelled ``—``; the values are written with two
    decimals in each cell when ``annotate``.
    """

    # deferred: start-up: matplotlib loads only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    values = np.asarray(values, dtype=float)
    nr, nc = values.shape
    fig = Figure(figsize=(1.6 + 0.9 * nc, 1.2 + 0.45 * nr), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    masked = np.ma.masked_invalid(values)
    im = ax.imshow(masked, cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
    ax.set_xticks(range(nc), labels=list(col_labels), rotation=40, ha="right", fontsize=8)
    ax.set_yticks(range(nr), labels=list(row_labels), fontsize=8)
    ax.set_title(title, fontsize=9)
    if annotate:
        span = vmax - vmin
        for r in range(nr):
            for c in range(nc):
                v = values[r, c]
                if not np.isfinite(v):
                    ax.text(c, r, "—", ha="center", va="center", fontsize=7)
                    continue
                frac = (v - vmin) / span if span > 0 else 0.0
                dark = frac > 0.6 if vmin >= 0 else abs(v) > 0.6 * max(abs(vmin), abs(vmax))
                ax.text(c, r, f"{v:.2f}", ha="center", va="center", fontsize=7,
                        color="white" if dark else "black")  # fmt: skip
    fig.colorbar(im, ax=ax, label=colorbar_label, shrink=0.8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def heatmap_png(result: SobolResult) -> bytes:
    """PNG of the total indices as a CV x OMC table, values in the cells (cf. the
    method's Table V)."""
    return table_heatmap_png(
        result.ST.T,
        result.input_names,
        result.output_names,
        title=f"Total Sobol indices S_T (n = {result.n}, {result.evaluations} evaluations)",
        vmin=0.0,
        vmax=1.0,
        cmap="Blues",
        colorbar_label="S_T [-]",
    )


# ------------------------------------------------------------------------------- recommendation
@dataclass(frozen=True)
class Recommendation:
    """What the indices suggest for choosing CVs and OMC.

    Attributes
    ----------
    data:
        ``{"threshold", "other_threshold", "per_omc": {omc: [{"cv", "ST",
        "ST_conf", "S1"}, ...]} (influential CVs, descending ST),
        "per_maneuver": {maneuver: [{"cv", "mean_ST", "max_ST"}, ...]},
        "independent": [{"cv", "omc", "ST", "max_other_ST", "max_other_omc"}],
        "negligible": [cv, ...]}``.
    text:
        The same as a few lines of text.
    """

    data: dict[str, Any]
    text: str


def _default_groups(names: Sequence[str]) -> dict[str, list[str]] | None:
    if not all(o in OMC_CATALOGUE for o in names):
        return None
    groups: dict[str, list[str]] = {}
    for o in names:
        groups.setdefault(OMC_CATALOGUE[o].maneuver, []).append(o)
    return groups


def recommend(
    result: SobolResult,
    threshold: float = INFLUENCE_THRESHOLD,
    *,
    other_threshold: float = OTHER_THRESHOLD,
    groups: Mapping[str, Sequence[str]] | None = None,
) -> Recommendation:
    """Most influential CVs per OMC and per maneuver, and nearly independent tuning knobs.

    Rules (point estimates of the total index ``S_T``):

    * a CV is *influential* for an OMC if ``S_T >= threshold``; per OMC they are
      listed by descending ``S_T``;
    * per maneuver (``groups``: maneuver -> its OMC; default from the OMC
      catalogue when every output is a catalogue OMC) the CVs are ranked by the
      mean ``S_T`` over the maneuver's OMC (those with mean or max ``S_T >=
      threshold`` are listed);
    * a CV allows *nearly independent tuning* of an OMC if it is influential for
      exactly that OMC and ``S_T < other_threshold`` for every other OMC;
    * a CV is *negligible* if ``S_T < threshold`` for every OMC (a candidate to
      drop from the design).

    Parameters
    ----------
    result:
        Sobol result.
    threshold:
        Influence threshold on ``S_T`` [-].
    other_threshold:
        "Little else" threshold on ``S_T`` [-] (<= ``threshold``).
    groups:
        Optional OMC grouping (maneuver -> OMC names).

    Returns
    -------
    Recommendation
        Structured ``data`` and a short ``text``.
    """
    if not 0.0 <= other_threshold <= threshold:
        raise ValueError(
            f"thresholds: need 0 <= other_threshold <= threshold, got {other_threshold}, "
            f"{threshold}"
        )
    st, s1, stc = result.ST, result.S1, result.ST_conf
    cvs, outs = result.input_names, result.output_names
    st0 = np.where(np.isfinite(st), st, -np.inf)  # NaN (constant output) never counts
    per_omc: dict[str, list[dict[str, Any]]] = {}
    for j, o in enumerate(outs):
        order = np.argsort(-st0[j], kind="stable")
        per_omc[o] = [{"cv": cvs[i], "ST": _num(st[j, i]), "ST_conf": _num(stc[j, i]),
                       "S1": _num(s1[j, i])}
                      for i in order if st0[j, i] >= threshold]  # fmt: skip
    grp = dict(groups) if groups is not None else _default_groups(outs)
    per_man: dict[str, list[dict[str, Any]]] = {}
    if grp:
        index = {o: j for j, o in enumerate(outs)}
        for g, members in grp.items():
            rows = [index[o] for o in members if o in index]
            if not rows:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(st[rows], axis=0)
                mx = np.nanmax(st[rows], axis=0)
            order = np.argsort(-np.where(np.isfinite(mean), mean, -np.inf), kind="stable")
            per_man[g] = [{"cv": cvs[i], "mean_ST": _num(mean[i]), "max_ST": _num(mx[i])}
                          for i in order
                          if np.isfinite(mean[i]) and max(mean[i], mx[i]) >= threshold]  # fmt: skip
    independent = []
    for i, c in enumerate(cvs):
        strong = np.flatnonzero(st0[:, i] >= threshold)
        if strong.size != 1:
            continue
        j = int(strong[0])
        others = np.delete(np.arange(len(outs)), j)
        if others.size:
            jo = int(others[np.argmax(st0[others, i])])
            max_other = float(st0[jo, i])
            if max_other >= other_threshold:
                continue
            other_name: str | None = outs[jo]
            other_val: float | None = _num(max_other)
        else:
            other_name, other_val = None, None
        independent.append({"cv": c, "omc": outs[j], "ST": _num(st[j, i]),
                            "max_other_ST": other_val, "max_other_omc": other_name})  # fmt: skip
    negligible = [c for i, c in enumerate(cvs) if not np.any(st0[:, i] >= threshold)]
    data = {"threshold": threshold, "other_threshold": other_threshold, "per_omc": per_omc,
            "per_maneuver": per_man, "independent": independent,
            "negligible": negligible}  # fmt: skip

    lines = [f"Sobol total indices S_T, n = {result.n} ({result.evaluations} evaluations); "
             f"influential: S_T >= {threshold:g}"]  # fmt: skip
    lines.append("Most influential CVs per OMC:")
    for o, items in per_omc.items():
        shown = ", ".join(f"{e['cv']} {e['ST']:.2f}" for e in items) or "none"
        lines.append(f"  {o}: {shown}")
    if per_man:
        lines.append("Most influential CVs per maneuver (mean S_T over its OMC):")
        for g, items in per_man.items():
            shown = ", ".join(f"{e['cv']} {e['mean_ST']:.2f}" for e in items[:5]) or "none"
            lines.append(f"  {g}: {shown}")
    lines.append(f"Nearly independent tuning (S_T >= {threshold:g} for one OMC, "
                 f"< {other_threshold:g} for all others):")  # fmt: skip
    if independent:
        for e in independent:
            lines.append(f"  {e['cv']} -> {e['omc']} (S_T {e['ST']:.2f})")
    else:
        lines.append("  none")
    if negligible:
        lines.append(f"Negligible for every OMC (candidates to drop): {', '.join(negligible)}")
    return Recommendation(data, "\n".join(lines) + "\n")
