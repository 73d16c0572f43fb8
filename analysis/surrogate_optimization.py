"""Surrogate-assisted optimization: the ask/tell optimizers of :mod:`ga` ranked by a gated
meta-model, checked on the real simulator every generation.

The loop (individual-based evolution control, Jin 2005; the Kendall-τ rule of pycma's
lq-CMA-ES, ``tau_truth_threshold = 0.85``), per generation of ``n`` asked designs:

1. **Split the OMC.** *Surrogate OMC* ``S``: the objective's criteria the meta-model stands in
   for -- by default those its :class:`~analysis.metamodel.QualityGate` accepted -- restricted
   to whole cost groups (maneuvers): a maneuver with one non-gated criterion has to run
   anyway, so all its criteria come from the simulator; so does a maneuver the real request
   runs for calibration (the ramp steer whose δ_H(a_y) sets the step steer's, single sine's
   and frequency response's amplitudes, :class:`SimulatorEvaluator`). *Real OMC* ``R``: the
   rest.
2. **Rank.** The simulator gives ``R`` for everyone (only their maneuvers run), the meta-model
   ``S``; ``Err_meta`` is the objective's error of that mix (:meth:`ga.base.Objective.error`).
3. **Check.** The ``k = max(min_top_k, ⌈top_k_frac · n⌉)`` best by ``Err_meta`` get ``S`` from
   the simulator too (``Err_real``). Kendall's τ_b between their ``Err_meta`` and ``Err_real``
   (:func:`scipy.stats.kendalltau`):
   * ``τ >= tau_min``: the optimizer is told ``Err_real`` for the ``k`` and, for the others,
     ``Err_meta + s`` with the shift ``s = max(0, max Err_real(k) - min Err_meta(rest))`` --
     their order among themselves is the model's and they rank behind the ``k`` (as the model
     said). So **every error the optimizer sees at or below the best real one is real**: its
     fitness stop (``Err < target``) can only fire on a simulated design, never on a
     meta-model claim (the method's Table IX: an ungated ANN claimed 0.99 % where the
     simulator gave 15 %);
   * ``τ < tau_min`` or undefined (ties, ``k < 2``): **fallback** -- the others are simulated
     too and the optimizer is told real errors only. With ``refit=True`` the meta-model is
     then refitted on its training data plus every design simulated in full so far (newest
     ``refit_max_rows`` rows), its quality cross-validated again and -- with the default
     ``use_omc=None`` -- the surrogate OMC re-selected by the gate. Refitting costs ``k_out``
     × (folds + 1) model fits (a GP on 10^2-10^3 rows: seconds each), so it is off by default.
4. With no surrogate OMC (nothing gated) a generation is simply simulated (mode ``"real"``).

The final design -- the best *simulated* one -- is simulated once more and reported with the
error the meta-model claims for it (its predictions for every objective OMC it has a model
of, the simulator's for the others: what an ungated surrogate optimizer would report) and the
actual error.

Counting
--------
``real_evaluations``: designs simulated for *all* objective OMC (the ``k`` per surrogate
generation, everyone in fallback/real generations, the final confirmation).
``partial_evaluations``: designs simulated for the real OMC ``R`` only (the rest of a
surrogate generation). ``group_runs``: design × cost-group (maneuver) runs of the simulator,
calibration ramps included (a ramp needed by both ``R`` and ``S`` runs twice for the checked
designs) -- the cost unit when some maneuvers run for everyone; a plain optimizer needs
``n × groups`` per generation. The DoE that trained the meta-model is not counted here.

Expected behaviour: while the designs of a generation differ in ``Err`` by more than the
model's error the checks pass; once the search has converged below the model's resolution
(global DoE, a few % of each OMC's range) they fail and the run continues on the simulator
-- the loop saves simulations in the early, coarse phase, not in the last digit.

References
----------
* Jin, Y. (2005): A comprehensive survey of fitness approximation in evolutionary
  computation. Soft Computing 9, 3-12.
* Hansen, N. (2019): A global surrogate assisted CMA-ES. GECCO '19, 664-672 (lq-CMA-ES; the
  Kendall-τ acceptance, ``cma/fitness_models.py``).
* Kendall, M.G. (1945): The treatment of ties in ranking problems. Biometrika 33, 239-251 (τ_b).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from scipy.stats import kendalltau

from ga.base import DesignSpace, Objective, OptimizationResult
from ga.factory import make_optimizer
from sim.evaluation import evaluate
from sim.maneuvers.runner import maneuvers_for, resolve
from sim.omc import get_omc
from sim.vehicle.parameters import DEFAULT_VEHICLE

if TYPE_CHECKING:
    from analysis.metamodel import TrainedMetaModel
    from sim.maneuvers.runner import ManeuverSpec
    from sim.tire.parameters import MFParameterBatch
    from sim.vehicle.parameters import VehicleParameters

#: Kendall τ below which a generation falls back to the simulator (pycma's lq-CMA-ES value).
TAU_MIN = 0.85


class RealEvaluator(Protocol):
    """The real simulator: OMC ``names`` of design rows ``X`` -> ``(n, len(names))`` (SI).

    Contract: a design's value of an OMC must not depend on which other OMC (or designs) are
    requested with it -- the loop asks for subsets. An evaluator may also offer
    ``groups(names) -> set[str]``, the cost groups (maneuvers) a request runs, including ones
    it needs for calibration; the loop then counts and splits by it.
    """

    def __call__(self, X: np.ndarray, names: Sequence[str]) -> np.ndarray: ...


class SimulatorEvaluator:
    """:class:`RealEvaluator` on :func:`sim.evaluate`: runs only the requested OMC's maneuvers.

    Maneuvers with a per-individual amplitude (step steer, single sine, frequency response,
    ...) take it from the ramp steer of the set at their speed (:mod:`sim.maneuvers.runner`);
    without that ramp in the call they would be calibrated on a default ramp and give other
    values. So a request always includes the set's ramp steers its maneuvers calibrate on
    (:meth:`groups`): subsets give the same values as the whole set.

    Parameters
    ----------
    base_tire:
        Base tire (batch of 1) the CV rows are translated onto.
    cv_names:
        Columns of the design rows.
    maneuvers:
        Maneuver names or ``(name, settings)`` pairs (their settings are kept when a subset
        runs).
    vehicle:
        Vehicle (default mid-size car).
    dt_scale:
        Factor on the maneuvers' integration steps.

    Attributes
    ----------
    calls, designs, maneuver_runs:
        Counters: evaluate calls, design rows, design × maneuver runs.
    wall_s:
        Seconds spent simulating.
    """

    def __init__(
        self,
        base_tire: MFParameterBatch,
        cv_names: Sequence[str],
        maneuvers: Sequence[ManeuverSpec],
        vehicle: VehicleParameters | None = None,
        dt_scale: float = 1.0,
    ) -> None:
        self.base_tire = base_tire
        self.cv_names = tuple(cv_names)
        self.specs = resolve(list(maneuvers))
        self.vehicle = DEFAULT_VEHICLE if vehicle is None else vehicle
        self.dt_scale = float(dt_scale)
        self.calls = self.designs = self.maneuver_runs = 0
        self.wall_s = 0.0

    def group(self, name: str) -> str:
        """The maneuver of OMC ``name``."""

        return get_omc(name).maneuver

    def _specs(self, names: Sequence[str]) -> list:
        """Settings of the maneuvers ``names`` need plus the ramp steers calibrating them."""

        return maneuvers_for(self.specs, {self.group(n) for n in names})

    def groups(self, names: Sequence[str]) -> set[str]:
        """Maneuvers a request for ``names`` runs (calibration ramps included)."""
        return {s.name for s in self._specs(names)} if names else set()

    def __call__(self, X: np.ndarray, names: Sequence[str]) -> np.ndarray:
        """Simulate the rows of ``X`` through the maneuvers ``names`` need; ``(n, len(names))``."""

        X = np.atleast_2d(np.asarray(X, dtype=float))
        names = list(names)
        if not names or X.shape[0] == 0:
            return np.empty((X.shape[0], len(names)))
        specs = self._specs(names)
        t0 = time.perf_counter()
        ev = evaluate(X, self.base_tire, self.vehicle, specs, names, cv_names=self.cv_names,
                      dt_scale=self.dt_scale)  # fmt: skip
        self.wall_s += time.perf_counter() - t0
        self.calls += 1
        self.designs += X.shape[0]
        self.maneuver_runs += X.shape[0] * len(specs)
        return ev.omc


@dataclass(frozen=True)
class SurrogateGeneration:
    """One generation of the surrogate loop.

    Attributes
    ----------
    generation:
        Index (0 = the optimizer's first).
    mode:
        ``"surrogate"`` (τ check passed), ``"fallback"`` (failed: all simulated) or ``"real"``
        (no surrogate OMC: all simulated).
    population:
        Designs asked.
    top_k:
        Designs re-simulated for the check (0 in ``"real"``).
    tau:
        Kendall τ_b of the check (NaN if none/undefined).
    real_full, real_partial:
        Designs simulated for all objective OMC / for the real OMC only, this generation.
    best_error:
        Best real error so far [%].
    best_meta_error:
        Best ``Err_meta`` of the generation [%] (NaN in ``"real"``).
    surrogate_omc:
        Number of OMC the meta-model stood in for.
    refit:
        The model was refitted after this generation.
    """

    generation: int
    mode: str
    population: int
    top_k: int
    tau: float
    real_full: int
    real_partial: int
    best_error: float
    best_meta_error: float
    surrogate_omc: int
    refit: bool = False


@dataclass
class SurrogateResult:
    """Outcome of :func:`surrogate_optimize` (or :func:`plain_optimize`).

    Attributes
    ----------
    best_x:
        Best simulated design (SI, ``space`` order).
    actual_error:
        Its error on the simulator, re-simulated [%].
    metamodel_error:
        The error the meta-model claims for it [%] (NaN for :func:`plain_optimize`).
    real_evaluations, partial_evaluations, group_runs:
        Simulator cost (module docstring), the final confirmation included.
    generations, fallbacks, refits:
        Told generations, generations that fell back, model refits.
    history:
        Per generation.
    best_omc:
        The final design's simulated OMC (objective order).
    metamodel_omc:
        The meta-model's prediction of them (NaN where it has no model).
    surrogate_omc:
        OMC the meta-model stood in for at the start.
    stop_reason:
        The optimizer's.
    wall_s, model_s:
        Wall-clock seconds in total and in the meta-model (predictions, refits).
    optimizer_result:
        The optimizer's own result (its ``best_error`` is the best *told* error -- real by
        construction, module docstring).
    """

    best_x: np.ndarray
    actual_error: float
    metamodel_error: float
    real_evaluations: int
    generations: int
    fallbacks: int
    history: list[SurrogateGeneration] = field(default_factory=list)
    partial_evaluations: int = 0
    group_runs: int = 0
    refits: int = 0
    best_omc: np.ndarray | None = None
    metamodel_omc: np.ndarray | None = None
    surrogate_omc: tuple[str, ...] = ()
    stop_reason: str | None = None
    wall_s: float = 0.0
    model_s: float = 0.0
    optimizer_result: OptimizationResult | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (NaN -> ``None``)."""

        def num(v: float) -> float | None:
            return None if not math.isfinite(v) else float(v)

        def arr(a: np.ndarray | None) -> list | None:
            return None if a is None else [num(float(v)) for v in a]

        return {
            "best_x": arr(self.best_x), "actual_error": num(self.actual_error),
            "metamodel_error": num(self.metamodel_error),
            "real_evaluations": self.real_evaluations,
            "partial_evaluations": self.partial_evaluations, "group_runs": self.group_runs,
            "generations": self.generations, "fallbacks": self.fallbacks, "refits": self.refits,
            "best_omc": arr(self.best_omc), "metamodel_omc": arr(self.metamodel_omc),
            "surrogate_omc": list(self.surrogate_omc), "stop_reason": self.stop_reason,
            "wall_s": self.wall_s, "model_s": self.model_s,
            "optimizer_best_error": (None if self.optimizer_result is None
                                     else num(self.optimizer_result.best_error)),
            "history": [{k: (num(v) if isinstance(v, float) else v) for k, v in asdict(h).items()}
                        for h in self.history],
        }  # fmt: skip


