"""Meta-model-assisted least squares: the gated meta-model stands in for whole maneuvers in
the Jacobians of the ``lsq`` strategy, the simulator checks every step.

The population loop (:func:`analysis.surrogate_optimization.surrogate_optimize`) ranks a
generation on the meta-model; a Levenberg–Marquardt run (:mod:`ga.least_squares`) has no
population to rank, but most of its simulations are the ``d`` finite-difference designs of its
Jacobians. Here:

1. **Start**: the meta-model's DoE is generation 0 (:meth:`~ga.least_squares.
   LeastSquaresOptimizer.use_initial_designs`): its designs are simulated already (for the
   model), so the best of them is the first centre without a simulation more. The error's
   ranges are the DoE's (the method's normalisation over a Sobol' generation), as in the
   population loop.
2. **Jacobian**: the *surrogate OMC* — the gate's accepted criteria, restricted to whole
   maneuvers whose runs can be skipped (:func:`~analysis.surrogate_optimization.split_omc`,
   the same rule as the population loop) — are told ``o_c + (m(x_j) − m(x_c))`` (the centre's
   simulated value plus the model's difference, so the model supplies the slope); the *real
   OMC* are simulated at the ``d`` designs, their maneuvers only (partial simulations). With
   no surrogate OMC every Jacobian is simulated in full: the gate decides, not the caller.
3. **Step**: the ``candidates`` Levenberg–Marquardt designs are always simulated in full, so
   the centre — and the best design — is always a simulated one, and every step is a check
   of the Jacobian it came from.
4. **Fallback** (the runtime check): a step from a Jacobian with model rows that does not
   lower the merit, or lowers it by less than ``min_gain`` of its value, is followed by a
   Jacobian simulated in full at the (new or same) centre. That simulated Jacobian also
   measures the model: the relative difference of the model's rows from the simulated ones
   (:func:`slope_disagreement`, in residual units). The model supplies the next Jacobian
   again only when it is at most ``max_disagreement``; otherwise the Jacobians stay simulated
   and each one measures it again.
5. **Final**: the best simulated design is simulated once more and reported with the error
   the meta-model claims for it (:class:`~analysis.surrogate_optimization.SurrogateResult`).

Counting: ``real_evaluations`` are designs simulated in full (the start's DoE is the
caller's, not counted; add it), ``partial_evaluations`` the Jacobian designs simulated for
the real OMC only.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from analysis.surrogate_optimization import (
    RealEvaluator,
    SurrogateGeneration,
    SurrogateResult,
    _cost_model,
    _final,
    _Ledger,
    doe_omc,
    split_omc,
)
from ga import DesignSpace, Objective
from ga.least_squares import LeastSquaresOptimizer

if TYPE_CHECKING:
    from analysis.metamodel import TrainedMetaModel

#: A step from a Jacobian with model rows must lower the merit by this fraction, else the
#: next Jacobian is simulated in full.
MIN_GAIN = 0.2
#: Relative difference of the model's Jacobian rows from the simulated ones above which the
#: model does not supply the next Jacobian.
MAX_DISAGREEMENT = 0.25


def step_gain(opt: LeastSquaresOptimizer, merit_before: float) -> float:
    """The fraction of the centre's merit ``merit_before`` that the step just told removed
    (0 if it failed: the centre stayed)."""
    return 0.0 if opt.step_failed else (merit_before - opt.centre_merit()) / merit_before


def modelled_omc(metamodel: TrainedMetaModel, opt: LeastSquaresOptimizer, X: np.ndarray,
                 names: Sequence[str], sur: Sequence[str]) -> np.ndarray:  # fmt: skip
    """``(n, len(sur))`` told values of the surrogate OMC ``sur`` at Jacobian designs ``X``:
    the centre's simulated values plus the model's change, ``o_c + m(X) − m(x_c)`` (``names``:
    the objective's OMC, the order of ``o_c``)."""
    x_c, o_c = opt.centre()
    cols = [list(names).index(n) for n in sur]
    return o_c[cols] + metamodel.predict(X, sur) - metamodel.predict(x_c[None, :], sur)


def slope_disagreement(metamodel: TrainedMetaModel, objective: Objective, X: np.ndarray,
                       O: np.ndarray, x_c: np.ndarray, o_c: np.ndarray,
                       names: Sequence[str]) -> float:  # fmt: skip
    """``‖ΔM − ΔO‖ / ‖ΔO‖`` over the OMC ``names``: the model's changes ``ΔM = m(X) − m(x_c)``
    against the simulated ``ΔO = O − o_c`` at the Jacobian designs ``X``, each criterion in
    residual units (``w · 100 / range``) so that the weights count as in ``Err``. NaN (no
    finite simulated change) counts as a disagreement."""
    cols = [list(objective.names).index(n) for n in names]
    scale = (objective.weights * 100.0 / objective.ranges)[cols]
    d_sim = (O[:, cols] - o_c[cols][None, :]) * scale
    d_mod = (metamodel.predict(X, names) - metamodel.predict(x_c[None, :], names)) * scale
    ok = np.isfinite(d_sim) & np.isfinite(d_mod)
    norm = float(np.linalg.norm(d_sim[ok]))
    if not norm > 0.0:
        return math.nan
    return float(np.linalg.norm((d_mod - d_sim)[ok])) / norm


def surrogate_least_squares(
    objective: Objective,
    space: DesignSpace,
    metamodel: TrainedMetaModel,
    real_eval: RealEvaluator | Callable[[np.ndarray, Sequence[str]], np.ndarray],
    settings: dict | None = None,
    seed: int = 0,
    *,
    use_omc: Sequence[str] | None = None,
    groups: Mapping[str, str] | None = None,
    min_gain: float = MIN_GAIN,
    max_disagreement: float = MAX_DISAGREEMENT,
) -> SurrogateResult:
    """Minimise ``Err`` by least squares with the meta-model in the Jacobians (module doc).

    Parameters
    ----------
    objective:
        Targets, weights, OMC names; without ranges the DoE's ``max - min`` per OMC.
    space:
        Design variables; names and order must be the meta-model's CVs.
    metamodel:
        The :class:`~analysis.metamodel.TrainedMetaModel`; its DoE starts the run.
    real_eval:
        The simulator (:class:`~analysis.surrogate_optimization.SimulatorEvaluator` or any
        :class:`~analysis.surrogate_optimization.RealEvaluator`).
    settings, seed:
        :class:`ga.least_squares.LSQSettings` fields (``init_samples`` is the DoE's size) and
        the seed.
    use_omc:
        OMC the meta-model may stand in for; default the gated ones. Give a list to override
        the gate (tests, experiments).
    groups:
        OMC -> cost group (maneuver), as in :func:`~analysis.surrogate_optimization.
        surrogate_optimize`.
    min_gain:
        Fraction of the merit a model-assisted step must remove (in [0, 1)).
    max_disagreement:
        Largest :func:`slope_disagreement` at a simulated Jacobian for the model to supply
        the next one (> 0).

    Returns
    -------
    SurrogateResult
        ``generations`` counts the told generations after the start; ``fallbacks`` the
        Jacobians simulated in full after a model-assisted step fell short.

    Raises
    ------
    ValueError
        Mismatched names, ranges unavailable, an invalid ``min_gain``.
    """
    t_start = time.perf_counter()
    if tuple(space.names) != tuple(metamodel.cv_names):
        raise ValueError(f"space: design variables {list(space.names)} are not the meta-model's "
                         f"CVs {list(metamodel.cv_names)}")  # fmt: skip
    if not 0.0 <= min_gain < 1.0:
        raise ValueError(f"min_gain: must lie in [0, 1), got {min_gain}")
    if not max_disagreement > 0.0:
        raise ValueError(f"max_disagreement: must be > 0, got {max_disagreement}")
    names = list(objective.names)
    absent = [n for n in names if n not in metamodel.omc_names]
    if absent:
        raise ValueError(f"objective: the meta-model's DoE has no {', '.join(absent)}")
    if objective.ranges is None:
        objective = objective.with_ranges_from(doe_omc(metamodel, names))
    use = set(metamodel.gated) if use_omc is None else set(use_omc)
    grp, runs = _cost_model(real_eval, names, groups)
    sur, real = split_omc(names, {n for n in use if n in metamodel.models}, grp, runs)
    si, ri = [names.index(n) for n in sur], [names.index(n) for n in real]
    ledger = _Ledger(objective, runs)
    doe_x = np.asarray(metamodel.X, dtype=float)
    doe_y = doe_omc(metamodel, names)
    opt = LeastSquaresOptimizer(space, objective, {**(settings or {}),
                                                   "init_samples": len(doe_x)}, seed)  # fmt: skip
    opt.use_initial_designs(doe_x)
    opt.ask()
    opt.tell(omc=doe_y)
    ledger.best_error, ledger.best_x, ledger.best_omc = _best_of(objective, doe_x, doe_y)
    history: list[SurrogateGeneration] = []
    model_s = 0.0
    fallbacks = 0
    model_rows = False  # the Jacobian of the coming step has model rows
    simulate_next = False  # the next Jacobian is simulated in full (fallback)
    while not opt.done:
        phase = opt.phase
        X = opt.ask()
        n = X.shape[0]
        if phase == "jacobian" and sur and not simulate_next:
            O = np.full((n, len(names)), np.nan)
            if real:
                O[:, ri] = np.asarray(real_eval(X, real), dtype=float)
                ledger.partial += n
                ledger.charge(n, real)
            t0 = time.perf_counter()
            O[:, si] = modelled_omc(metamodel, opt, X, names, sur)
            model_s += time.perf_counter() - t0
            opt.tell(fitness=np.full(n, opt.best_error), omc=O)  # no modelled row is a best
            model_rows = True
            history.append(SurrogateGeneration(opt.generation - 1, "jacobian-model", n, 0,
                                               math.nan, 0, n if real else 0, ledger.best_error,
                                               math.nan, len(sur)))  # fmt: skip
            continue
        merit = opt.centre_merit() if phase == "step" else math.nan
        centre = opt.centre() if phase == "jacobian" and sur else None
        O = np.asarray(real_eval(X, names), dtype=float)
        ledger.charge(n, names)
        ledger.record_full(X, O, objective.error(O))
        opt.tell(omc=O)
        mode = "real"
        if phase == "jacobian":
            model_rows = False
            mode = "jacobian-real"
            if centre is not None:  # measure the model's slope against the simulated one
                t0 = time.perf_counter()
                disagreement = slope_disagreement(metamodel, objective, X, O, *centre, sur)
                model_s += time.perf_counter() - t0
                simulate_next = not disagreement <= max_disagreement
        elif phase == "step" and model_rows and not opt.done and step_gain(opt, merit) < min_gain:
            simulate_next, mode = True, "fallback"  # the model's slope fell short
            fallbacks += 1
            if opt.step_failed:
                opt.refresh_jacobian()
        history.append(SurrogateGeneration(opt.generation - 1, mode, n, 0, math.nan, n, 0,
                                           ledger.best_error, math.nan, len(sur)))  # fmt: skip
    return _final(opt, ledger, metamodel, objective, names, real_eval, history, fallbacks, 0,
                  tuple(sur), t_start, model_s)  # fmt: skip


def _best_of(objective: Objective, X: np.ndarray, O: np.ndarray):
    """(error, design, OMC) of the best simulated row of ``X``."""
    err = objective.error(O)
    i = int(np.argmin(err))
    return float(err[i]), X[i].copy(), O[i].copy()
