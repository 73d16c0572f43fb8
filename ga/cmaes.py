"""CMA-ES (pycma's ``CMAEvolutionStrategy``) behind the :class:`~ga.base.Optimizer` interface.

The strategy searches normalised coordinates u ∈ [0, 1]^d, ``x = lb + u (ub − lb)``, from the
box centre (or ``x0``) with step size ``sigma0`` (in u) and pycma's own bound handling
(``'bounds': [0, 1]``, ``BoundTransform``), so every asked design is inside the box. pycma's
normal deviates come from a private ``np.random.default_rng(seed)`` (option ``randn``, with
``seed=nan``), so numpy's global random state is neither used nor changed.

Stop criteria, checked after every tell in this order: fitness (best Err < ``target_error``),
the GA's derivative criterion (**off by default** for CMA-ES: its 5 % over 4 generations is
tuned to the GA and stopped a 4-CV CMA-ES job at generation 11 with Err 198 %, issue 23),
``max_generations`` (generation 0 included), ``max_wall_s`` (wall-clock seconds summed over
resumed sessions); then pycma's criteria on a degenerate search distribution (``tolx`` —
every step below ``tolx`` = 1e-6 of the box —, ``tolxstagnation``, ``tolfacupx``,
``tolupsigma``, ``tolconditioncov``; stop reason ``"cma:<criterion>"``); then the stagnation
rule ``"cma:tolfun"``: the best error improved by less than ``tolfun_rel`` (1e-3, relative)
over pycma's ``tolfunhist`` window of 10 + ⌈30 d/λ⌉ generations. pycma's absolute criteria
on f (``tolfun``, ``tolfunhist``, ``tolflatfitness``) and its budget criteria stay off: they
would, e.g., end the run after one generation in which every design missed a criterion (flat
f).

Exact resume by deterministic replay: the state keeps the seed, the settings and every told
error vector; :meth:`CMAESOptimizer.from_state` rebuilds the pycma object by replaying
ask/tell without evaluations (no pickle, so restoring a stored state cannot execute code) and
checks a running SHA-256 of all asked designs, so a pycma version that samples differently is
an error instead of a silently different run.
"""

from __future__ import annotations

import hashlib
import math
from typing import Self

import cma
import numpy as np
from pydantic import Field

from ga.base import (
    DesignSpace,
    Objective,
    OptimizationResult,
    Optimizer,
    SettingsError,
)
from ga.stopping import StopSettings


class CMAESSettings(StopSettings):
    """Validated CMA-ES settings; unknown names are an error."""

    derivative_tol: float = Field(
        0.0, ge=0, description="The GA's derivative criterion [%] (off: 0; CMA-ES has its own "
        "stagnation rule, tolfun_rel)",
    )  # fmt: skip
    popsize: int | None = Field(None, ge=2, description="λ; None: pycma's 4 + ⌊3 ln d⌋")
    sigma0: float = Field(0.25, gt=0, le=1, description="Initial step size in u ∈ [0, 1]^d")
    x0: list[float] | None = Field(None, description="Start design (x units); None: box centre")
    tolfun_rel: float = Field(
        1e-3, ge=0, lt=1,
        description="Stagnation: stop ('cma:tolfun') when the best error improved by less than "
        "this fraction over pycma's history window 10 + ⌈30 d/λ⌉ generations (0: off)",
    )  # fmt: skip
    tolx: float = Field(
        1e-6, gt=0, le=1,
        description="pycma's tolx: stop ('cma:tolx') when every coordinate's step is below "
        "this (in u, the share of the box)",
    )  # fmt: skip


