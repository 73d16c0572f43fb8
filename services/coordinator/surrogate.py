"""Surrogate-assisted optimization as a service job: the coordinator's steps.

A job whose spec has ``optimizer.surrogate`` (:class:`services.spec.SurrogateSpec`) runs the
loop of :mod:`analysis.surrogate_optimization` through the same database rows, executors and
events as any job; every simulation is a batch of individuals on the workers, the meta-model
lives in the coordinator. Phases of a generation (``Generation.surrogate["phase"]``):

``doe`` (generation 0)
    A Sobol' design of ``doe_size`` points over the bounds (:func:`analysis.studies.sample`),
    simulated in full. It measures the error ranges (when not given: the method's
    normalisation over a Sobol' generation), then one model per OMC is fitted on it and
    ``folds``-fold cross-validated (:func:`analysis.metamodel.fit_metamodel`). The quality
    gate's accepted OMC, restricted to whole maneuvers whose runs can be skipped
    (:func:`analysis.surrogate_optimization.split_omc`), are the *surrogate OMC*; the others
    the *real OMC* (``context.surrogate``, with the gate's figures under ``quality``). The
    optimizer is not told the DoE; it asks generation 1.
``partial``
    Every row is simulated for the real OMC only (``scope='partial'``; skipped when there are
    none: phase ``modeled``). The model predicts the surrogate OMC; ``Err_meta`` of the mix is
    stored per row (``meta_error``, ``meta_omc``).
``check``
    The ``k = max(min_top_k, ⌈top_k_frac·n⌉)`` best by ``Err_meta`` are re-opened and simulated
    in full. Kendall's τ_b between their ``Err_meta`` and real ``Err``:

    * ``τ >= tau_min``: the optimizer is told the real errors of the ``k`` and
      ``Err_meta + s`` for the rest, ``s = max(0, max Err(k) − min Err_meta(rest))``, so every
      told error at or below the best real one is real (the fitness stop can only fire on a
      simulated design: the method's Table IX). The rest become ``MODELED`` (``error`` None);
    * otherwise ``fallback``: the rest are simulated in full and everything told is real.
``real``
    No surrogate OMC (the gate accepted none): an ordinary generation.

Only fully simulated rows have an ``error``, so the job's best individual -- and its
``result.tir`` -- is always a simulated design; the result's ``surrogate`` block reports the
error the meta-model claims for it beside that actual error, and the simulation counts.

The model is fitted on a background thread (:class:`ModelCache`); the coordinator steps its
other jobs meanwhile. Crash safety: the model is not stored. It is a deterministic function
of the DoE rows (fixed seed, single-threaded BLAS), so a restarted coordinator refits it from
the database (without the cross-validation, whose verdicts are stored) and predicts the same
values; every phase change is one transaction, as for the plain loop.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.stats import kendalltau
from sqlalchemy import func, select

from analysis.studies import sample
from analysis.surrogate_optimization import split_omc
from services.db.models import Generation, Individual, Job
from services.objective import objective_of, omc_matrix
from services.spec import GateSpec
from services.states import IndividualStatus, move
from sim.maneuvers.runner import maneuvers_for, resolve
from sim.omc import get_omc

if TYPE_CHECKING:
    from sqlalchemy.orm import Session

    from analysis.metamodel import TrainedMetaModel

#: Generation phases (module docstring).
DOE, PARTIAL, MODELED, CHECK, FALLBACK, REAL = (
    "doe", "partial", "modeled", "check", "fallback", "real",
)  # fmt: skip
#: Phase of a Jacobian simulated in full in a meta-model-assisted least-squares job, on which
#: the model's slope is measured (:mod:`services.coordinator.surrogate_lsq`).
JACOBIAN = "jacobian"
#: Phases after which the model is needed.
NEEDS_MODEL = (DOE, PARTIAL, MODELED, JACOBIAN)
#: Meta-models kept per coordinator process (job id -> model).
CACHE_SIZE = 4


def doe_designs(context: dict, seed: int) -> np.ndarray:
    """The DoE of generation 0: ``doe_size`` Sobol' points over the job's bounds (SI)."""

    size = int(context["surrogate"]["doe_size"])
    return sample("metamodel", context["lb"], context["ub"], size, seed)


def top_k(settings: dict, n: int) -> int:
    """Designs re-simulated per generation: ``max(min_top_k, ⌈top_k_frac·n⌉)``, at most n."""
    return min(n, max(int(settings["min_top_k"]), math.ceil(float(settings["top_k_frac"]) * n)))


def split(context: dict, objective_names: list[str], accepted: set[str]) -> tuple[list, list]:
    """(surrogate OMC, real OMC) of the objective for the gate's ``accepted`` OMC."""

    specs = resolve([(n, s) for n, s in context["maneuvers"]])
    groups = {n: get_omc(n).maneuver for n in objective_names}

    def runs(names) -> set[str]:
        if not names:
            return set()
        return {m.name for m in maneuvers_for(specs, {groups[n] for n in names})}

    return split_omc(objective_names, accepted, groups, runs)


