"""Bounded Levenberg–Marquardt least squares on the OMC residuals, behind the
:class:`~ga.base.Optimizer` interface (strategy ``"lsq"``).

The method's error is ``Err = Σ_i |r_i|`` with the weighted, range-normalised residuals
``r_i = (OMC_i − target_i)/range_i · w_i · 100`` [%]. Where the targets can be reached, a
Gauss–Newton model of ``r`` converges far faster than a population search (ADR 0014: the
21-CV validation case from Err 21 % to below 1 % in about 550 simulations, where CMA-ES needs
about 6,600). Every generation is one batch of simulations:

1. **generation 0**: a scrambled Sobol' sample of ``init_samples`` designs in the box (its
   OMC also set the objective's ranges when none are given); the best becomes the centre;
2. **Jacobian**: forward differences ``J_j = (r(u_c + h_j e_j) − r(u_c)) / h_j`` in the
   normalised coordinates ``u ∈ [0, 1]^d`` (``x = lb + u (ub − lb)``), ``h_j = ±fd_step``
   (backwards at the upper bound): ``d`` designs;
3. **step**: Levenberg–Marquardt steps ``(JᵀWJ + λ_m D) δ_m = −JᵀW r_c`` with Marquardt's
   scaling ``D = diag(JᵀWJ)`` (Marquardt 1963, SIAM J. Appl. Math. 11, 431) for
   ``candidates`` damping values ``λ_m = λ · 10^m`` at once, each projected onto the box.
   ``norm = "l1"`` (default) reweights by ``W = diag(1/|r_c|)`` (iteratively reweighted
   least squares for Σ|r|, floored at 1 % of the mean |r|); ``"l2"`` has ``W = I``. Variables
   on a bound that the gradient pushes outwards are held there (a projected active-set step,
   Kelley 1999, *Iterative Methods for Optimization*, §5.5). The candidate with the smallest
   merit (Σ|r| or Σ r²) replaces the centre if it is below the centre's, and the next
   generation is a new Jacobian (``λ ← λ_m / 3``); otherwise the same Jacobian is tried with
   ten times the largest damping. ``λ`` above ``1e12`` without a better point ends the run
   (``"lsq:stalled"``: a local minimum, or the floor of the design set) — unless
   ``restarts`` remain and the best error is above ``target_error``: then the next best
   design of generation 0 not yet used becomes the centre (``λ = lambda0``, a new Jacobian;
   a multi-start from the start sample, ADR 0018), and the best over all starts is kept.

   ``jacobian = "broyden"``: after an accepted step ``δ`` the Jacobian is not differenced
   again but updated with the step's own residuals, Broyden's rank-one secant update
   ``J ← J + (r_new − r_c − J δ) δᵀ / (δᵀ δ)`` (Broyden 1965, Math. Comp. 19, 577; the
   secant Levenberg–Marquardt method of Madsen, Nielsen & Tingleff 2004, *Methods for
   non-linear least squares problems*, IMM DTU, §3.4), and the next generation is a step
   again: ``candidates`` simulations an iteration instead of ``d + candidates``. A step that
   fails with an updated Jacobian differences it afresh at the same centre (same ``λ``);
   only a step that fails with a fresh one raises the damping. The step and progress
   tolerances below end a start only after a step from a differenced Jacobian: when they
   fire after a secant step, the next generation differences the Jacobian afresh.
4. **convergence** (the step, progress and gradient tolerances): an accepted step with
   ``max |δu| < xtol``; a centre whose merit fell by less than the fraction ``ftol`` over
   its last ``ftol_window`` accepted steps (MINPACK's relative reduction, over a window:
   Moré, Garbow & Hillstrom 1980, ANL-80-74); or a Jacobian whose projected gradient of the
   merit is below ``gtol × merit`` (``max_j |∂merit/∂u_j|``, Σ|r| or Σ r²) ends the start
   like a stall (``"lsq:xtol"`` / ``"lsq:ftol"`` / ``"lsq:gtol"``, or the next start).

:meth:`LeastSquaresOptimizer.start_from` replaces generation 0 by designs told elsewhere
(the global phase of the ``auto`` strategy, :mod:`ga.auto`): they become the centre and the
restart points, best first, without being simulated again.

A missing (non-finite) OMC gets the residual :data:`MISSING_RESIDUAL`. The stop criteria are
the shared ones (:mod:`ga.stopping`); the derivative criterion is off by default
(``derivative_tol = 0``: a Jacobian generation does not lower the best error). The state is
plain data (the method is deterministic given the told values), so
:meth:`LeastSquaresOptimizer.from_state` restores it exactly.
"""