def doe_omc(metamodel: TrainedMetaModel, names: Sequence[str]) -> np.ndarray:
    """The meta-model's DoE outputs for the OMC ``names`` (rows of its DoE, SI, NaN missing)."""
    return np.asarray(metamodel.Y, dtype=float)[:, [metamodel.omc_names.index(n) for n in names]]


def _default_group(name: str) -> str:
    """The maneuver of a catalogue OMC, else the name itself (one group per criterion)."""

    try:
        return get_omc(name).maneuver
    except (KeyError, ValueError):
        return name


class _Ledger:
    """Cost counters and the best simulated design."""

    def __init__(self, objective: Objective, runs: Callable[[Sequence[str]], set[str]]) -> None:
        self.objective = objective
        self.runs = runs
        self.full = self.partial = self.group_runs = 0
        self.best_error = math.inf
        self.best_x: np.ndarray | None = None
        self.best_omc: np.ndarray | None = None
        self.pool_x: list[np.ndarray] = []
        self.pool_y: list[np.ndarray] = []

    def charge(self, n: int, names: Sequence[str]) -> None:
        self.group_runs += n * len(self.runs(names))

    def record_full(self, X: np.ndarray, O: np.ndarray, err: np.ndarray) -> None:
        self.full += X.shape[0]
        self.pool_x.append(X.copy())
        self.pool_y.append(O.copy())
        i = int(np.argmin(err))
        if err[i] < self.best_error:
            self.best_error, self.best_x, self.best_omc = float(err[i]), X[i].copy(), O[i].copy()