def fit_model(context: dict, seed: int, X: np.ndarray, Y: np.ndarray,
              cross_validate: bool) -> TrainedMetaModel:  # fmt: skip
    """The job's meta-model on DoE rows ``X`` (CVs) and ``Y`` (OMC, NaN missing)."""
    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from analysis.metamodel import fit_metamodel

    sur = context["surrogate"]
    return fit_metamodel(
        X, Y, context["cv_names"], context["omc"], kind=sur["model"], lb=context["lb"],
        ub=context["ub"], k=int(sur["folds"]), seed=seed, cross_validate=cross_validate,
        gate=GateSpec.model_validate(sur.get("gate") or {}).quality_gate(),
    )  # fmt: skip


def gate_report(model: TrainedMetaModel) -> dict[str, Any]:
    """The cross-validated figures and the gate's verdict per OMC (the method's Table VIII)."""
    rep = model.report()
    return {k: rep[k] for k in ("kind", "n_doe", "folds", "gate", "gated", "quality")}


class FitError(Exception):
    """The meta-model could not be fitted: the job fails with this message."""


class ModelCache:
    """Fitted meta-models of surrogate jobs, refitted from the DoE rows when absent.

    Fits run on a background thread of the coordinator's process: while one runs (a GP with
    cross-validation takes tens of seconds on a large DoE), :meth:`ensure` answers None and
    the coordinator goes on stepping its other jobs.
    """

    def __init__(self) -> None:
        self._models: OrderedDict[str, TrainedMetaModel] = OrderedDict()
        self._fits: dict[str, Any] = {}  # job id -> Future of a running fit
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="metamodel-fit")

    def get(self, job_id: str) -> TrainedMetaModel | None:
        m = self._models.get(job_id)
        if m is not None:
            self._models.move_to_end(job_id)
        return m

    def put(self, job_id: str, model: TrainedMetaModel) -> None:
        self._models[job_id] = model
        while len(self._models) > CACHE_SIZE:
            self._models.popitem(last=False)

    def fitting(self, job_id: str) -> bool:
        """A fit for the job is running (its passes have nothing to do until it ends)."""
        running = self._fits.get(job_id)
        return running is not None and not running.done()

    def ensure(self, db, job_id: str) -> TrainedMetaModel | None:
        """The job's model if its current generation is complete and needs it (else None).

        Reads in a short transaction and fits outside it on the background thread: None until
        the fit is done. Raises :class:`FitError` if the fit failed.
        """
        running = self._fits.get(job_id)
        if running is not None:
            if not running.done():
                return None
            del self._fits[job_id]
            exc = running.exception()
            if exc is not None:
                raise FitError(f"optimizer.surrogate: the meta-model fit failed: {exc}")
            self.put(job_id, running.result())
        with db.transaction() as s:
            job = s.get(Job, job_id)
            ctx = job.context or {}
            if ctx.get("surrogate") is None or job.objective is None:
                return None
            gen = s.scalars(select(Generation).where(Generation.job_id == job_id)
                            .order_by(Generation.number.desc()).limit(1)).first()  # fmt: skip
            if gen is None or (gen.surrogate or {}).get("phase") not in NEEDS_MODEL:
                return None
            open_rows = s.scalar(select(func.count()).select_from(Individual).where(
                Individual.job_id == job_id, Individual.generation == gen.number,
                Individual.status.in_([IndividualStatus.PENDING, IndividualStatus.LEASED]),
            ))  # fmt: skip
            if open_rows:
                return None
            cached = self.get(job_id)
            if cached is not None:
                return cached
            rows = list(s.scalars(select(Individual).where(
                Individual.job_id == job_id, Individual.generation == 0
            ).order_by(Individual.index)))  # fmt: skip
            X = np.array([r.genome for r in rows], dtype=float)
            Y = omc_matrix([r.omc for r in rows], len(ctx["omc"]))
            fresh = ctx["surrogate"].get("surrogate_omc") is None  # the DoE just completed
            seed = job.seed
        self._fits[job_id] = self._pool.submit(fit_model, ctx, seed, X, Y, fresh)
        return None