from __future__ import annotations

import warnings
from typing import Literal, Self

import numpy as np
from pydantic import Field
from scipy.stats import qmc

from ga.base import (
    DesignSpace,
    Objective,
    OptimizationResult,
    Optimizer,
)
from ga.stopping import StopSettings, json_floats, unjson_floats

#: Residual [%] of a missing (non-finite) criterion.
MISSING_RESIDUAL = 1e3
#: Floor of |r| in the l1 reweighting, relative to the centre's mean |r|.
IRLS_FLOOR = 1e-2
#: Damping beyond which the run is stalled.
LAMBDA_MAX = 1e12

Phase = Literal["init", "jacobian", "step"]


def sobol_start(dim: int, n: int, seed: int) -> np.ndarray:
    """``n`` scrambled Sobol' points in [0, 1]^dim (seeded): the start sample of ``lsq`` and
    ``auto`` (``n`` need not be a power of 2: the balance of 2^m points is irrelevant here)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return qmc.Sobol(dim, scramble=True, seed=seed).random(n)


class LSQSettings(StopSettings):
    """Validated settings of the least-squares strategy; unknown names are an error."""

    derivative_tol: float = Field(0.0, ge=0, description="Derivative criterion (off: 0) [%]")
    init_samples: int = Field(24, ge=1, le=10_000, description="Sobol' designs of generation 0")
    fd_step: float = Field(1e-2, gt=0, le=0.25, description="Finite-difference step in u")
    lambda0: float = Field(1e-2, gt=0, description="Initial Marquardt damping λ")
    candidates: int = Field(4, ge=1, le=16, description="Damping values tried per step")
    jacobian: Literal["differences", "broyden"] = Field(
        "differences",
        description="differences: a finite-difference Jacobian after every accepted step; "
        "broyden: a secant (rank-one) update from the accepted step, differences again only "
        "when a step with an updated Jacobian fails",
    )  # fmt: skip
    norm: Literal["l1", "l2"] = Field(
        "l1", description="l1: minimise Σ|r| (the method's Err) by reweighting; l2: Σ r²"
    )
    restarts: int = Field(
        0, ge=0, le=100,
        description="When converged or stalled above target_error: start again from the next "
        "best design of generation 0 (this many times); the best over all starts is the result",
    )  # fmt: skip
    xtol: float = Field(
        1e-8, ge=0, le=0.1,
        description="Step tolerance: an accepted step with max |δu| below this (in u, the "
        "share of the box) has converged (0: off)",
    )  # fmt: skip
    ftol: float = Field(
        0.0, ge=0, lt=1,
        description="Progress tolerance: a start has converged when its centre's merit fell "
        "by less than this fraction over its last ftol_window accepted steps (0: off)",
    )  # fmt: skip
    ftol_window: int = Field(4, ge=1, le=1000, description="Accepted steps of the ftol rule")
    gtol: float = Field(
        1e-8, ge=0, le=1,
        description="Gradient tolerance: the centre has converged when the projected "
        "gradient of the merit, max |∂merit/∂u_j| (a move across the whole box), is below "
        "gtol × merit (0: off)",
    )  # fmt: skip


class LeastSquaresOptimizer(Optimizer):
    """Batched Levenberg–Marquardt over a :class:`DesignSpace` (module docstring).

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        Targets and weights (ranges measured on generation 0 if they are ``None``). Needed
        by the first :meth:`tell`, which needs the OMC too: the method works on residuals.
    settings:
        :class:`LSQSettings` or a mapping of its fields.
    seed:
        Integer >= 0; seeds the scrambling of generation 0's Sobol' sample.
    """

    strategy = "lsq"
    summary = "bounded Levenberg–Marquardt on the OMC residuals (ADR 0014)"
    use_when = "one local search, and the meta-model-assisted loop (`--quick --surrogate`)"
    stop_rules = (
        "the derivative criterion is off: a Jacobian generation does not lower the best Err. "
        "`lsq:stalled` — damping λ above 1e12 without a better point; `lsq:xtol` — an "
        "accepted step with max |δu| < `xtol` (1e-8); `lsq:ftol` — the merit fell by "
        "less than `ftol` over `ftol_window` accepted steps; `lsq:gtol` — the projected "
        "gradient of the merit below `gtol` × merit (1e-8). Each ends the run, or, with "
        "`restarts` left and Err above target, starts again from the next best "
        "generation-0 design"
    )
    title = "Levenberg-Marquardt least squares on the OMC residuals"
    surrogate_assist = "jacobian"
    needs_objective = True
    settings_type = LSQSettings

    @classmethod
    def largest_generation(cls, settings: LSQSettings, dim: int) -> int:
        """The largest batch: the Sobol' start, a Jacobian (d designs) or the damping steps."""
        return max(settings.init_samples, dim, settings.candidates)

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: LSQSettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        self.phase: Phase = "init"
        self.lam = float(self.settings.lambda0)
        self.u_c: np.ndarray | None = None  #: centre (normalised)
        self.r_c: np.ndarray | None = None  #: its residuals
        self.o_c: np.ndarray | None = None  #: its told OMC
        self.step_failed = False  #: the last step generation did not lower the merit
        self._lam_tried = self.lam  #: λ of the last step generation
        self.jac: np.ndarray | None = None  #: (k, d) at the centre
        self.jac_fresh = True  #: ``jac`` was differenced at the centre (not secant-updated)
        self._pending: np.ndarray | None = None  #: asked designs in u, not yet told
        self._steps: np.ndarray | None = None  #: the finite-difference steps or the λ_m
        self.starts: np.ndarray | None = None  #: generation 0 in u, best first (restarts)
        self.start_r: np.ndarray | None = None  #: their residuals
        self.start_o: np.ndarray | None = None  #: their told OMC
        self.next_start = 1  #: index into ``starts`` of the next restart
        self.merits: list[float] = []  #: the current start's centre merits (accepted steps)

    # ------------------------------------------------------------------ helpers
    def residuals(self, omc: np.ndarray) -> np.ndarray:
        """``r = (OMC − target)/range · w · 100`` [%], rows of ``omc`` (n, k); needs ranges."""
        o = self.objective
        r = (np.atleast_2d(omc) - o.targets) / o.ranges * o.weights * 100.0
        return np.where(np.isfinite(r), r, MISSING_RESIDUAL)

    def _weights(self, r: np.ndarray) -> np.ndarray:
        if self.settings.norm == "l2":
            return np.ones_like(r)
        a = np.abs(r)
        return 1.0 / np.maximum(a, IRLS_FLOOR * max(float(np.mean(a)), 1e-12))

    def _merit(self, r: np.ndarray) -> np.ndarray:
        """What a step must lower: Σ|r| (= Err where every criterion is present) or Σ r²."""
        return np.sum(np.abs(r), axis=-1) if self.settings.norm == "l1" else np.sum(r**2, axis=-1)

    def _design_batch(self) -> tuple[np.ndarray, np.ndarray | None]:
        d = self.space.dim
        if self.phase == "init":
            return sobol_start(d, self.settings.init_samples, self.seed), None
        if self.phase == "jacobian":
            h = np.where(self.u_c + self.settings.fd_step <= 1.0, self.settings.fd_step,
                         -self.settings.fd_step)  # fmt: skip
            return self.u_c[None, :] + np.diag(h), h
        lams = self.lam * 10.0 ** np.arange(self.settings.candidates)
        # IRLS weights (l1: Σ|r| = Σ w r² with w = 1/|r| at the centre, floored), else 1
        w = self._weights(self.r_c)
        J = self.jac * np.sqrt(w)[:, None]
        rw = self.r_c * np.sqrt(w)
        g = J.T @ rw  # gradient of the weighted Σ w r²/2 in u
        # active set: a variable on its bound that descent would push outwards stays there
        free = ~(((self.u_c >= 1.0) & (g < 0)) | ((self.u_c <= 0.0) & (g > 0)))
        Jf = J[:, free]
        A = Jf.T @ Jf
        dA = np.diag(A)
        D = np.diag(np.maximum(dA, 1e-12 * max(float(np.max(dA, initial=0.0)), 1e-300)))
        steps = np.zeros((lams.size, d))
        for m, lm in enumerate(lams):
            steps[m, free] = np.linalg.solve(A + lm * D, -g[free])
        return np.clip(self.u_c[None, :] + steps, 0.0, 1.0), lams

    # ------------------------------------------------------------------ ask / tell
    def ask(self) -> np.ndarray:
        """The next generation's designs inside [lb, ub]; repeated asks give the same."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self._pending is None:
            self._pending, self._steps = self._design_batch()
        return self.space.from_unit(self._pending)

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask`: the OMC (n, k) are required, errors optional."""
        if self._pending is None:
            raise RuntimeError("tell: nothing was asked")
        if omc is None or self.objective is None:
            raise ValueError("tell: the lsq strategy needs the objective and the OMC (it works "
                             "on the residuals)")  # fmt: skip
        n = self._pending.shape[0]
        err, self.objective, told = self._told_results(self.objective, fitness, omc, n)
        self._keep_best(self.space.from_unit(self._pending), err, told)
        r = self.residuals(told)
        ss = self._merit(r)
        converged = None
        if self.phase == "init":
            j = int(np.argmin(ss))
            self.u_c, self.r_c, self.phase = self._pending[j].copy(), r[j].copy(), "jacobian"
            self.o_c = told[j].copy()
            if self.settings.restarts:
                order = np.argsort(ss, kind="stable")
                self.starts = self._pending[order].copy()
                self.start_r, self.start_o = r[order].copy(), told[order].copy()
        elif self.phase == "jacobian":
            # C order, as a restored state has it: the step's matrix products then sum in the
            # same order (an F-ordered transpose gives results 1 ulp apart, no exact resume)
            self.jac = np.ascontiguousarray((r - self.r_c[None, :]).T / self._steps[None, :])
            self.phase, self.jac_fresh = "step", True
            if self._gradient_small():
                converged = "lsq:gtol"
        elif self.phase == "step":
            j = int(np.argmin(ss))
            self._lam_tried = self.lam
            self.step_failed = not ss[j] < self._merit(self.r_c)
            if not self.step_failed:
                delta = self._pending[j] - self.u_c
                moved = float(np.max(np.abs(delta)))
                fresh = self.jac_fresh  # the step came from a differenced Jacobian
                if self.settings.jacobian == "broyden" and moved > 0:
                    self._secant_update(delta, r[j] - self.r_c)
                    self.phase = "step"
                else:
                    self.phase = "jacobian"
                self.u_c, self.r_c, self.o_c = self._pending[j].copy(), r[j].copy(), told[j].copy()
                self.lam = float(self._steps[j]) / 3.0
                self.merits.append(float(ss[j]))
                small = ("lsq:xtol" if moved < self.settings.xtol else
                         "lsq:ftol" if self._progress_small() else None)  # fmt: skip
                if small is not None and not fresh:  # judge convergence on a true Jacobian
                    self.phase = "jacobian"
                else:
                    converged = small
            elif not self.jac_fresh:  # the secant model misled: difference it afresh
                self.phase = "jacobian"
            else:
                self.lam = float(self._steps[-1]) * 10.0
        self._pending = self._steps = None
        self.stop_reason = self._record(n, np.median(err))
        if self.stop_reason is None and self.lam > LAMBDA_MAX:
            converged = "lsq:stalled"
        if self.stop_reason is None and converged is not None and not self._restart():
            self.stop_reason = converged

    def _secant_update(self, delta: np.ndarray, dr: np.ndarray) -> None:
        """Broyden's rank-one update of ``jac`` with the step ``delta`` (in u) and its
        residual change ``dr`` (module docstring); ``jac`` stays C-ordered."""
        corr = (dr - self.jac @ delta) / float(delta @ delta)
        self.jac = np.ascontiguousarray(self.jac + np.outer(corr, delta))
        self.jac_fresh = False

    def _progress_small(self) -> bool:
        """The merit fell by less than ``ftol`` (relative) over ``ftol_window`` steps."""
        w, m = self.settings.ftol_window, self.merits
        if self.settings.ftol <= 0 or len(m) <= w:
            return False
        return m[-1 - w] - m[-1] < self.settings.ftol * m[-1 - w]

    def _gradient_small(self) -> bool:
        """The projected gradient of the merit at the centre is below ``gtol × merit``."""
        if self.settings.gtol <= 0:
            return False
        r = self.r_c
        g = self.jac.T @ (np.sign(r) if self.settings.norm == "l1" else 2.0 * r)
        free = ~(((self.u_c >= 1.0) & (g < 0)) | ((self.u_c <= 0.0) & (g > 0)))
        gmax = float(np.max(np.abs(g[free]), initial=0.0))
        return gmax < self.settings.gtol * float(self._merit(r))

    def _restart(self) -> bool:
        """Move the centre to the next start (module docstring); False if none is left."""
        n = 0 if self.starts is None else self.starts.shape[0]
        used = self.next_start - 1
        if used >= self.settings.restarts or self.next_start >= n:
            return False
        if self.best_error <= self.settings.target_error:
            return False
        k = self.next_start
        self.u_c, self.r_c, self.o_c = (self.starts[k].copy(), self.start_r[k].copy(),
                                        self.start_o[k].copy())  # fmt: skip
        self.lam, self.phase, self.step_failed = float(self.settings.lambda0), "jacobian", False
        self.jac_fresh = True
        self.next_start += 1
        self.merits = []
        return True

    # ------------------------------------------------------------------ assistance
    def use_initial_designs(self, x: np.ndarray) -> None:
        """Generation 0 is ``x`` (n, d; SI, inside the box) instead of the Sobol' sample:
        designs already simulated elsewhere (a meta-model's DoE) start the run."""
        if self.phase != "init" or self.history:
            raise RuntimeError("use_initial_designs: only before generation 0 is told")
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.shape[1] != self.space.dim or x.shape[0] == 0:
            raise ValueError(f"x: expected (n >= 1, {self.space.dim}) designs, got {x.shape}")
        self._pending, self._steps = self.space.to_unit(x), None

    def start_from(self, x: np.ndarray, omc: np.ndarray) -> None:
        """Start at designs told elsewhere instead of generation 0 (module docstring).

        ``x`` (n, d; SI, inside the box) and their told ``omc`` (n, k): the one with the
        smallest merit becomes the centre, the others (in order of merit) the restart points
        (``restarts`` of them at most). Needs the objective with its ranges; the next ask is
        the Jacobian at the centre."""
        if self.phase != "init" or self.history or self._pending is not None:
            raise RuntimeError("start_from: only before generation 0 is asked")
        if self.objective is None or self.objective.ranges is None:
            raise RuntimeError("start_from: the objective needs its ranges")
        x = np.atleast_2d(np.asarray(x, dtype=float))
        told = np.atleast_2d(np.asarray(omc, dtype=float))
        if x.shape[1] != self.space.dim or x.shape[0] == 0 or told.shape[0] != x.shape[0]:
            raise ValueError(f"x, omc: expected (n >= 1, {self.space.dim}) designs and n OMC "
                             f"rows, got {x.shape} and {told.shape}")  # fmt: skip
        r = self.residuals(told)
        order = np.argsort(self._merit(r), kind="stable")
        u = self.space.to_unit(x)[order]
        self.starts, self.start_r, self.start_o = u, r[order].copy(), told[order].copy()
        self.u_c, self.r_c, self.o_c = u[0].copy(), self.start_r[0].copy(), self.start_o[0].copy()
        self.phase, self.next_start = "jacobian", 1
        err = self.objective.error(told[order])
        self.best_x, self.best_error = self.space.from_unit(u[:1])[0], float(err[0])
        self.best_omc = told[order][0].copy()

    def centre(self) -> tuple[np.ndarray, np.ndarray]:
        """The current centre (SI) and its told OMC: what a Jacobian generation differs from.

        A caller that supplies some criteria of a Jacobian generation from a model tells
        ``o_c + (model(x_j) − model(x_c))`` for them, so the model's slope enters ``J``."""
        if self.u_c is None or self.o_c is None:
            raise RuntimeError("centre: generation 0 has not been told")
        return self.space.from_unit(self.u_c[None, :])[0], self.o_c.copy()

    def centre_merit(self) -> float:
        """The centre's merit (Σ|r| or Σ r², what a step must lower)."""
        if self.r_c is None:
            raise RuntimeError("centre_merit: generation 0 has not been told")
        return float(self._merit(self.r_c))

    def refresh_jacobian(self) -> None:
        """After a failed step: a new Jacobian at the same centre next (told by the caller,
        e.g. by simulation where the last one came from a model), then the step again with
        the damping it just tried."""
        if self.phase == "jacobian" and self.step_failed and not self.jac_fresh:
            return  # a failed secant step already differences afresh (jacobian="broyden")
        if not (self.phase == "step" and self.step_failed):
            raise RuntimeError("refresh_jacobian: only after a step generation that failed")
        self.phase, self.lam = "jacobian", self._lam_tried
        self._pending = self._steps = None

    # ------------------------------------------------------------------ results
    def result(self) -> OptimizationResult:
        return self._best_result(self.best_x, self.best_error, self.best_omc)

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        return {
            **self._setup_state(),
            "phase": self.phase,
            "lambda": self.lam,
            "lambda_tried": self._lam_tried,
            "step_failed": self.step_failed,
            "jac_fresh": self.jac_fresh,
            **{k: json_floats(v) for k, v in (
                ("u_c", self.u_c), ("r_c", self.r_c), ("o_c", self.o_c), ("jac", self.jac),
                ("pending", self._pending), ("steps", self._steps), ("starts", self.starts),
                ("start_r", self.start_r), ("start_o", self.start_o))},
            "next_start": self.next_start,
            "merits": list(self.merits),
            **self._progress_state(),
        }  # fmt: skip

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state` exactly (continues bit-identically)."""
        opt = cls._restored(state, LSQSettings)
        opt.phase, opt.lam = state["phase"], float(state["lambda"])
        opt._lam_tried = float(state.get("lambda_tried", opt.lam))
        opt.step_failed = bool(state.get("step_failed", False))
        opt.jac_fresh = bool(state.get("jac_fresh", True))
        opt.u_c, opt.r_c, opt.jac = (unjson_floats(state[k]) for k in ("u_c", "r_c", "jac"))
        opt.o_c = unjson_floats(state.get("o_c"))
        opt._pending, opt._steps = unjson_floats(state["pending"]), unjson_floats(state["steps"])
        keys = ("starts", "start_r", "start_o")
        opt.starts, opt.start_r, opt.start_o = (unjson_floats(state.get(k)) for k in keys)
        opt.next_start = int(state.get("next_start", 1))
        opt.merits = [float(v) for v in state.get("merits", [])]
        return opt
