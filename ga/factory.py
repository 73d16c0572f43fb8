"""One constructor for every strategy, and restoring any optimizer from its JSON state."""

from __future__ import annotations

import json

from ga.base import DesignSpace, Objective, Optimizer, SettingsError

STRATEGIES = ("auto", "ga+lsq", "ga", "cmaes", "de", "lsq")


def _class(strategy: str) -> type:
    """The class of a known strategy (imported on demand: CMA-ES pulls in ``cma``)."""
    if strategy == "ga":
        from ga.genetic import GeneticAlgorithm

        return GeneticAlgorithm
    if strategy == "cmaes":
        from ga.cmaes import CMAESOptimizer

        return CMAESOptimizer
    if strategy == "auto":
        from ga.auto import AutoOptimizer

        return AutoOptimizer
    if strategy == "ga+lsq":
        from ga.auto import GALSQOptimizer

        return GALSQOptimizer
    if strategy == "lsq":
        from ga.least_squares import LeastSquaresOptimizer

        return LeastSquaresOptimizer
    from ga.differential_evolution import DEOptimizer

    return DEOptimizer


def make_optimizer(
    strategy: str,
    space: DesignSpace,
    objective: Objective | None = None,
    settings: dict | None = None,
    seed: int = 0,
) -> Optimizer:
    """An optimizer of ``strategy`` (:data:`STRATEGIES`); the caller need not care which.
    ``lsq``, ``auto`` and ``ga+lsq`` work on the OMC residuals and need ``objective`` by the
    first tell."""
    if strategy not in STRATEGIES:
        raise SettingsError(f"strategy: unknown '{strategy}'; known: {', '.join(STRATEGIES)}")
    return _class(strategy)(space, objective, settings, seed)


def optimizer_from_json(text: str | dict) -> Optimizer:
    """Restore the optimizer saved by :meth:`Optimizer.to_json` exactly."""
    state = json.loads(text) if isinstance(text, str) else dict(text)
    strategy = state.get("strategy")
    if strategy not in STRATEGIES:
        raise SettingsError(f"strategy: unknown '{strategy}'; known: {', '.join(STRATEGIES)}")
    return _class(strategy).from_state(state)


def validated_settings(strategy: str, settings: dict | None):
    """The strategy's settings model for ``settings`` (coerced and checked by pydantic: a
    number sent as a string becomes the number); :class:`SettingsError` naming the field."""
    if strategy not in STRATEGIES:
        raise SettingsError(f"strategy: unknown '{strategy}'; known: {', '.join(STRATEGIES)}")
    return _class(strategy).settings_type.validated(settings)


def largest_generation(strategy: str, settings, dim: int) -> int:
    """The most designs one generation of ``strategy`` asks with validated ``settings``
    (:func:`validated_settings`) over ``dim`` variables."""
    return int(_class(strategy).largest_generation(settings, dim))


def needs_objective(strategy: str) -> bool:
    """True if ``strategy`` reads the objective's targets itself (not only told errors)."""
    return bool(getattr(_class(strategy), "needs_objective", False))
