"""``StudyDriver``: an analysis of the design space (sensitivity, correlation, metamodel) —
one plan, the study's sample (:func:`analysis.studies.sample`), then its analysis
(:func:`analysis.studies.study_result`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar, Self

import numpy as np

from analysis.drivers.base import DriverError, JobDriver, Plan, Told
from analysis.studies import sample, study_result


class StudyDriver(JobDriver):
    """A study of ``kind`` over the box ``[lb, ub]`` of ``cv_names``, reporting the criteria
    ``omc_names``; ``options``: the analysis' settings (``n`` and the keywords of
    :func:`analysis.studies.study_result`)."""

    KINDS: ClassVar[tuple[str, ...]] = ("sensitivity", "correlation", "metamodel")
    kind: ClassVar[str] = "study"

    def __init__(self, study: str, cv_names: Sequence[str], lb: Sequence[float],
                 ub: Sequence[float], omc_names: Sequence[str], n: int, seed: int = 0,
                 **options) -> None:  # fmt: skip
        if study not in self.KINDS:
            raise ValueError(f"kind: unknown study '{study}'; known: {', '.join(self.KINDS)}")
        self.study, self.seed, self.n = study, int(seed), int(n)
        self.cv_names, self.omc_names = list(cv_names), list(omc_names)
        self.lb, self.ub = [float(v) for v in lb], [float(v) for v in ub]
        self.options = dict(options)
        self.analysis: dict | None = None
        self._designs: np.ndarray | None = None  #: the sample (derived: not in the state)

    def plan(self) -> Plan:
        if self.done:
            raise RuntimeError("plan: the study is done")
        if self._designs is None:
            self._designs = sample(self.study, self.lb, self.ub, self.n, self.seed)
        return Plan(self._designs)

    def tell(self, omc: np.ndarray, prepared: Any = None) -> Told:
        """The sample's criteria: the analysis (:class:`DriverError` naming the study when it
        cannot be computed, e.g. too many missing criteria). A study has no objective: every
        row's error is 0."""
        designs = self.plan().designs
        try:
            self.analysis = study_result(self.study, designs, np.asarray(omc, dtype=float),
                                         self.omc_names, self.cv_names, self.lb, self.ub,
                                         n=self.n, seed=self.seed, **self.options)  # fmt: skip
        except ValueError as exc:
            raise DriverError(f"{self.study}: {exc}") from None
        zero = np.zeros(len(designs))
        return Told(fitness=zero, best_error=0.0, simulated=np.ones(len(designs), dtype=bool),
                    errors=zero)  # fmt: skip

    @property
    def done(self) -> bool:
        return self.analysis is not None

    def result(self) -> dict:
        if not self.done:
            raise RuntimeError("result: the study is not done")
        return {"kind": self.study, "analysis": self.analysis}

    def state(self) -> dict:
        return {"kind": self.study, "cv_names": self.cv_names, "lb": self.lb, "ub": self.ub,
                "omc_names": self.omc_names, "n": self.n, "seed": self.seed,
                "options": self.options, "analysis": self.analysis}  # fmt: skip

    @classmethod
    def from_state(cls, state: dict) -> Self:
        driver = cls(state["kind"], state["cv_names"], state["lb"], state["ub"],
                     state["omc_names"], state["n"], state["seed"], **state["options"])  # fmt: skip
        driver.analysis = state["analysis"]
        return driver
