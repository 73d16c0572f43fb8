"""The product's default optimizer: a global phase handing over to multi-start least squares
(strategies ``"auto"`` and ``"ga+lsq"``), behind the :class:`~ga.base.Optimizer` interface.

Phases, each a run of generations (one batch of simulations each)::

    start   (auto only)  a scrambled Sobol' sample of ``init_samples`` designs in the box;
                         it sets the objective's ranges (the method's first generation)
    global  auto: CMA-ES (:mod:`ga.cmaes`) from the best start design, step ``sigma0``;
            ga+lsq: the method's GA (:mod:`ga.genetic`, Table VII: its own Sobol' start of
            120 is generation 0, its own stop criteria hand over)
    local   bounded Levenberg–Marquardt (:mod:`ga.least_squares`) from the ``starts`` (5)
            best *distinct* designs seen so far (max-norm distance in u >= ``distinct``), one
            after the other when a start converges (its merit falling by less than 1 % over
            4 accepted steps, ``lsq_settings.ftol``), or stalls above ``target_error``; the
            best over all starts is the result

**Hand-over** from the global phase to the local one (whichever comes first):
``global_generations`` global generations have been told (0: straight from the start sample
to least squares); the best error improved by less than the fraction ``handover_tol`` over
the last ``handover_window`` global generations; the global optimizer's own stop criterion
fired (the GA's derivative criterion, a degenerate CMA-ES distribution). The defaults are
measured (ADR 0019), not guessed.

**Stop criteria** (after every tell, in this order): fitness (best Err < ``target_error``),
derivative (off by default: a Jacobian generation does not lower the best error),
``max_generations`` (all phases, generation 0 included), ``max_wall_s``; and the end of the
last least-squares start (``"lsq:stalled"``, ``"lsq:xtol"``, ``"lsq:gtol"``).

Every told generation's record names its phase (:attr:`GenerationRecord.phase`) and, in the
local phase, the start it belongs to (:attr:`GenerationRecord.start`, 0 = the best design).
The state nests the inner optimizers' exact states (CMA-ES by deterministic replay, the GA and
least squares as plain data), so :meth:`AutoOptimizer.from_state` continues bit-identically in
either phase.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal, Self

import numpy as np
from pydantic import Field, model_validator

from ga.base import (
    DesignSpace,
    Objective,
    OptimizationResult,
    Optimizer,
    SettingsError,
)
from ga.cmaes import CMAESSettings
from ga.factory import largest_generation, make_optimizer, optimizer_from_json, validated_settings
from ga.least_squares import LeastSquaresOptimizer, LSQSettings, sobol_start
from ga.settings import GASettings
from ga.stopping import StopSettings, json_floats, unjson_floats

Phase = Literal["start", "global", "local"]
#: Designs kept (best first) for choosing the least-squares starts.
ARCHIVE_SIZE = 64


class AutoSettings(StopSettings):
    """Settings of ``auto`` (CMA-ES global phase); unknown names are an error."""

    max_generations: int = Field(200, ge=1, description="Time criterion: generations of all "
                                 "phases (incl. 0)")  # fmt: skip
    derivative_tol: float = Field(0.0, ge=0, description="Derivative criterion (off: 0) [%]")
    init_samples: int = Field(24, ge=2, le=10_000, description="Sobol' designs of the start")
    global_generations: int = Field(
        0, ge=0, le=10_000,
        description="Most generations of the global phase after the start (0: least squares "
        "straight from the start sample)",
    )  # fmt: skip
    handover_tol: float = Field(
        0.05, ge=0, le=1,
        description="Hand over when the best error improved by less than this fraction over "
        "handover_window global generations",
    )  # fmt: skip
    handover_window: int = Field(2, ge=1, description="Window of the hand-over rule [gen.]")
    starts: int = Field(5, ge=1, le=100, description="Least-squares starts: the best distinct "
                        "designs of the earlier phases")  # fmt: skip
    distinct: float = Field(
        0.05, ge=0, le=1,
        description="Two starts differ by at least this in one variable (in u = share of the "
        "box)",
    )  # fmt: skip
    global_settings: dict[str, Any] = Field(
        default_factory=dict, description="Settings of the global phase's optimizer"
    )
    lsq_settings: dict[str, Any] = Field(
        default_factory=lambda: {"fd_step": 3e-3, "ftol": 0.01},
        description="Settings of the least-squares phase (fd_step, jacobian, lambda0, "
        "candidates, norm, xtol, ftol, ftol_window, gtol)",
    )

    @model_validator(mode="after")
    def _inner_settings(self) -> Self:
        inner = GASettings if self.global_strategy == "ga" else CMAESSettings
        for label, cls, data, own in (
            ("global_settings", inner, self.global_settings, _GLOBAL_OWN),
            ("lsq_settings", LSQSettings, self.lsq_settings, _LSQ_OWN),
        ):
            taken = sorted(set(data) & own)
            if taken:
                raise ValueError(f"{label}.{taken[0]}: set by the composite, not here")
            try:
                cls.validated(data)
            except SettingsError as exc:
                raise ValueError(str(exc).replace("settings.", f"{label}.", 1)) from None
        return self

    #: The optimizer of the global phase.
    global_strategy: ClassVar[str] = "cmaes"


class GALSQSettings(AutoSettings):
    """Settings of ``ga+lsq``: the method's GA as the global phase (its own generation 0)."""

    global_generations: int = Field(
        100, ge=1, le=10_000,
        description="Most generations of the GA (incl. its generation 0); its own stop "
        "criteria (the method's) hand over earlier",
    )  # fmt: skip
    handover_tol: float = Field(0.0, ge=0, le=1, description="Hand over when the best error "
                                "improved by less than this fraction over handover_window "
                                "generations (0: the GA's own criteria only)")  # fmt: skip
    max_generations: int = Field(300, ge=1, description="Time criterion: generations of all "
                                 "phases (incl. 0)")  # fmt: skip

    global_strategy: ClassVar[str] = "ga"


