"""One constructor for every strategy, and restoring any optimizer from its JSON state."""

from __future__ import annotations

import importlib
import json

from ga.base import DesignSpace, Objective, Optimizer, SettingsError

#: The strategy registry: name -> "module:Class" of its :class:`~ga.base.Optimizer`. A new
#: strategy is one module in ``ga/`` and one line here; its title, settings model, cost model
#: (``largest_generation``) and meta-model assistance are attributes of its class, and the
#: job spec's enumeration, the cost cap, the catalogue and the OpenAPI document follow.
#: The first is the default strategy. Classes are imported on demand (CMA-ES pulls in ``cma``).
REGISTRY: dict[str, str] = {
    "auto": "ga.auto:AutoOptimizer",
    "ga+lsq": "ga.auto:GALSQOptimizer",
    "ga": "ga.genetic:GeneticAlgorithm",
    "cmaes": "ga.cmaes:CMAESOptimizer",
    "de": "ga.differential_evolution:DEOptimizer",
    "lsq": "ga.least_squares:LeastSquaresOptimizer",
    "sobol": "ga.quasi_random:QuasiRandomSearch",
}
STRATEGIES = tuple(REGISTRY)


def strategy_class(strategy: str) -> type[Optimizer]:
    """The optimizer class of a registered strategy; :class:`SettingsError` naming the
    known ones otherwise."""
    if strategy not in REGISTRY:
        raise SettingsError(f"strategy: unknown '{strategy}'; known: {', '.join(STRATEGIES)}")
    module, name = REGISTRY[strategy].split(":")
    return getattr(importlib.import_module(module), name)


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
    return strategy_class(strategy)(space, objective, settings, seed)


def optimizer_from_json(text: str | dict) -> Optimizer:
    """Restore the optimizer saved by :meth:`Optimizer.to_json` exactly."""
    state = json.loads(text) if isinstance(text, str) else dict(text)
    return strategy_class(str(state.get("strategy"))).from_state(state)


def validated_settings(strategy: str, settings: dict | None):
    """The strategy's settings model for ``settings`` (coerced and checked by pydantic: a
    number sent as a string becomes the number); :class:`SettingsError` naming the field."""
    return strategy_class(strategy).settings_type.validated(settings)


def largest_generation(strategy: str, settings, dim: int) -> int:
    """The most designs one generation of ``strategy`` asks with validated ``settings``
    (:func:`validated_settings`) over ``dim`` variables."""
    return int(strategy_class(strategy).largest_generation(settings, dim))


def needs_objective(strategy: str) -> bool:
    """True if ``strategy`` reads the objective's targets itself (not only told errors)."""
    return bool(getattr(strategy_class(strategy), "needs_objective", False))


def surrogate_assist(strategy: str) -> str | None:
    """How a meta-model can assist ``strategy``: ``"ranking"``, ``"jacobian"`` or ``None``
    (:attr:`ga.base.Optimizer.surrogate_assist`)."""
    return strategy_class(strategy).surrogate_assist
