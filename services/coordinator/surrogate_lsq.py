"""Meta-model-assisted least squares as a service job: the coordinator's steps for a job with
``optimizer.surrogate`` and strategy ``lsq`` (the library twin, with the reasoning, is
:mod:`analysis.surrogate_least_squares`).

The DoE (phase ``doe``) and the OMC split are those of :mod:`services.coordinator.surrogate`.
Then the DoE is the optimizer's generation 0 (its best design the first centre), and each
generation is one of:

``partial`` / ``modeled`` (a Jacobian with model rows)
    The real OMC are simulated at the ``d`` finite-difference designs (``scope='partial'``;
    none: ``modeled``); the surrogate OMC are told ``o_c + m(x_j) − m(x_c)``. The rows become
    MODELED (no error: only simulated designs can be the best), ``mode`` ``jacobian-model``.
``jacobian`` (a Jacobian simulated in full)
    After a model-assisted step fell short (``mode`` ``fallback`` on that step), or while the
    model's slope disagrees. It measures the model: the next Jacobian uses the model again
    only when :func:`analysis.surrogate_least_squares.slope_disagreement` is at most
    :data:`~analysis.surrogate_least_squares.MAX_DISAGREEMENT`.
``real``
    The Levenberg–Marquardt steps (always simulated in full), and every Jacobian when the gate
    left no surrogate OMC.

The chain of decisions is carried by the generations themselves: each new generation's
``surrogate`` dict records ``trusted`` (the model may supply the next Jacobian) and
``model_rows`` (this step's Jacobian had model rows), read back when it is told.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from analysis.surrogate_least_squares import (
    MAX_DISAGREEMENT,
    MIN_GAIN,
    modelled_omc,
    slope_disagreement,
    step_gain,
)
from ga.factory import surrogate_assist
from services.coordinator.surrogate import FALLBACK, JACOBIAN, MODELED, PARTIAL, REAL, _plain
from services.objective import objective_of
from services.states import IndividualStatus, move

if TYPE_CHECKING:
    from analysis.metamodel import TrainedMetaModel
    from services.db.models import Generation, Individual, Job


def assisted(job: Job) -> bool:
    """A surrogate job whose strategy takes the meta-model's Jacobian rows (``lsq``)."""
    return (job.context or {}).get("surrogate") is not None and (
        surrogate_assist(job.spec["optimizer"]["strategy"]) == "jacobian"
    )


def next_generation(context: dict, opt, trusted: bool, model_rows: bool = False) -> dict:
    """The ``surrogate`` dict of the generation ``opt`` asks next (phase and the chain)."""
    sur = context["surrogate"]
    phase = REAL
    if opt.phase == "jacobian" and sur["surrogate_omc"]:
        phase = (PARTIAL if sur["real_omc"] else MODELED) if trusted else JACOBIAN
    return {"phase": phase, "trusted": bool(trusted), "model_rows": bool(model_rows)}


def start(opt, rows: list[Individual], omc: np.ndarray) -> None:
    """The DoE's simulated rows are the optimizer's generation 0."""
    opt.use_initial_designs(np.array([r.genome for r in rows], dtype=float))
    opt.ask()
    opt.tell(omc=omc)


def modeled_jacobian(job: Job, gen: Generation, rows: list[Individual], omc: np.ndarray,
                     model: TrainedMetaModel, opt) -> np.ndarray:  # fmt: skip
    """A Jacobian generation's told OMC: the simulated real OMC, ``o_c + m(x) − m(x_c)`` for
    the surrogate OMC; the rows become MODELED with their mixed OMC and ``Err_meta``."""

    sur = job.context["surrogate"]["surrogate_omc"]
    names = list(job.objective["names"])
    X = np.array([r.genome for r in rows], dtype=float)
    told = omc.copy()
    told[:, [names.index(n) for n in sur]] = modelled_omc(model, opt, X, names, sur)
    e_meta = objective_of(job.objective).error(told)
    modeled = 0
    for r, e, o in zip(rows, e_meta, told, strict=True):
        r.meta_error, r.meta_omc = float(e), _plain(o)
        if r.status == IndividualStatus.DONE:  # INVALID/ABANDONED rows keep theirs
            move(r, IndividualStatus.MODELED)
            modeled += 1
    gen.surrogate = {**gen.surrogate, "mode": "jacobian-model", "modeled": modeled}
    return told


@dataclass
class Assist:
    """What a told generation of an assisted lsq job decides for the next one."""

    gen: Generation
    merit: float  #: the centre's merit before a step (NaN otherwise)
    centre: tuple[np.ndarray, np.ndarray] | None  #: before a simulated Jacobian

    @classmethod
    def before(cls, gen: Generation, opt) -> Assist:
        """Read before ``opt.tell``."""
        merit = opt.centre_merit() if opt.phase == "step" else math.nan
        centre = opt.centre() if opt.phase == "jacobian" and opt.o_c is not None else None
        return cls(gen, merit, centre)

    def after(self, job: Job, opt, rows: list[Individual], omc: np.ndarray,
              model: TrainedMetaModel | None) -> dict[str, Any]:  # fmt: skip
        """After ``opt.tell``: the next generation's ``surrogate`` dict (may refresh the
        optimizer's Jacobian after a failed model-assisted step)."""

        mine = self.gen.surrogate or {}
        trusted = bool(mine.get("trusted", True))
        phase = mine.get("phase")
        if phase == JACOBIAN and model is not None and self.centre is not None:
            sur = job.context["surrogate"]["surrogate_omc"]
            X = np.array([r.genome for r in rows], dtype=float)
            d = slope_disagreement(model, objective_of(job.objective), X, omc, *self.centre, sur)
            trusted = bool(d <= MAX_DISAGREEMENT)
            self.gen.surrogate = {**mine, "disagreement": d if math.isfinite(d) else None}
            return next_generation(job.context, opt, trusted)
        if phase in (PARTIAL, MODELED):  # the step it feeds had model rows
            return next_generation(job.context, opt, trusted, model_rows=True)
        if mine.get("model_rows") and math.isfinite(self.merit):  # a step from model rows
            gain = step_gain(opt, self.merit)
            if gain < MIN_GAIN:
                self.gen.surrogate = {**mine, "mode": FALLBACK, "gain": gain}
                if opt.step_failed:
                    opt.refresh_jacobian()
                return next_generation(job.context, opt, trusted=False)
        return next_generation(job.context, opt, trusted)
