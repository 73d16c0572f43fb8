"""``OptimizeDriver``: a plain optimization — any registered strategy (:mod:`ga.factory`)
against the job's objective; a plan is the optimizer's next generation."""

from __future__ import annotations

import json
from typing import ClassVar, Self

import numpy as np

from analysis.drivers.base import JobDriver, Plan
from ga.base import DesignSpace, Objective, Optimizer
from ga.factory import make_optimizer, optimizer_from_json


class OptimizeDriver(JobDriver):
    """Search the design variables for the objective's targets.

    Parameters
    ----------
    strategy, settings, seed:
        The optimizer (:data:`ga.factory.REGISTRY`) and its settings.
    space:
        Design variables and bounds.
    objective:
        Targets, weights and (optionally) ranges; ranges left ``None`` are measured on the
        first told generation (the method's rule, :meth:`ga.base.Objective.with_ranges_from`).
    """

    kind: ClassVar[str] = "optimize"

    def __init__(self, strategy: str, space: DesignSpace, objective: Objective,
                 settings: dict | None = None, seed: int = 0) -> None:  # fmt: skip
        self.optimizer: Optimizer = make_optimizer(strategy, space, objective, settings, seed)

    def plan(self) -> Plan:
        if self.done:
            raise RuntimeError(f"plan: the job is done ({self.optimizer.stop_reason})")
        phase, start = self.optimizer.asking()
        return Plan(self.optimizer.ask(), phase, start)

    def tell(self, omc: np.ndarray) -> None:
        self.optimizer.tell(omc=np.asarray(omc, dtype=float))

    @property
    def done(self) -> bool:
        return self.optimizer.done

    def result(self) -> dict:
        if not self.done:
            raise RuntimeError("result: the job is not done")
        r = self.optimizer.result()
        return {"kind": self.kind, "strategy": r.strategy, "best_error": r.best_error,
                "cvs": dict(zip(self.optimizer.space.names, map(float, r.best_x), strict=True)),
                "generations": r.generations, "evaluations": r.evaluations,
                "stop_reason": r.stop_reason}  # fmt: skip

    def state(self) -> dict:
        return {"kind": self.kind, "optimizer": json.loads(self.optimizer.to_json())}

    @classmethod
    def from_state(cls, state: dict) -> Self:
        driver = cls.__new__(cls)
        driver.optimizer = optimizer_from_json(state["optimizer"])
        return driver