def _check_inputs(objective: Objective, space: DesignSpace, top_k_frac: float, min_top_k: int,
                  tau_min: float) -> None:  # fmt: skip
    if not objective.names:
        raise ValueError("objective: needs OMC names")
    if not 0.0 < top_k_frac <= 1.0:
        raise ValueError(f"top_k_frac: must lie in (0, 1], got {top_k_frac}")
    if isinstance(min_top_k, bool) or int(min_top_k) != min_top_k or min_top_k < 2:
        raise ValueError(f"min_top_k: must be an integer >= 2, got {min_top_k}")
    if not -1.0 <= tau_min <= 1.0:
        raise ValueError(f"tau_min: must lie in [-1, 1], got {tau_min}")
    if space.dim == 0:
        raise ValueError("space: no design variables")


def _cost_model(
    real_eval: object, names: Sequence[str], groups: Mapping[str, str] | None
) -> tuple[dict[str, str], Callable[[Sequence[str]], set[str]]]:
    """(OMC -> group, names -> groups a request runs): the caller's mapping, else the
    evaluator's ``group``/``groups``, else the catalogue maneuver (or the name itself)."""
    own_group = getattr(real_eval, "group", None)

    def group_of(n: str) -> str:
        if groups is not None and n in groups:
            return groups[n]
        return own_group(n) if callable(own_group) else _default_group(n)

    grp = {n: group_of(n) for n in names}
    own_runs = getattr(real_eval, "groups", None)
    if groups is None and callable(own_runs):
        return grp, lambda req: set(own_runs(list(req))) if req else set()
    return grp, lambda req: {grp[n] for n in req}


