"""The batch evaluation every executor runs: genomes of one generation → OMC, via ``sim.evaluate``.

A :class:`BatchRequest` carries ids only plus, for executors that do not read the database
(the local process pool), the genomes and the job's frozen evaluation context
(``Job.context``, see :func:`services.spec.resolve_spec`). :func:`evaluate_batch` calls
``sim.evaluate`` **once** for the whole batch (arrays over individuals) and returns one
:class:`BatchResult`; whoever stores it does so first-writer-wins.

The simulation inputs built from a context are cached per process (keyed by job id), so a
worker that serves many batches of one job parses the tire and validates the maneuvers once.
"""

from __future__ import annotations

import math
import os
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from services.context import JobContext
from services.states import IndividualStatus
from sim.evaluation import STATUS_OK, evaluate
from sim.maneuvers.runner import maneuvers_for
from sim.omc import get_omc

#: Simulation inputs per job id, most recently used last.
_CACHE: OrderedDict[str, Any] = OrderedDict()
_CACHE_SIZE = 8


@dataclass(frozen=True)
class BatchRequest:
    """One batch: individuals ``ids`` of ``generation`` of ``job_id`` (and their genomes).

    ``scope`` is what the rows need: None every OMC of the job, else the criteria the job's
    driver named for it (``context["scopes"]``, :mod:`services.rows`: only the maneuvers they
    need and the ramp steers calibrating those run); a batch has one scope.
    """

    job_id: str
    generation: int
    ids: list[int]
    genomes: list[list[float]] = field(default_factory=list)
    context: dict | None = None
    scope: str | None = None


@dataclass
class BatchResult:
    """Results of a batch, aligned with ``ids``; ``omc`` rows in the job's OMC order (SI)."""

    job_id: str
    generation: int
    ids: list[int]
    omc: list[list[float | None]]
    statuses: list[str]
    reasons: list[str | None]
    eval_s: float
    worker: str = ""
    error: str | None = None  #: the whole batch raised: :func:`describe_exception`'s text
    scope: str | None = None  #: the request's; stored only on rows that still need it


@dataclass(frozen=True)
class SimulationInputs:
    """What ``sim.evaluate`` needs for a job, built once per process."""

    base: Any  # MFParameterBatch
    vehicle: Any  # VehicleParameters
    maneuvers: list
    omc: list[str]
    cv_names: list[str]


def simulation_inputs(job_id: str, context: JobContext | dict) -> SimulationInputs:
    """Cached :class:`SimulationInputs` of a job's context."""
    hit = _CACHE.get(job_id)
    if hit is not None:
        _CACHE.move_to_end(job_id)
        return hit
    ctx = JobContext.of(context)
    inputs = SimulationInputs(base=ctx.base_tire.batch(), vehicle=ctx.vehicle_model(),
                              maneuvers=ctx.maneuver_specs(), omc=list(ctx.omc),
                              cv_names=list(ctx.cv_names))  # fmt: skip
    _CACHE[job_id] = inputs
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return inputs


def _rows(values: np.ndarray) -> list[list[float | None]]:
    return [[None if not math.isfinite(v) else float(v) for v in row] for row in values]


def scope_omc(context: JobContext | dict, scope: str | None) -> list[str]:
    """The OMC an evaluation of ``scope`` simulates: every OMC of the job (None), else the
    criteria the job's driver named for the scope (:attr:`JobContext.scopes`)."""
    ctx = JobContext.of(context)
    if scope is None:
        return list(ctx.omc)
    if scope not in ctx.scopes:
        known = ", ".join(ctx.scopes) or "none"
        raise ValueError(f"scope: '{scope}' is not one of the job's ({known})")
    return list(ctx.scopes[scope])


def _evaluate_scope(
    inp: SimulationInputs, x: np.ndarray, names: list[str]
) -> tuple[np.ndarray, list, np.ndarray]:
    """``(status, reasons, omc)`` of ``sim.evaluate`` for the OMC ``names`` only, scattered
    into the job's OMC columns (NaN elsewhere)."""

    if names == inp.omc:
        ev = evaluate(x, inp.base, inp.vehicle, inp.maneuvers, inp.omc, cv_names=inp.cv_names)
        return ev.status, ev.reasons, ev.omc
    specs = maneuvers_for(inp.maneuvers, {get_omc(n).maneuver for n in names})
    ev = evaluate(x, inp.base, inp.vehicle, specs, names, cv_names=inp.cv_names)
    omc = np.full((x.shape[0], len(inp.omc)), np.nan)
    omc[:, [inp.omc.index(n) for n in names]] = ev.omc
    return ev.status, ev.reasons, omc