def predict_rows(model: TrainedMetaModel, rows: list[Individual], omc: np.ndarray,
                 surrogate_omc: list[str], names: list[str]) -> np.ndarray:  # fmt: skip
    """``omc`` with the surrogate columns predicted for every row (simulated ones kept)."""
    out = omc.copy()
    if surrogate_omc:
        X = np.array([r.genome for r in rows], dtype=float)
        cols = [names.index(n) for n in surrogate_omc]
        out[:, cols] = model.predict(X, surrogate_omc)
    return out


def _plain(a: np.ndarray) -> list[float | None]:
    return [None if not math.isfinite(v) else float(v) for v in np.asarray(a, dtype=float)]


def rank_generation(job: Job, gen: Generation, rows: list[Individual], omc: np.ndarray,
                    model: TrainedMetaModel) -> None:  # fmt: skip
    """``partial``/``modeled`` complete: store Err_meta, re-open the best k for a full run."""
    sur = job.context["surrogate"]
    names = list(job.objective["names"])
    mixed = predict_rows(model, rows, omc, sur["surrogate_omc"], names)
    e_meta = objective_of(job.objective).error(mixed)
    for r, e, o in zip(rows, e_meta, mixed, strict=True):
        r.meta_error = float(e)
        r.meta_omc = _plain(o)
    k = top_k(sur, len(rows))
    top = [int(i) for i in np.argsort(e_meta, kind="stable")[:k]]
    for i in top:
        reopen(rows[i])
    gen.surrogate = {**gen.surrogate, "phase": CHECK, "top": top, "k": k}


def store_split(job: Job, model: TrainedMetaModel) -> None:
    """The DoE's model is fitted: store the OMC split and the gate's figures in the context."""
    names = list(job.objective["names"])
    accepted = {n for n in model.gated if n in names and n in model.models}
    sur_omc, real_omc = split(job.context, names, accepted)
    job.context = {**job.context, "surrogate": {
        **job.context["surrogate"], "surrogate_omc": sur_omc, "real_omc": real_omc,
        "quality": gate_report(model),
    }}  # fmt: skip


