"""``OptimizeDriver``: a plain optimization — any registered strategy (:mod:`ga.factory`)
against the job's objective; a plan is the optimizer's next generation."""

from __future__ import annotations

from typing import Any, ClassVar, Self

import numpy as np

from analysis.drivers.base import Plan, SearchDriver, Told
from ga.base import DesignSpace, Objective, Optimizer
from ga.factory import make_optimizer, needs_objective, optimizer_from_json
from ga.objective_record import complete_ranges, objective_of


class OptimizeDriver(SearchDriver):
    """Search the design variables for the objective's targets.

    Parameters
    ----------
    strategy, settings, seed:
        The optimizer (:data:`ga.factory.REGISTRY`) and its settings.
    space:
        Design variables and bounds.
    objective:
        Targets, weights and (optionally) ranges, as an :class:`~ga.base.Objective` or its
        stored record (:mod:`ga.objective_record`, with ``given_ranges``); ranges left
        ``None`` are measured on the first told generation (the method's rule,
        :func:`ga.objective_record.complete_ranges`).
    """

    kind: ClassVar[str] = "optimize"

    def __init__(self, strategy: str, space: DesignSpace, objective: Objective | dict,
                 settings: dict | None = None, seed: int = 0) -> None:  # fmt: skip
        self.objective = objective.to_dict() if isinstance(objective, Objective) else objective
        self.optimizer: Optimizer = make_optimizer(
            strategy, space, objective_of(self.objective) if needs_objective(strategy) else None,
            settings, seed,
        )  # fmt: skip

    def plan(self) -> Plan:
        if self.done:
            raise RuntimeError(f"plan: the job is done ({self.optimizer.stop_reason})")
        phase, start = self.optimizer.asking()
        return Plan(self.optimizer.ask(), phase, start)

    def tell(self, omc: np.ndarray, prepared: Any = None) -> Told:
        omc = np.asarray(omc, dtype=float)
        if self.objective.get("ranges") is None:
            self.objective = complete_ranges(self.objective, omc)
        err = objective_of(self.objective).error(omc)
        self.optimizer.tell(fitness=err, omc=omc)
        best_so_far, mutation = self.figures()
        return Told(fitness=err, best_error=float(np.min(err)), best_so_far=best_so_far,
                    mutation_rate=mutation, simulated=np.ones(len(err), dtype=bool),
                    errors=err)  # fmt: skip

    def result(self) -> dict:
        if not self.done:
            raise RuntimeError("result: the job is not done")
        r = self.optimizer.result()
        return {"kind": self.kind, "strategy": r.strategy, "best_error": r.best_error,
                "cvs": dict(zip(self.optimizer.space.names, map(float, r.best_x), strict=True)),
                "generations": r.generations, "evaluations": r.evaluations,
                "stop_reason": r.stop_reason}  # fmt: skip

    def state(self) -> dict:
        return {"kind": self.kind, "objective": self.objective,
                "optimizer": self.optimizer_state()}  # fmt: skip

    @classmethod
    def from_state(cls, state: dict) -> Self:
        driver = cls.__new__(cls)
        driver.objective = state["objective"]
        driver.optimizer = optimizer_from_json(state["optimizer"])
        return driver