def split_omc(
    objective_names: Sequence[str],
    use: set[str],
    groups: Mapping[str, str],
    runs: Callable[[Sequence[str]], set[str]],
) -> tuple[list[str], list[str]]:
    """(surrogate OMC, real OMC). A group is surrogate only if all its objective OMC are used
    and the real OMC's request does not run it anyway (e.g. as a calibration ramp); repeated
    until nothing changes."""
    by_group: dict[str, list[str]] = {}
    for n in objective_names:
        by_group.setdefault(groups[n], []).append(n)
    sur = {n for n in objective_names if n in use}
    while True:
        whole = {n for n in sur if all(m in sur for m in by_group[groups[n]])}
        real = [n for n in objective_names if n not in whole]
        ran = runs(real) if real else set()
        new = {n for n in whole if groups[n] not in ran}
        if new == sur:
            break
        sur = new
    return [n for n in objective_names if n in sur], [n for n in objective_names if n not in sur]


def surrogate_optimize(
    objective: Objective,
    space: DesignSpace,
    metamodel: TrainedMetaModel,
    real_eval: RealEvaluator | Callable[[np.ndarray, Sequence[str]], np.ndarray],
    strategy: str = "cmaes",
    settings: dict | None = None,
    seed: int = 0,
    *,
    use_omc: Sequence[str] | None = None,
    groups: Mapping[str, str] | None = None,
    top_k_frac: float = 0.25,
    min_top_k: int = 6,
    tau_min: float = TAU_MIN,
    refit: bool = False,
    refit_max_rows: int | None = 2000,
) -> SurrogateResult:
    """Minimise the objective's ``Err`` with the meta-model ranking, the simulator checking.

    Parameters
    ----------
    objective:
        Targets, weights, OMC names (must name the criteria) and ranges; without ranges they
        are taken from the meta-model's DoE (``max - min`` per OMC, the method's
        normalisation over a Sobol' generation), so every OMC must then be a model output.
    space:
        Design variables; names and order must be the meta-model's CVs.
    metamodel:
        The :class:`~analysis.metamodel.TrainedMetaModel`.
    real_eval:
        The simulator (:class:`SimulatorEvaluator` or any :class:`RealEvaluator`).
    strategy, settings, seed:
        :func:`ga.make_optimizer` arguments (stop criteria in ``settings``).
    use_omc:
        OMC the meta-model may stand in for; default (``None``) the gated ones
        (:attr:`~analysis.metamodel.TrainedMetaModel.gated`), re-selected after a refit. Give
        a list to override the gate (tests, Table IX experiments).
    groups:
        OMC -> cost group (maneuver); default the evaluator's ``group``/``groups`` (with
        calibration dependencies), else the catalogue maneuver, or the name itself.
    top_k_frac, min_top_k:
        Designs re-simulated per generation: ``max(min_top_k, ⌈top_k_frac · n⌉)`` (at most
        ``n``). With ``min_top_k = 6`` τ >= 0.85 allows one discordant pair of 15.
    tau_min:
        Fallback threshold on Kendall's τ_b.
    refit, refit_max_rows:
        Refit after a fallback (module docstring) on at most this many newest rows.

    Returns
    -------
    SurrogateResult

    Raises
    ------
    ValueError
        Mismatched names, invalid loop settings, ranges unavailable.
    """
    _check_inputs(objective, space, top_k_frac, min_top_k, tau_min)
    t_start = time.perf_counter()
    if tuple(space.names) != tuple(metamodel.cv_names):
        raise ValueError(f"space: design variables {list(space.names)} are not the meta-model's "
                         f"CVs {list(metamodel.cv_names)}")  # fmt: skip
    names = list(objective.names)
    modelled = set(metamodel.omc_names)
    if objective.ranges is None:
        absent = [n for n in names if n not in modelled]
        if absent:
            raise ValueError(f"objective: no ranges and no DoE for {', '.join(absent)}")
        objective = objective.with_ranges_from(doe_omc(metamodel, names))
    forced = None if use_omc is None else set(use_omc)
    if forced is not None and not forced <= modelled:
        raise ValueError(f"use_omc: not outputs of the meta-model: "
                         f"{', '.join(sorted(forced - modelled))}")  # fmt: skip
    grp, runs = _cost_model(real_eval, names, groups)
    ledger = _Ledger(objective, runs)
    model = metamodel
    model_s = 0.0

    def selection(m: TrainedMetaModel) -> tuple[list[str], list[str]]:
        use = forced if forced is not None else set(m.gated)
        return split_omc(names, {n for n in use if n in m.models}, grp, runs)

    sur, real = selection(model)
    initial_sur = tuple(sur)
    col = {n: j for j, n in enumerate(names)}
    opt = make_optimizer(strategy, space, objective, settings, seed)
    history: list[SurrogateGeneration] = []
    fallbacks = refits = 0
    while not opt.done:
        X = opt.ask()
        n = X.shape[0]
        O = np.full((n, len(names)), np.nan)
        g = len(history)
        if not sur:  # nothing to stand in for: an ordinary generation
            O[:] = real_eval(X, names)
            ledger.charge(n, names)
            err = objective.error(O)
            ledger.record_full(X, O, err)
            opt.tell(fitness=err, omc=O)
            history.append(SurrogateGeneration(g, "real", n, 0, math.nan, n, 0,
                                               ledger.best_error, math.nan, 0))  # fmt: skip
            continue
        si, ri = [col[c] for c in sur], [col[c] for c in real]
        if real:
            O[:, ri] = real_eval(X, real)
            ledger.charge(n, real)
        t0 = time.perf_counter()
        O[:, si] = model.predict(X, sur)
        model_s += time.perf_counter() - t0
        e_meta = objective.error(O)
        k = min(n, max(int(min_top_k), math.ceil(top_k_frac * n)))
        order = np.argsort(e_meta, kind="stable")
        top, rest = order[:k], order[k:]
        O_real = O.copy()
        O_real[np.ix_(top, si)] = real_eval(X[top], sur)
        ledger.charge(k, sur)
        e_top = objective.error(O_real[top])
        tau = float(kendalltau(e_meta[top], e_top).statistic) if k >= 2 else math.nan
        if math.isfinite(tau) and tau >= tau_min:
            told = e_meta.copy()
            told[top] = e_top
            if rest.size:
                told[rest] = e_meta[rest] + max(0.0, float(e_top.max() - e_meta[rest].min()))
            ledger.record_full(X[top], O_real[top], e_top)
            ledger.partial += rest.size
            opt.tell(fitness=told, omc=O_real)  # the rest's S columns are predictions
            history.append(SurrogateGeneration(g, "surrogate", n, k, tau, k, int(rest.size),
                                               ledger.best_error, float(e_meta.min()),
                                               len(sur)))  # fmt: skip
            continue
        # fallback: everyone on the simulator
        if rest.size:
            O_real[np.ix_(rest, si)] = real_eval(X[rest], sur)
            ledger.charge(int(rest.size), sur)
        err = objective.error(O_real)
        ledger.record_full(X, O_real, err)
        opt.tell(fitness=err, omc=O_real)
        fallbacks += 1
        did_refit = False
        if refit:
            t0 = time.perf_counter()
            model = _refit(metamodel, ledger, names, refit_max_rows)
            model_s += time.perf_counter() - t0
            refits += 1
            did_refit = True
            sur, real = selection(model)
        history.append(SurrogateGeneration(g, "fallback", n, k, tau, n, 0, ledger.best_error,
                                           float(e_meta.min()), len(si), did_refit))  # fmt: skip
    return _final(opt, ledger, model, objective, names, real_eval, history, fallbacks, refits,
                  initial_sur, t_start, model_s)  # fmt: skip