def close_check(gen: Generation, rows: list[Individual], omc: np.ndarray,
                settings: dict) -> tuple[np.ndarray, np.ndarray, float] | None:  # fmt: skip
    """``check`` complete: Kendall's τ_b between Err_meta and the real Err of the re-simulated
    best k decides. Passed: ``(told errors, told OMC, best real error)`` -- real for the k,
    ``Err_meta`` shifted behind the k's worst for the rest, which become MODELED. Failed (or
    undefined): None, the rest re-opened (phase ``fallback``)."""

    top = gen.surrogate["top"]
    in_top = set(top)
    rest = [i for i in range(len(rows)) if i not in in_top]
    e_top = np.array([rows[i].error for i in top], dtype=float)
    meta_top = [rows[i].meta_error for i in top]
    tau = float(kendalltau(meta_top, e_top).statistic) if len(top) >= 2 else math.nan
    if not (math.isfinite(tau) and tau >= float(settings["tau_min"])):
        for i in rest:
            reopen(rows[i])
        gen.surrogate = {**gen.surrogate, "phase": FALLBACK, "tau": tau, "full": len(rows)}
        return None
    told = np.array([r.meta_error for r in rows], dtype=float)
    told[top] = e_top
    if rest:
        told[rest] += max(0.0, float(e_top.max() - told[rest].min()))
    told_omc = np.array([[np.nan if v is None else v for v in (r.meta_omc or [])] for r in rows],
                        dtype=float)  # fmt: skip
    told_omc[top] = omc[top]
    modeled = 0
    for i in rest:
        if rows[i].status in (IndividualStatus.DONE, IndividualStatus.MODELED):
            move(rows[i], IndividualStatus.MODELED)  # INVALID/ABANDONED rows keep theirs
            modeled += 1
    gen.surrogate = {**gen.surrogate, "mode": "surrogate", "tau": tau, "full": len(top),
                     "modeled": modeled}  # fmt: skip
    return told, told_omc, float(e_top.min())


def reopen(r: Individual) -> None:
    """A row to be simulated in full (again): PENDING, scope None, attempts from 0.

    An ABANDONED row stays as it is (its job has failed: an exception or a lost batch is
    never a result, :mod:`services.results_store`)."""
    if r.status == IndividualStatus.ABANDONED:
        return
    move(r, IndividualStatus.PENDING)
    r.scope = None
    r.attempt = 0
    r.error = None
    r.lease_owner = r.lease_expires_at = None


def first_phase(context: dict) -> str:
    """Phase a new generation starts in, from the stored split."""
    sur = context["surrogate"]
    if not sur["surrogate_omc"]:
        return REAL
    return PARTIAL if sur["real_omc"] else MODELED


def history(s: Session, job_id: str) -> list[dict]:
    """The per-generation record (mode, k, τ, simulations) of a surrogate job."""
    gens = s.scalars(select(Generation).where(Generation.job_id == job_id)
                     .order_by(Generation.number)).all()  # fmt: skip
    return [{"generation": g.number, **{k: v for k, v in (g.surrogate or {}).items()
                                        if k != "top"}} for g in gens]  # fmt: skip


def summary(s: Session, job: Job, best: Individual | None,
            model: TrainedMetaModel | None) -> dict[str, Any]:  # fmt: skip
    """The result's ``surrogate`` block: split, gate, counts, history, the best's claim."""
    sur = job.context["surrogate"]
    hist = history(s, job.id)
    full = sum(int(h.get("full", 0)) for h in hist)
    partial = sum(int(h.get("partial", 0)) for h in hist)
    modeled = sum(int(h.get("modeled", 0)) for h in hist)
    claim = None
    if best is not None and model is not None and sur.get("surrogate_omc") is not None:
        names = list(job.objective["names"])
        have = [n for n in names if n in model.models]
        o = np.array([np.nan if v is None else v for v in best.omc or [None] * len(names)],
                     dtype=float)  # fmt: skip
        pred = o.copy()
        if have:
            pred[[names.index(n) for n in have]] = model.predict(
                np.array([best.genome], dtype=float), have)[0]  # fmt: skip
        claim = float(objective_of(job.objective).error(pred[None, :])[0])
    return {
        "settings": {k: sur[k] for k in ("model", "doe_size", "folds", "top_k_frac",
                                         "min_top_k", "tau_min", "gate")},
        "surrogate_omc": sur.get("surrogate_omc"),
        "real_omc": sur.get("real_omc"),
        "gate": sur.get("quality"),
        "real_evaluations": full,
        "partial_evaluations": partial,
        "modeled": modeled,
        "fallbacks": sum(1 for h in hist if h.get("mode") == FALLBACK),
        "actual_error": None if best is None else best.error,
        "metamodel_error": claim,
        "history": hist,
    }  # fmt: skip
