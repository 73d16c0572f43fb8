"""The method's binary genetic algorithm with ask/tell and an exactly restorable JSON state.

Generation 0 is a scrambled Sobol sample (``scipy.stats.qmc.Sobol``: linear matrix scramble +
digital shift, the family of Matoušek's affine scramble) of ``pop0`` points, snapped to the
bit grid. Generation g ≥ 1: ``N(g)`` children from random pairs of the current population by
n-point crossover and bit-flip mutation (rate ``p_M(g)``); the fittest ``N(g)`` distinct
genomes of parents ∪ children survive (elitist). ``N(g)`` and ``p_M(g)`` follow
:mod:`ga.schedules`. Stop criteria (:mod:`ga.settings`) are checked after every tell.

Randomness of generation g comes only from ``np.random.default_rng([seed, g])`` (and the Sobol
scramble from ``[seed, 0]``), so the state needs no generator: an interrupted run restored from
:meth:`GeneticAlgorithm.to_json` continues bit-identically.
"""

from __future__ import annotations

import math
import warnings
from typing import Self

import numpy as np
from scipy.stats import qmc

from ga import encoding as enc
from ga.base import (
    DesignSpace,
    Objective,
    OptimizationResult,
    Optimizer,
)
from ga.operators import mating_pairs, mutate, n_point_crossover, survivors, tournament_pairs
from ga.schedules import mutation_rate, population_size
from ga.settings import GASettings
from ga.stopping import json_floats, unjson_floats


