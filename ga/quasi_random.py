"""Quasi-random search: successive points of one scrambled Sobol' sequence, behind the
:class:`~ga.base.Optimizer` interface (strategy ``"sobol"``).

Generation g asks the points ``g·n … (g+1)·n − 1`` of one scrambled Sobol' sequence in the
box (``scipy.stats.qmc.Sobol``, Owen scrambling seeded by ``seed``; Sobol' 1967, USSR
Comput. Math. & Math. Phys. 7, 86), so every prefix of the run is a low-discrepancy sample
of the box, and keeps the best design told. Nothing is learnt from the errors: it is the
baseline a search must beat at the same budget — random search is competitive where few
of the variables matter (Bergstra & Bengio 2012, J. Mach. Learn. Res. 13, 281), which is
what a sensitivity study should show before an optimizer is tuned — and a space-filling
sample that stops at the first design below ``target_error``.

The state is the number of points drawn: :meth:`QuasiRandomSearch.from_state` rebuilds the
sequence from the seed and skips that many (``fast_forward``), so a restored run continues
bit-identically. Stop criteria are the shared ones (:mod:`ga.stopping`); the derivative
criterion is off by default (a sample's best improves by chance, not by progress).
"""

from __future__ import annotations

import warnings
from typing import Self

import numpy as np
from pydantic import Field
from scipy.stats import qmc

from ga.base import DesignSpace, Objective, OptimizationResult, Optimizer
from ga.stopping import StopSettings


class SobolSearchSettings(StopSettings):
    """Validated settings of the quasi-random search; unknown names are an error."""

    derivative_tol: float = Field(0.0, ge=0, description="Derivative criterion (off: 0) [%]")
    popsize: int = Field(64, ge=1, le=10_000, description="Sobol' points per generation")


class QuasiRandomSearch(Optimizer):
    """Successive scrambled Sobol' points over a :class:`DesignSpace` (module docstring).

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        The error of told OMC (optional if the caller tells errors itself).
    settings:
        :class:`SobolSearchSettings` or a mapping of its fields.
    seed:
        Integer >= 0; seeds the scrambling.
    """

    strategy = "sobol"
    title = "Quasi-random search: successive scrambled Sobol' points (a baseline)"
    summary = "successive points of one scrambled Sobol' sequence in the box; nothing learnt"
    use_when = "the baseline a search must beat at the same budget; a space-filling sample"
    settings_type = SobolSearchSettings

    @classmethod
    def largest_generation(cls, settings: SobolSearchSettings, dim: int) -> int:
        """``popsize`` points a generation."""
        return settings.popsize

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: SobolSearchSettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        self._engine = qmc.Sobol(space.dim, scramble=True, seed=self.seed)
        self.drawn = 0  #: points of the sequence asked so far
        self.pending: np.ndarray | None = None  #: asked, not yet told (n, d) in u

    def ask(self) -> np.ndarray:
        """The next ``popsize`` points (n, d) inside [lb, ub]; repeated asks give the same."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self.pending is None:
            with warnings.catch_warnings():  # balance needs 2^m points; a prefix is the aim
                warnings.simplefilter("ignore", UserWarning)
                self.pending = self._engine.random(self.settings.popsize)
            self.drawn += self.pending.shape[0]
        return self.space.from_unit(self.pending)

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask` (errors (n,) and/or OMC (n, k))."""
        if self.pending is None:
            raise RuntimeError("tell: nothing was asked")
        n = self.pending.shape[0]
        err, self.objective, told = self._told_results(self.objective, fitness, omc, n)
        self._keep_best(self.space.from_unit(self.pending), err, told)
        self.pending = None
        self.stop_reason = self._record(n, np.median(err))

    def result(self) -> OptimizationResult:
        return self._best_result(self.best_x, self.best_error, self.best_omc)

    def state(self) -> dict:
        return {
            **self._setup_state(),
            "drawn": self.drawn,
            "pending": None if self.pending is None else self.pending.tolist(),
            **self._progress_state(),
        }

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore from :meth:`state` exactly: the sequence skipped to the points drawn."""
        opt = cls._restored(state, SobolSearchSettings)
        opt.drawn = int(state["drawn"])
        if opt.drawn:  # (scipy's fast_forward(0) overflows)
            opt._engine.fast_forward(opt.drawn)
        p = state["pending"]
        opt.pending = None if p is None else np.array(p, dtype=float).reshape(-1, opt.space.dim)
        return opt
