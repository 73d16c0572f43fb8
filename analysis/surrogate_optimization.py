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

from analysis.drivers.base import JobDriver, Plan
from analysis.drivers.loop import run as run_driver
from analysis.drivers.surrogate import TAU_MIN, SurrogateRankingDriver, split_omc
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

__all__ = [
    "TAU_MIN",
    "RealEvaluator",
    "SimulatorEvaluator",
    "SurrogateGeneration",
    "SurrogateResult",
    "doe_omc",
    "plain_optimize",
    "split_omc",
    "surrogate_optimize",
]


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


def cost_groups(real_eval: object, names: Sequence[str], groups: Mapping[str, str] | None
                ) -> tuple[dict[str, str], dict[str, list[str]], Callable]:  # fmt: skip
    """The drivers' cost model (``groups``, ``runs``: group → the groups a request for it
    runs) and the request's runs function of :func:`_cost_model`."""
    grp, runs = _cost_model(real_eval, names, groups)
    one = {}
    for n in names:
        one.setdefault(grp[n], n)
    return grp, {g: sorted(runs([n])) for g, n in one.items()}, runs


def run_assisted(driver: JobDriver, real_eval, names: list[str],
                 runs: Callable) -> SurrogateResult:  # fmt: skip
    """The library loop over an assisted driver (:mod:`analysis.drivers.surrogate`): each
    plan's rows simulated for its criteria by ``real_eval``, then the best simulated design
    once more (the final confirmation) and the result with its counts."""
    t_start = time.perf_counter()
    initial_sur = tuple(driver.sur)
    group_runs = 0
    col = {n: j for j, n in enumerate(names)}

    def evaluate(plan: Plan) -> np.ndarray:
        nonlocal group_runs
        rows = plan.selected()
        crit = names if plan.criteria is None else list(plan.criteria)
        O = np.full((len(rows), len(names)), np.nan)
        if crit and len(rows):
            O[:, [col[c] for c in crit]] = real_eval(plan.designs[rows], crit)
            group_runs += len(rows) * len(runs(crit))
        return O

    run_driver(driver, evaluate)
    history = [_generation(driver, g, r) for g, r in enumerate(driver.records)]
    rep = driver.report()["surrogate"]
    partial = sum(h.real_partial for h in history)
    return _final(driver.optimizer, driver.best[1], driver.model,
                  Objective.from_dict(driver.objective), names, real_eval, history,
                  driver.fallbacks, driver.refits, initial_sur, t_start, driver.model_s,
                  rep["real_evaluations"], partial, group_runs, runs)  # fmt: skip


def _generation(driver: JobDriver, g: int, r: dict) -> SurrogateGeneration:
    """A driver's generation record as the library's history entry."""
    lsq = driver.kind == "surrogate-jacobian"
    return SurrogateGeneration(
        g + 1 if lsq else g, r["mode"], int(r["population"]), int(r.get("k", 0)),
        float(r.get("tau", math.nan)), int(r["full"]),
        int(r["partial"] if lsq else r["unchecked"]),
        math.inf if r["best_error"] is None else float(r["best_error"]),
        float(r.get("best_meta_error", math.nan)), int(r["surrogate_omc"]),
        bool(r.get("refit", False)),
    )  # fmt: skip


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
    """Minimise the objective's ``Err`` with the meta-model ranking, the simulator checking:
    :class:`~analysis.drivers.surrogate.SurrogateRankingDriver` (the service's loop too) on
    ``real_eval``.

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
    names = list(objective.names)
    if not names:
        raise ValueError("objective: needs OMC names")
    grp, runs_map, runs = cost_groups(real_eval, names, groups)
    driver = SurrogateRankingDriver(
        strategy, space, objective, groups=grp, runs=runs_map, settings=settings, seed=seed,
        model=metamodel, use_omc=use_omc, top_k_frac=top_k_frac, min_top_k=min_top_k,
        tau_min=tau_min, refit=refit, refit_max_rows=refit_max_rows,
    )  # fmt: skip
    return run_assisted(driver, real_eval, names, runs)


def _final(opt, best_x: np.ndarray | None, model: TrainedMetaModel | None,
           objective: Objective, names: list[str], real_eval,
           history: list[SurrogateGeneration], fallbacks: int, refits: int,
           initial_sur: tuple[str, ...], t_start: float, model_s: float, full: int,
           partial: int, group_runs: int, runs: Callable) -> SurrogateResult:  # fmt: skip
    """Re-simulate the best simulated design; meta-model claim and actual error."""
    if best_x is None:
        raise RuntimeError("surrogate_optimize: no design was simulated")
    x = best_x[None, :]
    O = np.asarray(real_eval(x, names), dtype=float)
    group_runs += len(runs(names))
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
        best_x=best_x.copy(), actual_error=actual, metamodel_error=meta_err,
        real_evaluations=full + 1, generations=len(history), fallbacks=fallbacks,
        history=history, partial_evaluations=partial, group_runs=group_runs,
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
    if not objective.names:
        raise ValueError("objective: needs OMC names")
    if space.dim == 0:
        raise ValueError("space: no design variables")
    t_start = time.perf_counter()
    names = list(objective.names)
    _, runs = _cost_model(real_eval, names, groups)
    opt = make_optimizer(strategy, space, objective, settings, seed)
    history: list[SurrogateGeneration] = []
    full = group_runs = 0
    best_error, best_x = math.inf, None
    while not opt.done:
        X = opt.ask()
        O = np.asarray(real_eval(X, names), dtype=float)
        if objective.ranges is None:
            objective = objective.with_ranges_from(O)
        group_runs += X.shape[0] * len(runs(names))
        err = objective.error(O)
        full += X.shape[0]
        i = int(np.argmin(err))
        if err[i] < best_error:
            best_error, best_x = float(err[i]), X[i].copy()
        opt.tell(fitness=err, omc=O)
        history.append(SurrogateGeneration(len(history), "real", X.shape[0], 0, math.nan,
                                           X.shape[0], 0, best_error, math.nan, 0))  # fmt: skip
    return _final(opt, best_x, None, objective, names, real_eval, history, 0, 0, (), t_start,
                  0.0, full, 0, group_runs, runs)  # fmt: skip