class GeneticAlgorithm(Optimizer):
    """Binary GA of the method over a :class:`DesignSpace`.

    Parameters
    ----------
    space:
        Design variables and bounds.
    objective:
        The error of told OMC (optional if the caller tells errors itself).
    settings:
        :class:`GASettings` or a mapping of its fields (validated; errors name the field).
    seed:
        Integer seed; generation g uses ``default_rng([seed, g])``.
    """

    strategy = "ga"
    summary = "the method's GA exactly (ADR 0006)"
    use_when = "reproducing the paper"
    stop_rules = "— (the method's three criteria only)"
    title = "Genetic algorithm (the method's: 16-bit coding, 4-point crossover)"
    surrogate_assist = "ranking"
    settings_type = GASettings

    @classmethod
    def largest_generation(cls, settings: GASettings, dim: int) -> int:
        """Generation 0: ``pop0`` Sobol' designs (the population only shrinks after it)."""
        return settings.pop0

    def __init__(
        self,
        space: DesignSpace,
        objective: Objective | None = None,
        settings: GASettings | dict | None = None,
        seed: int = 0,
    ) -> None:
        self._setup(space, objective, settings, seed)
        self.codes: np.ndarray | None = None  # population (N, d) grid integers
        self.errors: np.ndarray | None = None
        self.omc: np.ndarray | None = None
        self.pending: np.ndarray | None = None  # asked, not yet told (n, d)
        self.pending_size = 0  # survivors to keep after the pending tell
        self.pending_rate = float("nan")
        self.err0: float | None = None

    # ------------------------------------------------------------------ ask / tell
    def _rng(self, g: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, g])

    def ask(self) -> np.ndarray:
        """The next generation's designs (n, d), on the bit grid inside the bounds."""
        if self.done:
            raise RuntimeError(f"ask: the run has stopped ({self.stop_reason})")
        if self.pending is None:
            self.pending = self._initial() if self.generation == 0 else self._breed()
        return enc.decode(self.pending, self.space.lb, self.space.ub, self.settings.bits)

    def _initial(self) -> np.ndarray:
        s, d = self.settings, self.space.dim
        engine = qmc.Sobol(d, scramble=True, rng=self._rng(0))
        m = max(1, math.ceil(math.log2(s.pop0)))
        with warnings.catch_warnings():  # a 2^m draw keeps the balance; we take a prefix
            warnings.simplefilter("ignore", UserWarning)
            u = engine.random_base2(m)[: s.pop0]
        self.pending_size = s.pop0
        self.pending_rate = s.p_mutation0
        return enc.quantise(self.space.lb + u * (self.space.ub - self.space.lb),
                            self.space.lb, self.space.ub, s.bits)  # fmt: skip

    def _breed(self) -> np.ndarray:
        s, d = self.settings, self.space.dim
        best = float(self.errors[0])
        n = population_size(best, self.err0, s)
        p = mutation_rate(best, self.err0, s)
        rng = self._rng(self.generation)
        genes = enc.codes_to_bits(self.codes, s.bits, s.coding)
        if s.mating == "tournament":
            pairs = tournament_pairs(self.errors, n, rng)
        else:
            pairs = mating_pairs(genes.shape[0], n, rng)
        c1, c2 = n_point_crossover(genes[pairs[:, 0]], genes[pairs[:, 1]],
                                   s.n_crossover_points, s.p_crossover, rng)  # fmt: skip
        children = np.concatenate([c1, c2])[:n] if n > 1 else c1[:n]
        children = mutate(children, p, s.mutation_unit, d, s.bits, rng)
        self.pending_size = n
        self.pending_rate = p
        return enc.bits_to_codes(children, d, s.bits, s.coding)

    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask` (errors (n,) and/or OMC (n, k))."""
        if self.pending is None:
            raise RuntimeError("tell: nothing was asked")
        n = self.pending.shape[0]
        err, self.objective, told_omc = self._told_results(self.objective, fitness, omc, n)
        if self.codes is None:
            codes, errors, omcs = self.pending, err, told_omc
        else:
            codes = np.concatenate([self.codes, self.pending])
            errors = np.concatenate([self.errors, err])
            omcs = None
            if self.omc is not None and told_omc is not None:
                omcs = np.concatenate([self.omc, told_omc])
        keep = survivors(errors, codes, self.pending_size)
        self.codes, self.errors = codes[keep], errors[keep]
        self.omc = None if omcs is None else omcs[keep]
        if self.err0 is None:
            self.err0 = float(self.errors[0])
        rate = float(self.pending_rate)
        self.pending = None
        self.stop_reason = self._record(n, np.median(self.errors), float(self.errors[0]), rate,
                                        population=int(self.codes.shape[0]))  # fmt: skip

    # ------------------------------------------------------------------ results
    def result(self) -> OptimizationResult:
        if self.codes is None:
            return self._best_result(None, math.nan, None)
        x = enc.decode(self.codes[:1], self.space.lb, self.space.ub, self.settings.bits)[0]
        return self._best_result(x, self.errors[0], None if self.omc is None else self.omc[0])

    def population(self) -> tuple[np.ndarray, np.ndarray]:
        """Current designs (N, d) and their errors (N,), best first."""
        x = enc.decode(self.codes, self.space.lb, self.space.ub, self.settings.bits)
        return x, self.errors.copy()

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        return {
            **self._setup_state(),
            "codes": None if self.codes is None else self.codes.tolist(),
            "errors": json_floats(self.errors),
            "omc": json_floats(self.omc),
            "pending": None if self.pending is None else self.pending.tolist(),
            "pending_size": self.pending_size,
            "pending_rate": self.pending_rate,
            "err0": self.err0,
            **self._progress_state(best=False),
        }

    @classmethod
    def from_state(cls, state: dict) -> Self:
        """Restore an optimizer from :meth:`state` (e.g. ``json.loads(opt.to_json())``)."""
        opt = cls._restored(state, GASettings, best=False)

        def codes(x):
            return None if x is None else np.array(x, dtype=np.uint32).reshape(-1, opt.space.dim)

        opt.codes, opt.pending = codes(state["codes"]), codes(state["pending"])
        opt.errors, opt.omc = unjson_floats(state["errors"]), unjson_floats(state["omc"])
        opt.pending_size, opt.pending_rate = state["pending_size"], state["pending_rate"]
        opt.err0 = state["err0"]
        return opt