def _refit(
    model: TrainedMetaModel, ledger: _Ledger, names: list[str], max_rows: int | None
) -> TrainedMetaModel:
    """The original model refitted on its DoE plus every design simulated in full so far
    (each refit starts from the DoE, so no row enters twice; the per-OMC NaN policy drops
    these rows for OMC outside the objective)."""
    X = np.vstack(ledger.pool_x)
    O = np.vstack(ledger.pool_y)
    Y = np.full((X.shape[0], len(model.omc_names)), np.nan)
    for j, n in enumerate(model.omc_names):
        if n in names:
            Y[:, j] = O[:, names.index(n)]
    return model.refit(X, Y, cross_validate=True, max_rows=max_rows)


def _final(opt, ledger: _Ledger, model: TrainedMetaModel | None, objective: Objective,
           names: list[str], real_eval, history: list[SurrogateGeneration], fallbacks: int,
           refits: int, initial_sur: tuple[str, ...], t_start: float,
           model_s: float) -> SurrogateResult:  # fmt: skip
    """Re-simulate the best simulated design; meta-model claim and actual error."""
    if ledger.best_x is None:
        raise RuntimeError("surrogate_optimize: no design was simulated")
    x = ledger.best_x[None, :]
    O = np.asarray(real_eval(x, names), dtype=float)
    ledger.charge(1, names)
    ledger.full += 1
    actual = float(objective.error(O)[0])
    meta_err, meta_omc = math.nan, None
    if model is not None:
        t0 = time.perf_counter()
        have = [n for n in names if n in model.models]
        meta_omc = np.full(len(names), np.nan)
        if have:
            meta_omc[[names.index(n) for n in have]] = model.predict(x, have)[0]
        model_s += time.perf_counter() - t0
        claim = np.where(np.isfinite(meta_omc), meta_omc, O[0])
        meta_err = float(objective.error(claim[None, :])[0])
    return SurrogateResult(
        best_x=ledger.best_x.copy(), actual_error=actual, metamodel_error=meta_err,
        real_evaluations=ledger.full, generations=len(history), fallbacks=fallbacks,
        history=history, partial_evaluations=ledger.partial, group_runs=ledger.group_runs,
        refits=refits, best_omc=O[0].copy(), metamodel_omc=meta_omc, surrogate_omc=initial_sur,
        stop_reason=opt.stop_reason, wall_s=time.perf_counter() - t_start, model_s=model_s,
        optimizer_result=opt.result(),
    )  # fmt: skip


