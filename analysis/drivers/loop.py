"""The library loop over a driver: what the service's coordinator does with rows, executors
and a database, here with one function call per plan."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from analysis.drivers.base import JobDriver, Plan
from analysis.drivers.optimize import OptimizeDriver
from analysis.drivers.study import StudyDriver
from analysis.drivers.surrogate import ASSISTED_DRIVERS


def run(driver: JobDriver, evaluate: Callable[[Plan], np.ndarray],
        on_plan: Callable[[JobDriver], None] | None = None) -> dict:  # fmt: skip
    """Plan → ``evaluate(plan)`` (the criteria of the plan's rows, (len(rows), k), NaN where
    not asked) → the driver's preparation, if any → tell, until the driver is done; its
    result. ``on_plan(driver)`` is called after every tell (a checkpoint, progress)."""
    while not driver.done:
        plan = driver.plan()
        omc = evaluate(plan)
        work = driver.prepare(omc)
        driver.tell(omc, None if work is None else work())
        if on_plan is not None:
            on_plan(driver)
    return driver.result()


def driver_from_state(state: dict) -> JobDriver:
    """The driver a :meth:`JobDriver.state` belongs to, restored."""
    kinds = {
        OptimizeDriver.kind: OptimizeDriver,
        **{k: StudyDriver for k in StudyDriver.KINDS},
        **ASSISTED_DRIVERS,
    }
    kind = state.get("kind")
    if kind not in kinds:
        raise ValueError(f"kind: unknown driver '{kind}'; known: {', '.join(kinds)}")
    return kinds[kind].from_state(state)