#: The project's root (paths in error messages are shown relative to it).
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _short_path(filename: str) -> str:
    if "site-packages" + os.sep in filename:
        return filename.split("site-packages" + os.sep, 1)[1]
    if filename.startswith(_ROOT + os.sep):
        return os.path.relpath(filename, _ROOT)
    return filename


def describe_exception(exc: BaseException, limit: int = 1000) -> str:
    """``Type: message (at file:line in function)``: the exception and where it happened.

    "Where" is the innermost frame of this project's code, and the innermost frame of all
    when that is in a library (``…; raised in pydantic/main.py:…``). Multi-line messages
    (pydantic's) are joined with "; " without their documentation links; the text is cut at
    ``limit`` characters. This is what a failed job's ``error_message`` shows.
    """
    lines = [ln.strip() for ln in str(exc).splitlines()]
    message = "; ".join(ln for ln in lines if ln and not ln.startswith("For further information"))
    frames = traceback.extract_tb(exc.__traceback__)
    own = [f for f in frames if _short_path(f.filename) != f.filename
           and "site-packages" not in f.filename]  # fmt: skip
    parts = []
    if own:
        parts.append(f"at {_short_path(own[-1].filename)}:{own[-1].lineno} in {own[-1].name}")
    if frames and (not own or frames[-1] is not own[-1]):
        f = frames[-1]
        parts.append(f"raised in {_short_path(f.filename)}:{f.lineno} in {f.name}")
    where = f" ({'; '.join(parts)})" if parts else ""
    text = f"{type(exc).__name__}: {message}" if message else type(exc).__name__
    if len(text) + len(where) > limit:
        text = text[: max(0, limit - len(where) - 1)] + "…"
    return text + where


def evaluate_batch(request: BatchRequest) -> BatchResult:
    """Simulate the batch's genomes through the job's maneuvers in one ``sim.evaluate`` call.

    Individuals whose CVs are not realisable or whose simulation diverged or missed a
    criterion come back ``INVALID`` with the reason (their missing OMC are ``None``). An
    exception anywhere (a bug, an import error, memory) is no such result: the batch comes
    back with ``error`` set and no rows.
    """

    t0 = time.perf_counter()
    worker = f"{os.uname().nodename}:{os.getpid()}"
    try:
        if request.context is None:
            raise ValueError("evaluate_batch: the request carries no context")
        inp = simulation_inputs(request.job_id, request.context)
        names = scope_omc(request.context, request.scope)
        x = np.asarray(request.genomes, dtype=float).reshape(len(request.ids), -1)
        status, reasons, omc = _evaluate_scope(inp, x, names)
    except Exception as exc:  # never a result: retried, then the job FAILED with this text
        return BatchResult(
            request.job_id, request.generation, list(request.ids), [], [], [],
            time.perf_counter() - t0, worker, describe_exception(exc), request.scope,
        )  # fmt: skip
    ok = status == STATUS_OK
    return BatchResult(
        job_id=request.job_id,
        generation=request.generation,
        ids=list(request.ids),
        omc=_rows(omc),
        statuses=[IndividualStatus.DONE if o else IndividualStatus.INVALID for o in ok],
        reasons=[None if o else (r or "invalid") for o, r in zip(ok, reasons, strict=True)],
        eval_s=time.perf_counter() - t0,
        worker=worker,
        scope=request.scope,
    )


def simulate_tire_omc(context: JobContext | dict) -> tuple[list, list[str]]:
    """OMC of the context's target tire (``targets_from_tire``) and the missing reasons."""
    ctx = JobContext.of(context)
    ev = evaluate(ctx.target_tire.batch(), None, ctx.vehicle_model(), ctx.maneuver_specs(),
                  ctx.omc)  # fmt: skip
    missing = [
        f"{n}: {ev.missing[0, j]}" for j, n in enumerate(ev.names) if not np.isfinite(ev.omc[0, j])
    ]
    return _rows(ev.omc)[0], missing
