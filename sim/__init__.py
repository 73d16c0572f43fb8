"""tireopt's numerical core: tire (``sim.tire``), vehicle, maneuvers, OMC.

``sim.evaluate(designs, base_tire, vehicle, maneuvers, omc)`` is the one function
the optimizer's workers call (:func:`sim.evaluation.evaluate`); it is imported
lazily so that ``import sim.tire`` stays light.
"""

from __future__ import annotations

__all__ = ["Evaluation", "evaluate"]


def __getattr__(name: str):
    if name in __all__:
        # deferred: start-up: `import sim` loads the evaluation stack only when it is used (PEP 562)
        from sim import evaluation

        return getattr(evaluation, name)
    raise AttributeError(f"module 'sim' has no attribute {name!r}")
