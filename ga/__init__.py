"""tireopt's optimizers: the method's binary GA and rival strategies behind one ask/tell interface.

Independent of databases, HTTP and the simulator — usable from a notebook::

    from ga import DesignSpace, Objective, make_optimizer
"""

from ga.base import (
    DesignSpace,
    GenerationRecord,
    Objective,
    OptimizationResult,
    Optimizer,
    SettingsError,
)
from ga.factory import STRATEGIES, make_optimizer, optimizer_from_json
from ga.settings import GASettings

__all__ = [
    "STRATEGIES",
    "DesignSpace",
    "GASettings",
    "GenerationRecord",
    "Objective",
    "OptimizationResult",
    "Optimizer",
    "SettingsError",
    "make_optimizer",
    "optimizer_from_json",
]