class _Randn:
    """pycma's ``randn(lam, N)`` from a private generator (numpy's global state untouched)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng

    def __call__(self, *shape: int) -> np.ndarray:
        return self._rng.standard_normal(shape)


def _cma_options(popsize: int, seed: int, tolx: float) -> dict:
    """pycma options: box [0, 1]^d, private randomness, quiet, only degeneracy stops."""
    return {
        "tolx": tolx,
        "bounds": [0, 1],
        "popsize": popsize,
        "randn": _Randn(np.random.default_rng(seed)),
        "seed": np.nan,  # "do nothing": never reseed numpy's global generator
        "verbose": -9,
        "verb_log": 0,  # no outcmaes/ files
        "verb_disp": 0,
        "signals_filename": "",  # never read cma_signals.in from the working directory
        "maxiter": np.inf,  # progress and budget criteria are ours
        "maxfevals": np.inf,
        "timeout": np.inf,
        "ftarget": -np.inf,
        "tolfun": 0,  # flat f (e.g. a generation of failed simulations) must not end the run
        "tolfunhist": 0,
        "tolstagnation": np.inf,
        "tolflatfitness": np.inf,
    }


def _chain(digest: str, u: np.ndarray) -> str:
    """Running SHA-256 over the asked designs (checks the replay)."""
    h = hashlib.sha256(digest.encode())
    h.update(np.ascontiguousarray(u, dtype="<f8").tobytes())
    return h.hexdigest()


class CMAESOptimizer(Optimizer):
    """CMA-ES over a :class:`DesignSpace`, minimising the :class:`Objective` error.

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        The error of told OMC (optional if the caller tells errors itself).
    settings:
        :class:`CMAESSettings` or a mapping of its fields (validated; errors name the field).
    seed:
        Integer >= 0; seeds the private generator of pycma's normal deviates.
    """

    strategy = "cmaes"
    summary = "CMA-ES (pycma) in u from the box centre or `x0`"
    use_when = "a population search that copes with unreachable targets"
    stop_rules = (
        "the derivative criterion is off: the GA's rule stopped a 4-CV CMA-ES job at "
        "generation 11 with Err 198 % while its curves already lay on the target's (issue "
        "23). `cma:tolfun` — the best Err improved by less than `tolfun_rel` (1e-3, relative) "
        "over pycma's history window 10 + ⌈30 d/λ⌉ generations; `cma:tolx` — every step "
        "below `tolx` (1e-6 of the box); pycma's other degeneracy criteria "
        "(`cma:tolxstagnation`, `cma:tolfacupx`, `cma:tolupsigma`, `cma:tolconditioncov`)"
    )
    title = "CMA-ES (Hansen)"
    surrogate_assist = "ranking"
    settings_type = CMAESSettings

    @classmethod
    def largest_generation(cls, settings: CMAESSettings, dim: int) -> int:
        """λ: ``popsize``, or pycma's default 4 + ⌊3 ln d⌋."""
        return settings.popsize or 4 + int(3 * math.log(dim))

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: CMAESSettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        s, d = self.settings, space.dim
        width = space.ub - space.lb
        if s.x0 is None:
            u0 = np.full(d, 0.5)
        else:
            x0 = np.asarray(s.x0, dtype=float)
            if x0.shape != (d,):
                raise SettingsError(f"settings.x0: {d} values needed, got {x0.size}")
            if np.any(x0 < space.lb) or np.any(x0 > space.ub):
                raise SettingsError("settings.x0: must lie within [lb, ub]")
            u0 = (x0 - space.lb) / width
        self.settings = s.model_copy(update={"popsize": self.largest_generation(s, d)})
        self._es = cma.CMAEvolutionStrategy(
            u0, s.sigma0, _cma_options(self.settings.popsize, self.seed, s.tolx)
        )
        self._told: list[list[float]] = []  # every told error vector (the replay log)
        self._pending: list[np.ndarray] | None = None  # pycma's asked solutions, not yet told
        self._digest = ""

    # ------------------------------------------------------------------ ask / tell
    def _sample(self) -> None:
        self._pending = self._es.ask()
        self._digest = _chain(self._digest, np.array(self._pending))

    def _update(self, err: np.ndarray) -> dict:
        """pycma's tell and termination check (the one step the replay repeats)."""
        self._es.tell(self._pending, err)
        self._pending = None
        return self._es.stop()

    def ask(self) -> np.ndarray:
        """The next generation's designs (λ, d) inside [lb, ub]; repeated asks give the same."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self._pending is None:
            self._sample()
        return self.space.from_unit(np.array(self._pending))

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask` (errors (λ,) and/or OMC (λ, k))."""
        if self._pending is None:
            raise RuntimeError("tell: nothing was asked")
        n = len(self._pending)
        err, self.objective, told_omc = self._told_results(self.objective, fitness, omc, n)
        self._keep_best(self.space.from_unit(np.array(self._pending)), err, told_omc)
        cma_stop = self._update(err)
        self._told.append(err.tolist())
        self.stop_reason = (
            self._record(n, np.median(err))
            or (f"cma:{','.join(cma_stop)}" if cma_stop else None)
            or self._stagnation()
        )

    def _stagnation(self) -> str | None:
        """``"cma:tolfun"`` when the best error improved by less than ``tolfun_rel`` (relative)
        over the history window (:attr:`history_window`)."""
        tol = self.settings.tolfun_rel
        w = self.history_window
        if tol <= 0 or len(self.history) <= w:
            return None
        before = self.history[-1 - w].best_error
        return "cma:tolfun" if before - self.best_error < tol * before else None

    # ------------------------------------------------------------------ results
    def result(self) -> OptimizationResult:
        return self._best_result(self.best_x, self.best_error, self.best_omc)

    @property
    def history_window(self) -> int:
        """Generations of the stagnation rule: pycma's ``tolfunhist`` window 10 + ⌈30 d/λ⌉."""
        return 10 + math.ceil(30 * self.space.dim / self.settings.popsize)

    @property
    def sigma(self) -> float:
        """Current overall step size (in u)."""
        return float(self._es.sigma)

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        return {
            **self._setup_state(),
            "cma_version": cma.__version__,
            "told": [list(f) for f in self._told],
            "pending": self._pending is not None,
            "ask_digest": self._digest,
            **self._progress_state(),
        }

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state` (e.g. ``json.loads(opt.to_json())``) by replaying pycma.

        Raises
        ------
        ValueError
            If the replay does not reproduce the asked designs (e.g. another pycma version).
        """
        opt = cls._restored(state, CMAESSettings)
        for err in state["told"]:
            opt._sample()
            opt._update(np.array(err, dtype=float))
        if state["pending"]:
            opt._sample()
        if opt._digest != state["ask_digest"]:
            raise ValueError(
                f"from_state: replaying with cma {cma.__version__} does not reproduce the asked "
                f"designs of the stored run (cma {state['cma_version']})"
            )
        opt._told = [list(map(float, f)) for f in state["told"]]
        return opt
