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

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from analysis.drivers.surrogate import (
    MAX_DISAGREEMENT,
    MIN_GAIN,
    SurrogateJacobianDriver,
    modelled_omc,
    slope_disagreement,
    step_gain,
)
from analysis.surrogate_optimization import (
    RealEvaluator,
    SurrogateResult,
    cost_groups,
    run_assisted,
)
from ga import DesignSpace, Objective

if TYPE_CHECKING:
    from analysis.metamodel import TrainedMetaModel

__all__ = [
    "MAX_DISAGREEMENT",
    "MIN_GAIN",
    "modelled_omc",
    "slope_disagreement",
    "step_gain",
    "surrogate_least_squares",
]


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
    names = list(objective.names)
    absent = [n for n in names if n not in metamodel.omc_names]
    if absent:
        raise ValueError(f"objective: the meta-model's DoE has no {', '.join(absent)}")
    grp, runs_map, runs = cost_groups(real_eval, names, groups)
    driver = SurrogateJacobianDriver(
        "lsq", space, objective, groups=grp, runs=runs_map, settings=settings, seed=seed,
        model=metamodel, use_omc=use_omc, min_gain=min_gain, max_disagreement=max_disagreement,
    )  # fmt: skip
    return run_assisted(driver, real_eval, names, runs)