#: Inner settings the composite sets itself (a user value would be ignored: refused).
_GLOBAL_OWN = frozenset({"max_generations", "target_error", "max_wall_s", "x0"})
_LSQ_OWN = frozenset({"max_generations", "target_error", "max_wall_s", "restarts",
                      "init_samples", "derivative_tol"})  # fmt: skip


def distinct_designs(u: np.ndarray, k: int, radius: float) -> np.ndarray:
    """Indices of up to ``k`` rows of ``u`` (best first) whose pairwise max-norm distance is
    at least ``radius``: greedy, in the given order."""
    chosen: list[int] = []
    for i in range(u.shape[0]):
        if all(np.max(np.abs(u[i] - u[j])) >= radius for j in chosen):
            chosen.append(i)
            if len(chosen) == k:
                break
    return np.array(chosen, dtype=int)


class AutoOptimizer(Optimizer):
    """Global phase, hand-over, multi-start least squares (module docstring).

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        Targets and weights (ranges measured on generation 0 if ``None``). Needed by the
        first :meth:`tell`, which needs the OMC too: the local phase works on residuals.
    settings:
        :class:`AutoSettings` (or :class:`GALSQSettings`) or a mapping of its fields.
    seed:
        Integer >= 0; seeds the start sample and the global optimizer.
    """

    strategy = "auto"
    summary = (
        "Sobol' start → (CMA-ES generations, `global_generations`, default 0) → "
        "bounded least squares from the `starts` best *distinct* designs (ADR 0019)"
    )
    use_when = (
        "the product's default: the fewest simulations to Err < 1 % where the targets are reachable"
    )
    stop_rules = (
        "the global phase hands over (below); the local phase ends with its last "
        "start's `lsq:*` reason"
    )
    title = (
        "The default: Sobol' start, optional CMA-ES generations, then least squares "
        "from the best distinct designs (ADR 0019)"
    )
    needs_objective = True
    settings_type = AutoSettings

    @classmethod
    def largest_generation(cls, settings: AutoSettings, dim: int) -> int:
        inner = settings.global_strategy
        g = largest_generation(inner, validated_settings(inner, settings.global_settings), dim)
        lsq = validated_settings("lsq", settings.lsq_settings)
        return max(settings.init_samples if inner == "cmaes" else 0, g,
                   largest_generation("lsq", lsq, dim))  # fmt: skip

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: AutoSettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        self.phase: Phase = "start" if self.settings.global_strategy == "cmaes" else "global"
        self.inner: Optimizer | None = None  #: the global or the local optimizer
        self.handover: dict | None = None  #: generation, reason and starts of the hand-over
        self.archive_u = np.zeros((0, space.dim))  #: best finite designs so far (u), best first
        self.archive_o: np.ndarray | None = None  #: their OMC
        self.archive_e = np.zeros(0)  #: their errors
        self._pending: np.ndarray | None = None  #: asked designs (SI), not yet told
        if self.phase == "global":
            self.inner = self._global_optimizer(None)

    # ------------------------------------------------------------------ phases
    def _global_optimizer(self, x0: np.ndarray | None) -> Optimizer:
        s = self.settings
        own: dict = {"max_generations": s.global_generations, "target_error": s.target_error}
        if x0 is not None:
            own["x0"] = [float(v) for v in x0]
        return make_optimizer(s.global_strategy, self.space, None,
                              {**s.global_settings, **own}, self.seed)  # fmt: skip

    def _local_optimizer(self, reason: str) -> None:
        """Hand over: least squares from the best distinct designs (module docstring)."""

        s = self.settings
        if self.archive_u.shape[0]:
            idx = distinct_designs(self.archive_u, s.starts, s.distinct)
            x, omc = self.space.from_unit(self.archive_u[idx]), self.archive_o[idx]
        else:  # no design had every criterion: start at the best one anyway
            idx = np.zeros(1, dtype=int)
            x, omc = self.best_x[None, :], self.best_omc[None, :]
        lsq = LeastSquaresOptimizer(self.space, self.objective, {
            **s.lsq_settings, "restarts": max(len(idx) - 1, 0), "max_generations": 10**9,
            "target_error": s.target_error, "derivative_tol": 0.0,
        }, self.seed)  # fmt: skip
        lsq.start_from(x, omc)
        self.inner, self.phase = lsq, "local"
        self.handover = {"generation": self.generation + 1, "reason": reason,  # its first
                         "starts": [[float(v) for v in row] for row in x]}  # fmt: skip

    def _hand_over_reason(self) -> str | None:
        """Why the global phase ends after its last told generation, or None."""
        s = self.settings
        # best error after each global generation, the one just told included
        b = [h.best_error for h in self.history if h.phase == "global"] + [self.best_error]
        if self.inner.done:
            return f"global:{self.inner.stop_reason}"
        if len(b) >= s.global_generations:
            return "global_generations"
        w = s.handover_window
        if s.handover_tol > 0 and len(b) > w and b[-1 - w] - b[-1] < s.handover_tol * b[-1 - w]:
            return "handover_tol"
        return None

    def _remember(self, x: np.ndarray, omc: np.ndarray, err: np.ndarray) -> None:
        """Keep the :data:`ARCHIVE_SIZE` best designs with every criterion present."""
        ok = np.all(np.isfinite(omc), axis=1)
        if not np.any(ok):
            return
        u = np.vstack([self.archive_u, self.space.to_unit(x[ok])])
        o = omc[ok] if self.archive_o is None else np.vstack([self.archive_o, omc[ok]])
        e = np.concatenate([self.archive_e, err[ok]])
        order = np.argsort(e, kind="stable")[:ARCHIVE_SIZE]
        self.archive_u, self.archive_o, self.archive_e = u[order], o[order], e[order]

    # ------------------------------------------------------------------ ask / tell
    def ask(self) -> np.ndarray:
        """The next generation's designs inside [lb, ub]; repeated asks give the same."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self._pending is None:
            if self.phase == "start":
                u = sobol_start(self.space.dim, self.settings.init_samples, self.seed)
                self._pending = self.space.from_unit(u)
            else:
                self._pending = self.inner.ask()
        return self._pending.copy()

    def asking(self) -> tuple[str | None, int | None]:
        """The phase (and, local, the least-squares start) of the next asked generation."""
        return self.phase, (self.inner.next_start - 1 if self.phase == "local" else None)

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask`: the OMC (n, k) are required, errors optional."""
        if self._pending is None:
            raise RuntimeError("tell: nothing was asked")
        if omc is None or self.objective is None:
            raise ValueError("tell: the auto strategy needs the objective and the OMC (its "
                             "local phase works on the residuals)")  # fmt: skip
        x, n = self._pending, self._pending.shape[0]
        err, self.objective, told = self._told_results(self.objective, fitness, omc, n)
        self._keep_best(x, err, told)
        self._remember(x, told, err)
        phase, start = self.asking()
        if phase == "start":
            if self.settings.global_generations == 0:
                self._local_optimizer("global_generations")
            else:
                self.phase, self.inner = "global", self._global_optimizer(self.best_x)
        elif phase == "global":
            self.inner.tell(fitness=err, omc=told)
            reason = self._hand_over_reason()
            if reason is not None:
                self._local_optimizer(reason)
        else:
            self.inner.tell(fitness=err, omc=told)
        self._pending = None
        self.stop_reason = self._record(n, np.median(err), phase=phase, start=start)
        if self.stop_reason is None and self.phase == "local" and self.inner.done:
            self.stop_reason = self.inner.stop_reason

    def use_initial_designs(self, x: np.ndarray) -> None:
        """The start sample is ``x`` (n, d; SI, inside the box) instead of the Sobol' one
        (``auto`` only: designs already simulated elsewhere, or a chosen start)."""
        if self.phase != "start" or self.history:
            raise RuntimeError("use_initial_designs: only before the start sample is told")
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.shape[1] != self.space.dim or x.shape[0] == 0:
            raise ValueError(f"x: expected (n >= 1, {self.space.dim}) designs, got {x.shape}")
        self._pending = np.clip(x, self.space.lb, self.space.ub)

    # ------------------------------------------------------------------ results
    def result(self) -> OptimizationResult:
        return self._best_result(self.best_x, self.best_error, self.best_omc)

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        return {
            **self._setup_state(),
            "phase": self.phase,
            "inner": None if self.inner is None else {"strategy": self.inner.strategy,
                                                      **self.inner.state()},
            "handover": self.handover,
            "archive_u": json_floats(self.archive_u),
            "archive_o": json_floats(self.archive_o),
            "archive_e": json_floats(self.archive_e),
            "pending": json_floats(self._pending),
            **self._progress_state(),
        }  # fmt: skip

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state` exactly (continues bit-identically)."""

        opt = cls._restored(state, cls.settings_type)
        opt.phase = state["phase"]
        opt.inner = None if state["inner"] is None else optimizer_from_json(state["inner"])
        opt.handover = state["handover"]
        opt.archive_u = unjson_floats(state["archive_u"]).reshape(-1, opt.space.dim)
        opt.archive_o = unjson_floats(state["archive_o"])
        opt.archive_e = unjson_floats(state["archive_e"]).reshape(-1)
        opt._pending = unjson_floats(state["pending"])
        return opt


class GALSQOptimizer(AutoOptimizer):
    """``ga+lsq``: the method's GA (Table VII), then multi-start least squares."""

    strategy = "ga+lsq"
    summary = (
        "the method's GA (Table VII, its own Sobol' start of 120 and stop criteria) → "
        "the same multi-start least squares"
    )
    use_when = "the paper's method with a local refinement stage"
    title = "The method's genetic algorithm, then least squares from its best distinct designs"
    settings_type = GALSQSettings
