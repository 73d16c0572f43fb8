"""Differential evolution (Storn & Price 1997) behind the :class:`~ga.base.Optimizer` interface.

Classic DE/rand/1/bin or DE/best/1/bin in normalised coordinates u ∈ [0, 1]^d
(``x = lb + u (ub − lb)``; DE is invariant to this per-coordinate affine map):

* generation 0: ``popsize`` points of a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``,
  ``rng=default_rng([seed, 0])``; the prefix of a 2^m draw, as the GA does);
* generation g ≥ 1, all individuals at once: mutant ``v_i = b_i + F (x_r2 − x_r3)`` with
  ``b_i = x_r1`` (rand) or the population's best (best), r1, r2, r3 distinct and ≠ i;
  binomial crossover with rate ``CR`` and one forced coordinate ``j_rand``; coordinates outside
  [0, 1] are **reflected** back (repeatedly, a triangle wave), not clipped: clipping piles
  trials onto the faces of the box and costs DE its diversity there, reflection keeps the
  trial inside at the mirrored distance; greedy one-to-one selection, a trial replaces its
  target if its error is not larger (≤, so the population can drift on plateaus).

Generation g's randomness comes only from ``np.random.default_rng([seed, g])``, so the state is
the population, its errors and the pending trials, and a run restored from
:meth:`DEOptimizer.to_json` continues bit-identically. Stop criteria are the GA's
(:mod:`ga.settings`): fitness, derivative, ``max_generations`` (generation 0 included),
``max_wall_s``.

Default population ``min(10 d, 120)``: Storn & Price's NP = 10·D, capped at the method's GA
population of 120, so a DE generation is the same simulator batch as a GA generation and
100 generations stay within the 12,000-evaluation race budget; for d > 12 the cap still
gives NP ≥ 5·D up to d = 24, inside the 5·D–10·D range Storn & Price recommend.
"""

from __future__ import annotations

import math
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
from ga.stopping import StopSettings

#: Default population cap: the method's GA population (one simulator batch per generation).
POPSIZE_CAP = 120


class DESettings(StopSettings):
    """Validated DE settings; unknown names are an error."""

    variant: Literal["rand/1/bin", "best/1/bin"] = Field("rand/1/bin", description="DE/x/1/bin")
    popsize: int | None = Field(None, ge=4, description="NP; None: min(10 d, 120)")
    F: float = Field(0.7, gt=0, le=2, description="Differential weight")
    CR: float = Field(0.9, ge=0, le=1, description="Binomial crossover rate")


def reflect(u: np.ndarray) -> np.ndarray:
    """``u`` with coordinates outside [0, 1] mirrored back at the faces (repeatedly)."""
    out = 1.0 - np.abs(1.0 - np.mod(u, 2.0))
    return np.where((u < 0) | (u > 1), out, u)


def trial_vectors(
    pop: np.ndarray, errors: np.ndarray, F: float, CR: float, variant: str,
    rng: np.random.Generator,
) -> np.ndarray:  # fmt: skip
    """DE/rand/1/bin or DE/best/1/bin trials (n, d) of population ``pop`` (n ≥ 4, in u).

    Draws, in this order: an (n, n) key matrix whose row-wise order (own index last) picks
    r1, r2, r3; the (n, d) crossover uniforms; the ``j_rand`` of each individual.
    """
    n, d = pop.shape
    keys = rng.random((n, n))
    np.fill_diagonal(keys, np.inf)
    r = np.argsort(keys, axis=1, kind="stable")[:, :3]
    if variant == "best/1/bin":
        base, a, b = pop[np.argmin(errors)][None, :], pop[r[:, 0]], pop[r[:, 1]]
    else:
        base, a, b = pop[r[:, 0]], pop[r[:, 1]], pop[r[:, 2]]
    mutant = base + F * (a - b)
    cross = rng.random((n, d)) < CR
    cross[np.arange(n), rng.integers(0, d, size=n)] = True
    return reflect(np.where(cross, mutant, pop))


class DEOptimizer(Optimizer):
    """Differential evolution over a :class:`DesignSpace`, minimising the :class:`Objective` error.

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        The error of told OMC (optional if the caller tells errors itself).
    settings:
        :class:`DESettings` or a mapping of its fields (validated; errors name the field).
    seed:
        Integer >= 0; generation g uses ``default_rng([seed, g])``.
    """

    strategy = "de"
    summary = "differential evolution, rand/1/bin or best/1/bin"
    use_when = "a rival for studies"
    title = "Differential evolution"
    surrogate_assist = "ranking"
    settings_type = DESettings

    @classmethod
    def largest_generation(cls, settings: DESettings, dim: int) -> int:
        """NP: ``popsize``, or min(10 d, 120)."""
        return settings.popsize or min(10 * dim, POPSIZE_CAP)

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: DESettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        s = self.settings
        self.settings = s.model_copy(update={"popsize": self.largest_generation(s, space.dim)})
        self.pop: np.ndarray | None = None  # population (n, d) in u
        self.errors: np.ndarray | None = None
        self.pending: np.ndarray | None = None  # asked, not yet told (n, d) in u

    # ------------------------------------------------------------------ ask / tell
    def _rng(self, g: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, g])

    def _initial(self) -> np.ndarray:
        n = self.settings.popsize
        engine = qmc.Sobol(self.space.dim, scramble=True, rng=self._rng(0))
        return engine.random_base2(max(1, math.ceil(math.log2(n))))[:n]

    def ask(self) -> np.ndarray:
        """The next generation's designs (n, d) inside [lb, ub]; repeated asks give the same."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self.pending is None:
            if self.generation == 0:
                self.pending = self._initial()
            else:
                s, rng = self.settings, self._rng(self.generation)
                self.pending = trial_vectors(self.pop, self.errors, s.F, s.CR, s.variant, rng)
        return self.space.from_unit(self.pending)

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask` (errors (n,) and/or OMC (n, k))."""
        if self.pending is None:
            raise RuntimeError("tell: nothing was asked")
        n = self.pending.shape[0]
        err, self.objective, told_omc = self._told_results(self.objective, fitness, omc, n)
        self._keep_best(self.space.from_unit(self.pending), err, told_omc)
        if self.pop is None:
            self.pop, self.errors = self.pending, err
        else:
            better = err <= self.errors
            self.pop = np.where(better[:, None], self.pending, self.pop)
            self.errors = np.where(better, err, self.errors)
        self.pending = None
        self.stop_reason = self._record(n, np.median(self.errors))

    # ------------------------------------------------------------------ results
    def result(self) -> OptimizationResult:
        return self._best_result(self.best_x, self.best_error, self.best_omc)

    def population(self) -> tuple[np.ndarray, np.ndarray]:
        """Current designs (n, d) and their errors (n,), in population order."""
        if self.pop is None:
            raise RuntimeError("population: no generation has been told")
        return self.space.from_unit(self.pop), self.errors.copy()

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        def rows(a: np.ndarray | None) -> list | None:
            return None if a is None else a.tolist()

        return {
            **self._setup_state(),
            "population": rows(self.pop),
            "errors": rows(self.errors),
            "pending": rows(self.pending),
            **self._progress_state(),
        }

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore an optimizer from :meth:`state` (e.g. ``json.loads(opt.to_json())``)."""
        opt = cls._restored(state, DESettings)
        d = opt.space.dim

        def array(x: list | None, shape: tuple[int, ...]) -> np.ndarray | None:
            return None if x is None else np.array(x, dtype=float).reshape(shape)

        opt.pop, opt.pending = array(state["population"], (-1, d)), array(state["pending"], (-1, d))
        opt.errors = array(state["errors"], (-1,))
        return opt
