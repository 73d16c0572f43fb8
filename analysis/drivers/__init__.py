"""Job drivers: one serialisable ask/tell object per job kind, run by the library loop
(:func:`analysis.drivers.loop.run`) and, in the next step of issue 24, by the service's
coordinator (ADR 0021). A driver emits evaluation *plans* (designs and what to evaluate) and
consumes their results; it knows nothing of databases or executors."""

from analysis.drivers.base import JobDriver, Plan
from analysis.drivers.loop import driver_from_state, run
from analysis.drivers.optimize import OptimizeDriver
from analysis.drivers.study import StudyDriver

__all__ = ["JobDriver", "OptimizeDriver", "Plan", "StudyDriver", "driver_from_state", "run"]
