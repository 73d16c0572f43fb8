"""The optimizer interface shared by every strategy (GA, CMA-ES, DE): ask/tell with JSON state.

A caller (a notebook, the service's coordinator) does::

    opt = make_optimizer("ga", space, objective, settings={...}, seed=7)
    while not opt.done:
        x = opt.ask()                     # (n, d) design vectors in [lb, ub]
        opt.tell(omc=simulate(x))         # or tell(fitness=err)
        state = opt.to_json()             # any time: restore with optimizer_from_json(state)
    opt.result()

Nothing here knows about databases, HTTP or the simulator: designs are plain arrays, the
fitness is :class:`Objective`'s error (or the caller's own numbers).
"""

from __future__ import annotations

import json
import math
import time
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import ClassVar, Self

import numpy as np

#: Error contribution of one missing or non-finite OMC, per unit weight (see :class:`Objective`).
MISSING_PENALTY = 1.0e6
#: Error recorded for a told fitness that is NaN or infinite (a failed evaluation) [%].
FAILED_ERROR = 1.0e12


class SettingsError(ValueError):
    """Invalid optimizer settings or problem definition; the message names the field."""


@dataclass(frozen=True)
class DesignSpace:
    """Box of the design variables: names and bounds ``lb < ub`` (any units, SI in tireopt)."""

    names: tuple[str, ...]
    lb: np.ndarray
    ub: np.ndarray

    @classmethod
    def from_bounds(cls, names: Sequence[str], lb: Sequence[float], ub: Sequence[float]):
        """Validated design space; errors name the variable."""
        names = tuple(str(n) for n in names)
        lo = np.asarray(lb, dtype=float).reshape(-1)
        hi = np.asarray(ub, dtype=float).reshape(-1)
        if not names:
            raise SettingsError("design_variables: at least one is needed")
        if len(set(names)) != len(names):
            raise SettingsError("design_variables: names must be unique")
        if lo.shape != (len(names),) or hi.shape != (len(names),):
            raise SettingsError(
                f"design_variables: {len(names)} names but {lo.size} lb and {hi.size} ub"
            )
        for n, a, b in zip(names, lo, hi, strict=True):
            if not (math.isfinite(a) and math.isfinite(b)):
                raise SettingsError(f"design_variables.{n}: bounds must be finite")
            if not a < b:
                raise SettingsError(f"design_variables.{n}: lb ({a:g}) must be < ub ({b:g})")
        return cls(names, lo, hi)

    @property
    def dim(self) -> int:
        """Number of design variables d."""
        return len(self.names)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Designs ``x = lb + u (ub − lb)`` of normalised ``u ∈ [0, 1]^d``, clipped to the box."""
        return np.clip(self.lb + u * (self.ub - self.lb), self.lb, self.ub)

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        """Normalised ``u = (x − lb)/(ub − lb)`` of designs ``x`` (the inverse of
        :meth:`from_unit` inside the box), clipped to [0, 1]."""
        return np.clip((np.asarray(x, dtype=float) - self.lb) / (self.ub - self.lb), 0.0, 1.0)

    def to_dict(self) -> dict:
        return {"names": list(self.names), "lb": self.lb.tolist(), "ub": self.ub.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> DesignSpace:
        return cls.from_bounds(d["names"], d["lb"], d["ub"])


def _positive_per_criterion(values, names: tuple[str, ...], what: str) -> np.ndarray | None:
    """``values`` as a ``(k,)`` array, each finite and > 0 (SettingsError naming the
    criterion), or None."""
    if values is None:
        return None
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.shape != (len(names),):
        raise SettingsError(f"targets: {len(names)} targets but {v.size} {what}s")
    for n, x in zip(names, v, strict=True):
        if not (math.isfinite(x) and x > 0):
            raise SettingsError(f"targets.{n}: {what} must be > 0 (got {x:g})")
    return v


#: Default ``k`` of the range floor ``range = max(spread, k · resolution)``: a criterion's
#: range covers at least two resolutions, so a deviation of one resolution can weigh at most
#: 50 % · w (ADR 0018).
RANGE_FLOOR_RESOLUTIONS = 2.0


@dataclass(frozen=True)
class Objective:
    """The method's error ``Err = Σ_i |(OMC_i − target_i)/(OMC_max,i − OMC_min,i)| · w_i · 100``.

    ``ranges`` (``OMC_max − OMC_min`` per criterion) are the caller's or, if ``None``, measured
    on the first told generation (:meth:`with_ranges_from`) as the spread max − min of its
    finite values:

    * with ``resolutions`` (the smallest difference of each criterion that matters, in its
      unit; :mod:`sim.omc.resolution`): ``range = max(spread, range_floor · resolution)``, and
      a criterion whose spread is below its resolution is **dropped** (weight 0, listed in
      ``dropped``): the design space cannot move it by a difference that matters, and a
      noise-sized range would let it dominate ``Err``. With ``groups`` (a label per
      criterion, e.g. its maneuver) the weight a dropped criterion had goes to the others of
      its group in proportion to theirs, so every group keeps its share of ``Err``;
    * without: a criterion with zero spread falls back to ``max(|target|, 1e-12)`` (the
      method's plain normalisation).

    A missing (NaN) or non-finite OMC contributes :data:`MISSING_PENALTY` · w_i instead of its
    term, so an individual with a missing criterion ranks behind every individual whose
    criteria are all present unless those are off by 10⁴ ranges.
    """

    targets: np.ndarray
    weights: np.ndarray
    ranges: np.ndarray | None = None
    names: tuple[str, ...] = ()
    resolutions: np.ndarray | None = None
    range_floor: float = RANGE_FLOOR_RESOLUTIONS
    dropped: tuple[str, ...] = ()
    groups: tuple[str, ...] | None = None

    @classmethod
    def create(
        cls, targets, weights=None, ranges=None, names=(), resolutions=None,
        range_floor: float = RANGE_FLOOR_RESOLUTIONS, groups=None,
    ) -> Objective:  # fmt: skip
        """Validated objective; errors name the criterion."""
        t = np.asarray(targets, dtype=float).reshape(-1)
        k = t.size
        names = tuple(names) or tuple(f"omc[{i}]" for i in range(k))
        w = np.ones(k) if weights is None else np.asarray(weights, dtype=float).reshape(-1)
        if len(names) != k or w.shape != (k,):
            raise SettingsError(f"targets: {k} targets, {len(names)} names, {w.size} weights")
        for n, ti, wi in zip(names, t, w, strict=True):
            if not math.isfinite(ti):
                raise SettingsError(f"targets.{n}: target must be finite")
            if not (math.isfinite(wi) and wi >= 0):
                raise SettingsError(f"targets.{n}: weight must be >= 0 (got {wi:g})")
        if not np.any(w > 0):
            raise SettingsError("targets: at least one weight must be > 0")
        r = _positive_per_criterion(ranges, names, "range")
        res = _positive_per_criterion(resolutions, names, "resolution")
        if not (math.isfinite(range_floor) and range_floor > 0):
            raise SettingsError(f"range_floor must be > 0 (got {range_floor:g})")
        g = None if groups is None else tuple(str(x) for x in groups)
        if g is not None and len(g) != k:
            raise SettingsError(f"targets: {k} targets but {len(g)} groups")
        return cls(t, w, r, names, res, float(range_floor), (), g)

    def spread(self, omc: np.ndarray) -> np.ndarray:
        """max − min of the finite values of each column of ``omc`` (n, k); NaN where none."""
        x = np.atleast_2d(np.asarray(omc, dtype=float))
        finite = np.isfinite(x)
        hi = np.where(finite, x, -np.inf).max(axis=0)
        lo = np.where(finite, x, np.inf).min(axis=0)
        with np.errstate(invalid="ignore"):
            return hi - lo  # inf - inf = nan where a criterion is missing everywhere

    def with_ranges_from(self, omc: np.ndarray, protected=None) -> Objective:
        """This objective with ranges measured on ``omc`` (n, k) if it has none (class
        docstring); ``protected`` (k booleans) marks criteria that are never dropped (their
        range is the caller's). Raises :class:`SettingsError` if no weighted criterion is
        left."""
        if self.ranges is not None:
            return self
        spread = self.spread(omc)
        ok = np.isfinite(spread)
        if self.resolutions is None:
            fallback = np.maximum(np.abs(self.targets), 1e-12)
            ok &= spread > 0
            return replace(self, ranges=np.where(ok, spread, fallback))
        floor = self.range_floor * self.resolutions
        below = ok & (spread < self.resolutions) & (self.weights > 0)
        if protected is not None:
            below &= ~np.asarray(protected, dtype=bool)
        weights = np.where(below, 0.0, self.weights)
        for label in set(self.groups or ()):  # each group keeps its total weight
            member = np.array([x == label for x in self.groups])
            kept = weights[member].sum()
            if kept > 0:
                weights[member] *= self.weights[member].sum() / kept
        if not np.any(weights > 0):
            raise SettingsError(
                "targets: no criterion varies by more than its resolution over the first "
                "generation, so the design variables cannot move the targets"
            )
        fallback = np.maximum(np.abs(self.targets), floor)
        ranges = np.where(ok, np.maximum(spread, floor), fallback)
        dropped = tuple(n for n, b in zip(self.names, below, strict=True) if b)
        return replace(self, weights=weights, ranges=ranges, dropped=self.dropped + dropped)

    def error(self, omc: np.ndarray) -> np.ndarray:
        """``Err`` [%] of each row of ``omc`` (n, k); needs ranges."""
        if self.ranges is None:
            raise ValueError("Objective.error: ranges are not set (call with_ranges_from first)")
        x = np.atleast_2d(np.asarray(omc, dtype=float))
        if x.shape[1] != self.targets.size:
            raise ValueError(f"omc: expected {self.targets.size} columns, got {x.shape[1]}")
        term = np.abs((x - self.targets) / self.ranges) * self.weights * 100.0
        term = np.where(np.isfinite(term), term, MISSING_PENALTY * self.weights)
        return term.sum(axis=1)

    def to_dict(self) -> dict:
        return {
            "targets": self.targets.tolist(),
            "weights": self.weights.tolist(),
            "ranges": None if self.ranges is None else self.ranges.tolist(),
            "names": list(self.names),
            "resolutions": None if self.resolutions is None else self.resolutions.tolist(),
            "range_floor": self.range_floor,
            "dropped": list(self.dropped),
            "groups": None if self.groups is None else list(self.groups),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Objective:
        r, res = d["ranges"], d.get("resolutions")
        return cls(
            np.array(d["targets"], dtype=float),
            np.array(d["weights"], dtype=float),
            None if r is None else np.array(r, dtype=float),
            tuple(d["names"]),
            None if res is None else np.array(res, dtype=float),
            float(d.get("range_floor", RANGE_FLOOR_RESOLUTIONS)),
            tuple(d.get("dropped", ())),
            None if d.get("groups") is None else tuple(d["groups"]),
        )


@dataclass
class GenerationRecord:
    """One generation of the history (told values)."""

    generation: int
    evaluations: int  #: cumulative number of evaluated designs
    best_error: float
    median_error: float
    population: int
    mutation_rate: float | None = None
    #: Composite strategies (:mod:`ga.auto`): the phase that asked the generation ("start",
    #: "global" or "local") and, in the local phase, the least-squares start (0 = best).
    phase: str | None = None
    start: int | None = None


@dataclass
class OptimizationResult:
    """Outcome: the best design, its error and OMC, why the run stopped, the history."""

    strategy: str
    best_x: np.ndarray
    best_error: float
    best_omc: np.ndarray | None
    generations: int
    evaluations: int
    stop_reason: str | None
    history: list[GenerationRecord] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            "strategy": self.strategy,
            "best_x": self.best_x.tolist(),
            "best_error": self.best_error,
            "best_omc": None if self.best_omc is None else self.best_omc.tolist(),
            "generations": self.generations,
            "evaluations": self.evaluations,
            "stop_reason": self.stop_reason,
            "history": [asdict(h) for h in self.history],
        }


class Optimizer(ABC):
    """ask/tell optimizer over a :class:`DesignSpace`, minimising :class:`Objective` error."""

    strategy: str = ""
    #: The strategy works on the told OMC against the objective's targets (``lsq``).
    needs_objective: bool = False
    #: The pydantic model of the strategy's settings (``settings_type.validated(mapping)``).
    settings_type: ClassVar[type]
    #: One line for the catalogue (``GET /v1/catalog/optimizers``).
    title: ClassVar[str] = ""
    #: What it is, when to use it and its own stop rules (``stop_reason`` values), in
    #: Markdown: ``docs/optimizers.md`` is generated from them (:mod:`analysis.optimizer_doc`).
    summary: ClassVar[str] = ""
    use_when: ClassVar[str] = ""
    stop_rules: ClassVar[str] = "— (the shared criteria only)"
    #: How a meta-model can assist the strategy (``optimizer.surrogate`` of a job):
    #: ``"ranking"`` — it ranks each generation's designs and only the best are simulated;
    #: ``"jacobian"`` — it supplies the Jacobian rows of the criteria it is trusted with;
    #: ``None`` — not at all.
    surrogate_assist: ClassVar[str | None] = None

    @classmethod
    @abstractmethod
    def largest_generation(cls, settings, dim: int) -> int:
        """The most designs one :meth:`ask` can return with validated ``settings`` over
        ``dim`` variables (a server's cost cap multiplies it by the generations)."""

    @abstractmethod
    def ask(self) -> np.ndarray:
        """The next batch of design vectors, shape (n, d), inside [lb, ub]."""

    def asking(self) -> tuple[str | None, int | None]:
        """The phase and least-squares start of the generation the next :meth:`ask` returns
        (composite strategies, :mod:`ga.auto`); ``(None, None)`` for a single strategy."""
        return None, None

    @abstractmethod
    def tell(self, fitness: np.ndarray | None = None, omc: np.ndarray | None = None) -> None:
        """Results of the last :meth:`ask`: errors (n,) and/or the OMC (n, k).

        With ``omc`` only, the errors are the objective's; with ``fitness`` they are the
        caller's (``omc`` is then only recorded). NaN/inf errors count as
        :data:`FAILED_ERROR`.
        """

    stop_reason: str | None = None  #: the criterion that ended the run, or None

    @property
    def done(self) -> bool:
        """True once a stop criterion fired."""
        return self.stop_reason is not None

    @abstractmethod
    def result(self) -> OptimizationResult:
        """Best design so far and the run's history."""

    @abstractmethod
    def state(self) -> dict:
        """The whole state as JSON-compatible data (see :meth:`to_json`)."""

    @classmethod
    @abstractmethod
    def from_state(cls, state: dict) -> Optimizer:
        """The optimizer :meth:`state` describes, exactly (continues bit-identically)."""

    def to_json(self) -> str:
        """The whole optimizer state; :func:`ga.factory.optimizer_from_json` restores it."""
        return json.dumps({"strategy": self.strategy, **self.state()})

    # helpers for subclasses
    def _setup(self, space: DesignSpace, objective: Objective | None, settings, seed) -> None:
        """What every strategy's constructor starts with: the seed checked (an integer >= 0),
        the settings validated (:attr:`settings_type`), the run's bookkeeping at zero."""
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise SettingsError(f"seed: must be an integer >= 0 (got {seed!r})")
        t = self.settings_type
        self.space, self.objective, self.seed = space, objective, int(seed)
        self.settings = settings if isinstance(settings, t) else t.validated(settings)
        self.generation = 0
        self.evaluations = 0
        self.history: list[GenerationRecord] = []
        self.stop_reason = None
        self.best_x: np.ndarray | None = None
        self.best_error = math.inf
        self.best_omc: np.ndarray | None = None
        self._elapsed = 0.0
        self._t0 = time.perf_counter()

    _elapsed: float = 0.0  #: wall-clock seconds of earlier sessions (restored from the state)
    _t0: float = 0.0  #: ``time.perf_counter()`` at construction or restore

    def _setup_state(self) -> dict:
        """What every strategy's state starts with: format version, space, objective,
        settings and seed (what :meth:`_restored` rebuilds the optimizer from)."""
        return {
            "version": 1,
            "space": self.space.to_dict(),
            "objective": None if self.objective is None else self.objective.to_dict(),
            "settings": self.settings.model_dump(),
            "seed": self.seed,
        }

    def _progress_state(self, best: bool = True) -> dict:
        """The run's bookkeeping in a state: generation, evaluations, history, stop reason,
        clock, and (``best``: strategies that keep it with :meth:`_keep_best`) the best
        design so far."""
        # deferred: import cycle: ga.stopping imports ga.base
        from ga.stopping import json_floats

        out = {"generation": self.generation, "evaluations": self.evaluations}
        if best:
            out.update(best_x=json_floats(self.best_x),
                       best_error=None if self.best_x is None else self.best_error,
                       best_omc=json_floats(self.best_omc))  # fmt: skip
        out.update(history=[vars(h) for h in self.history], stop_reason=self.stop_reason,
                   elapsed_s=self.elapsed())  # fmt: skip
        return out

    @classmethod
    def _restored(cls, state: dict, settings_type: type, best: bool = True) -> Self:
        """A fresh optimizer from a state's setup part, with its bookkeeping restored
        (:meth:`_setup_state`, :meth:`_progress_state`); the strategy restores the rest."""
        # deferred: import cycle: ga.stopping imports ga.base
        from ga.stopping import unjson_floats

        if state.get("strategy", cls.strategy) != cls.strategy:
            raise ValueError(f"from_state: a '{state['strategy']}' state, not '{cls.strategy}'")
        obj = state["objective"]
        opt = cls(DesignSpace.from_dict(state["space"]),
                  None if obj is None else Objective.from_dict(obj),
                  settings_type.validated(state["settings"]), state["seed"])  # fmt: skip
        opt.generation, opt.evaluations = state["generation"], state["evaluations"]
        if best:
            opt.best_x = unjson_floats(state["best_x"])
            if opt.best_x is not None:
                opt.best_error = float(state["best_error"])
            opt.best_omc = unjson_floats(state["best_omc"])
        opt.history = [GenerationRecord(**h) for h in state["history"]]
        opt.stop_reason = state["stop_reason"]
        opt._elapsed = float(state["elapsed_s"])
        return opt

    def elapsed(self) -> float:
        """Wall-clock seconds of this run, summed over resumed sessions."""
        return self._elapsed + time.perf_counter() - self._t0

    def set_elapsed(self, seconds: float) -> None:
        """Make the run's clock read ``seconds`` now (``max_wall_s`` counts from it): a
        caller whose evaluations run elsewhere (the service's coordinator) counts the job's
        whole time, evaluations included."""
        self._elapsed, self._t0 = float(seconds), time.perf_counter()

    def _told_results(
        self, objective: Objective | None, fitness, omc, n: int
    ) -> tuple[np.ndarray, Objective | None, np.ndarray | None]:
        """Errors (n,), objective (ranges measured on the first call) and OMC (n, k) of a tell.

        With ``omc`` only, the errors are the objective's; with ``fitness`` they are the
        caller's. An objective without ranges measures them on the first told ``omc`` either
        way. NaN/inf errors become :data:`FAILED_ERROR`. Shapes are checked against the
        ``n`` asked designs.
        """
        if fitness is None and omc is None:
            raise ValueError("tell: give fitness or omc")
        told_omc = None if omc is None else np.atleast_2d(np.asarray(omc, dtype=float))
        if told_omc is not None and told_omc.shape[0] != n:
            raise ValueError(f"tell: expected {n} OMC rows, got {told_omc.shape[0]}")
        if objective is not None and objective.ranges is None and told_omc is not None:
            objective = objective.with_ranges_from(told_omc)
        if fitness is None:
            if objective is None:
                raise ValueError("tell(omc=...): the optimizer has no objective")
            err = objective.error(told_omc)
        else:  # the caller's own errors rank; omc (if given) is only recorded
            err = np.asarray(fitness, dtype=float).reshape(-1)
        if err.shape != (n,):
            raise ValueError(f"tell: expected {n} results, got {err.size}")
        return np.where(np.isfinite(err), err, FAILED_ERROR), objective, told_omc

    def _record(
        self, n: int, median_error: float, best_error: float | None = None,
        mutation_rate: float | None = None, phase: str | None = None, start: int | None = None,
        population: int | None = None,
    ) -> str | None:  # fmt: skip
        """Count a told generation of ``n`` designs (evaluations, history, generation
        number) and return the shared stop criteria's verdict (:func:`ga.stopping.stop_reason`:
        fitness, derivative, ``max_generations``, ``max_wall_s``) or None. ``best_error``:
        the best so far (default :attr:`best_error`); ``population``: the generation's
        size in the history (default ``n``)."""
        # deferred: import cycle: ga.stopping imports ga.base
        from ga.stopping import stop_reason

        self.evaluations += n
        self.history.append(GenerationRecord(
            self.generation, self.evaluations,
            self.best_error if best_error is None else float(best_error), float(median_error),
            int(n if population is None else population), mutation_rate, phase, start,
        ))  # fmt: skip
        self.generation += 1
        return stop_reason(self.history, self.generation, self.settings, self.elapsed())

    def _keep_best(self, x: np.ndarray, err: np.ndarray, omc: np.ndarray | None) -> None:
        """Best-so-far ``best_x``, ``best_error``, ``best_omc`` from told designs ``x`` (n, d)."""
        i = int(np.argmin(err))
        if err[i] < self.best_error:
            self.best_x, self.best_error = np.array(x[i], dtype=float), float(err[i])
            self.best_omc = None if omc is None else np.array(omc[i], dtype=float)

    def _best_result(self, best_x, best_error: float, best_omc) -> OptimizationResult:
        """The result record from the best design so far and the run's bookkeeping."""
        if best_x is None:
            raise RuntimeError("result: no generation has been told")
        return OptimizationResult(
            self.strategy, np.array(best_x, dtype=float), float(best_error),
            None if best_omc is None else np.array(best_omc, dtype=float), len(self.history),
            self.evaluations, self.stop_reason, list(self.history),
        )  # fmt: skip
