"""Job drivers: one serialisable ask/tell object per job kind, run by the library loop
(:func:`analysis.drivers.loop.run`) and by the service's coordinator (ADR 0021). A driver
emits evaluation *plans* (designs and what to evaluate) and consumes their results; it knows
nothing of databases or executors."""

from analysis.drivers.base import DriverError, JobDriver, Plan, Told
from analysis.drivers.loop import driver_from_state, run
from analysis.drivers.optimize import OptimizeDriver
from analysis.drivers.study import StudyDriver
from analysis.drivers.surrogate import SurrogateJacobianDriver, SurrogateRankingDriver

__all__ = [
    "DriverError",
    "JobDriver",
    "OptimizeDriver",
    "Plan",
    "StudyDriver",
    "SurrogateJacobianDriver",
    "SurrogateRankingDriver",
    "Told",
    "driver_from_state",
    "run",
]