def plain_optimize(
    objective: Objective,
    space: DesignSpace,
    real_eval: RealEvaluator | Callable[[np.ndarray, Sequence[str]], np.ndarray],
    strategy: str = "cmaes",
    settings: dict | None = None,
    seed: int = 0,
    *,
    groups: Mapping[str, str] | None = None,
) -> SurrogateResult:
    """The same optimizer on the simulator alone, with the same bookkeeping (the baseline).

    ``objective`` needs ranges (pass the surrogate run's for a comparable ``Err``), else they
    are measured on the first generation as usual. ``metamodel_error`` is NaN.
    """
    _check_inputs(objective, space, 1.0, 2, 0.0)
    t_start = time.perf_counter()
    names = list(objective.names)
    _, runs = _cost_model(real_eval, names, groups)
    opt = make_optimizer(strategy, space, objective, settings, seed)
    ledger: _Ledger | None = None
    history: list[SurrogateGeneration] = []
    while not opt.done:
        X = opt.ask()
        O = np.asarray(real_eval(X, names), dtype=float)
        if objective.ranges is None:
            objective = objective.with_ranges_from(O)
        if ledger is None:
            ledger = _Ledger(objective, runs)
        ledger.charge(X.shape[0], names)
        err = objective.error(O)
        ledger.record_full(X, O, err)
        opt.tell(fitness=err, omc=O)
        history.append(SurrogateGeneration(len(history), "real", X.shape[0], 0, math.nan,
                                           X.shape[0], 0, ledger.best_error, math.nan,
                                           0))  # fmt: skip
    assert ledger is not None  # at least one generation (max_generations >= 1)
    return _final(opt, ledger, None, objective, names, real_eval, history, 0, 0, (), t_start,
                  0.0)  # fmt: skip
