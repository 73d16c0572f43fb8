"""The driver of a job (:mod:`analysis.drivers`) from its spec and frozen context: what the
coordinator runs, the same object the library loop runs."""

from __future__ import annotations

import json

from analysis.drivers import (
    DriverError,
    JobDriver,
    OptimizeDriver,
    StudyDriver,
    SurrogateJacobianDriver,
    SurrogateRankingDriver,
    driver_from_state,
)
from ga.base import SettingsError
from ga.factory import surrogate_assist
from services.context import JobContext
from services.evaluation import simulate_tire_omc
from services.spec import STUDY_KINDS, GateSpec, JobSpec, objective_from_spec
from sim.maneuvers.runner import maneuvers_for
from sim.omc import get_omc

#: The job's settings a meta-model-assisted result echoes (``optimizer.surrogate``).
_SURROGATE_ECHO = ("model", "doe_size", "folds", "top_k_frac", "min_top_k", "tau_min", "gate")


def cost_model(ctx: JobContext) -> tuple[dict[str, str], dict[str, list[str]]]:
    """(OMC → maneuver, maneuver → the maneuvers a request for it runs: itself and the ramp
    steers calibrating it, :func:`sim.maneuvers.runner.maneuvers_for`)."""
    specs = ctx.maneuver_specs()
    groups = {n: get_omc(n).maneuver for n in ctx.omc}
    runs = {g: sorted(m.name for m in maneuvers_for(specs, {g})) for g in set(groups.values())}
    return groups, runs


def job_objective(spec: JobSpec, ctx: JobContext) -> tuple[JobContext, dict, list[str]]:
    """(context, objective record, dropped OMC) of a job that starts: targets from the spec,
    or simulated on the target tire (``targets_from_tire``). By default the criteria the
    target tire does not have (e.g. the critical speed of an understeering car) are dropped
    from the job; named explicitly, a missing one fails it (:class:`DriverError`)."""
    if spec.targets_from_tire is None:
        return ctx, objective_from_spec(spec, None, ctx.omc), []
    values, missing = simulate_tire_omc(ctx)
    if missing and spec.targets_from_tire.omc is not None:
        raise DriverError(f"targets_from_tire: the target tire misses {missing[0]}")
    keep = [j for j, v in enumerate(values) if v is not None]
    if not keep:
        raise DriverError("targets_from_tire: the target tire has none of the OMC")
    dropped = [n for j, n in enumerate(ctx.omc) if values[j] is None]
    ctx = ctx.changed(omc=[ctx.omc[j] for j in keep])
    return ctx, objective_from_spec(spec, [values[j] for j in keep], ctx.omc), dropped


def job_driver(spec: JobSpec, ctx: JobContext, objective: dict) -> JobDriver:
    """A new job's driver. :class:`DriverError` names a setting the strategy refuses."""
    if spec.kind in STUDY_KINDS:
        st = spec.study
        return StudyDriver(spec.kind, ctx.cv_names, ctx.lb, ctx.ub, ctx.omc, n=st.n,
                           seed=spec.seed, n_bootstrap=st.n_bootstrap, conf=st.conf,
                           threshold=st.threshold, model=st.model, folds=st.folds)  # fmt: skip
    strategy, settings = spec.optimizer.strategy, spec.optimizer.settings
    space = spec.design_space(ctx.base_tire.parameters)
    sur = ctx.surrogate
    try:
        if sur is None:
            return OptimizeDriver(strategy, space, objective, settings, spec.seed)
        groups, runs = cost_model(ctx)
        gate = GateSpec.model_validate(sur.get("gate") or {}).gate_fields()
        fit = {"kind": sur["model"], "folds": int(sur["folds"]), "seed": spec.seed,
               "lb": ctx.lb, "ub": ctx.ub, "doe_size": int(sur["doe_size"]),
               "gate": gate}  # fmt: skip
        common = {"groups": groups, "runs": runs, "settings": settings, "seed": spec.seed,
                  "fit": fit, "info": {k: sur[k] for k in _SURROGATE_ECHO}}  # fmt: skip
        if surrogate_assist(strategy) == "jacobian":
            return SurrogateJacobianDriver(strategy, space, objective, **common)
        return SurrogateRankingDriver(strategy, space, objective, top_k_frac=sur["top_k_frac"],
                                      min_top_k=sur["min_top_k"], tau_min=sur["tau_min"],
                                      **common)  # fmt: skip
    except SettingsError as exc:
        raise DriverError(f"optimizer.settings: {exc}") from None


def restored_driver(text: str, objective: dict | None, ctx: JobContext) -> JobDriver:
    """The driver of a stored generation's state. A plain optimizer's state written before
    drivers (no ``kind``) is wrapped with the job's ``objective``."""
    state = json.loads(text)
    if "kind" not in state and "strategy" in state:
        if objective is None or ctx.surrogate is not None:
            raise DriverError("generation state: written by an earlier version; resubmit")
        state = {"kind": OptimizeDriver.kind, "objective": objective, "optimizer": state}
    return driver_from_state(state)
