"""Meta-model-assisted job drivers: the one surrogate loop the library
(:func:`analysis.surrogate_optimization.surrogate_optimize`,
:func:`analysis.surrogate_least_squares.surrogate_least_squares`) and the service's
coordinator both run (ADR 0021). The method and its references are in those two modules'
docstrings; this module is the loop itself, as plans.

Steps (a plan's :attr:`~analysis.drivers.base.Plan.step`: a row's evaluation scope and the
``phase`` of a generation's record):

``doe``
    Generation 0 when the driver fits its own model: a Sobol' design of ``doe_size`` points
    (:func:`analysis.studies.sample`) simulated in full. It measures the error ranges (the
    method's normalisation over a Sobol' generation), then one model per OMC is fitted and
    cross-validated (:func:`analysis.metamodel.fit_metamodel`, in :meth:`prepare`: off the
    coordinator's thread). The gate's accepted OMC, restricted to whole maneuvers whose runs
    can be skipped (:func:`split_omc`), are the *surrogate OMC*, the others the *real OMC*.
``partial`` / ``modeled``
    The rows are simulated for the real OMC only (none: ``modeled``, nothing simulated); the
    model supplies the surrogate OMC.
``check`` / ``fallback`` (ranking)
    The best ``k`` by the model's error are simulated for the surrogate OMC; Kendall's τ_b
    between their model and real errors decides: passed, the generation is told (real errors
    for the ``k``, the model's shifted behind them for the rest, which become *modeled*
    rows); failed, the rest are simulated too (``fallback``).
``jacobian`` (least squares)
    A Jacobian simulated in full after a model-assisted step fell short, or while the
    model's slope disagrees with the simulated one.
``real``
    An ordinary generation (nothing gated; the least-squares steps).

The model is not part of the state: it is a deterministic function of the DoE (fixed seed,
single-threaded BLAS), so a driver restored from its JSON refits it (in :meth:`prepare`,
without the cross-validation, whose verdicts are in the state) and predicts the same values.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Self

import numpy as np
from scipy.stats import kendalltau

from analysis.drivers.base import DriverError, Plan, SearchDriver, Told, array_rows, json_rows
from analysis.studies import sample
from ga.base import DesignSpace, Objective
from ga.factory import make_optimizer, optimizer_from_json
from ga.objective_record import complete_ranges, objective_of

if TYPE_CHECKING:
    from analysis.metamodel import TrainedMetaModel
    from ga.least_squares import LeastSquaresOptimizer

#: Steps (module docstring).
DOE, PARTIAL, MODELED, CHECK, FALLBACK, REAL, JACOBIAN = (
    "doe", "partial", "modeled", "check", "fallback", "real", "jacobian",
)  # fmt: skip
#: Kendall τ below which a generation falls back to the simulator (pycma's lq-CMA-ES value).
TAU_MIN = 0.85
#: A step from a Jacobian with model rows must lower the merit by this fraction, else the
#: next Jacobian is simulated in full.
MIN_GAIN = 0.2
#: Relative difference of the model's Jacobian rows from the simulated ones above which the
#: model does not supply the next Jacobian.
MAX_DISAGREEMENT = 0.25


# ---------------------------------------------------------------------------- the rules
def split_omc(objective_names: Sequence[str], use: set[str], groups: Mapping[str, str],
              runs: Callable[[Sequence[str]], set[str]]
              ) -> tuple[list[str], list[str]]:  # fmt: skip
    """(surrogate OMC, real OMC). A group is surrogate only if all its objective OMC are used
    and the real OMC's request does not run it anyway (e.g. as a calibration ramp); repeated
    until nothing changes."""
    by_group: dict[str, list[str]] = {}
    for n in objective_names:
        by_group.setdefault(groups[n], []).append(n)
    sur = {n for n in objective_names if n in use}
    while True:
        whole = {n for n in sur if all(m in sur for m in by_group[groups[n]])}
        real = [n for n in objective_names if n not in whole]
        ran = runs(real) if real else set()
        new = {n for n in whole if groups[n] not in ran}
        if new == sur:
            break
        sur = new
    return [n for n in objective_names if n in sur], [n for n in objective_names if n not in sur]


def step_gain(opt: LeastSquaresOptimizer, merit_before: float) -> float:
    """The fraction of the centre's merit ``merit_before`` that the step just told removed
    (0 if it failed: the centre stayed)."""
    return 0.0 if opt.step_failed else (merit_before - opt.centre_merit()) / merit_before


def modelled_omc(metamodel: TrainedMetaModel, opt: LeastSquaresOptimizer, X: np.ndarray,
                 names: Sequence[str], sur: Sequence[str]) -> np.ndarray:  # fmt: skip
    """``(n, len(sur))`` told values of the surrogate OMC ``sur`` at Jacobian designs ``X``:
    the centre's simulated values plus the model's change, ``o_c + m(X) − m(x_c)``."""
    x_c, o_c = opt.centre()
    cols = [list(names).index(n) for n in sur]
    return o_c[cols] + metamodel.predict(X, sur) - metamodel.predict(x_c[None, :], sur)


def slope_disagreement(metamodel: TrainedMetaModel, objective: Objective, X: np.ndarray,
                       O: np.ndarray, x_c: np.ndarray, o_c: np.ndarray,
                       names: Sequence[str]) -> float:  # fmt: skip
    """``‖ΔM − ΔO‖ / ‖ΔO‖`` over the OMC ``names``: the model's changes ``ΔM = m(X) − m(x_c)``
    against the simulated ``ΔO = O − o_c`` at the Jacobian designs ``X``, each criterion in
    residual units (``w · 100 / range``) so that the weights count as in ``Err``. NaN (no
    finite simulated change) counts as a disagreement."""
    cols = [list(objective.names).index(n) for n in names]
    scale = (objective.weights * 100.0 / objective.ranges)[cols]
    d_sim = (O[:, cols] - o_c[cols][None, :]) * scale
    d_mod = (metamodel.predict(X, names) - metamodel.predict(x_c[None, :], names)) * scale
    ok = np.isfinite(d_sim) & np.isfinite(d_mod)
    norm = float(np.linalg.norm(d_sim[ok]))
    if not norm > 0.0:
        return math.nan
    return float(np.linalg.norm((d_mod - d_sim)[ok])) / norm


def top_k(n: int, top_k_frac: float, min_top_k: int) -> int:
    """Designs re-simulated per generation: ``max(min_top_k, ⌈top_k_frac·n⌉)``, at most n."""
    return min(n, max(int(min_top_k), math.ceil(float(top_k_frac) * n)))


def fit_model(fit: dict, cv_names: Sequence[str], omc_names: Sequence[str], X: np.ndarray,
              Y: np.ndarray, cross_validate: bool) -> TrainedMetaModel:  # fmt: skip
    """The driver's meta-model on DoE rows ``X`` (CVs) and ``Y`` (OMC, NaN missing); ``fit``:
    ``kind``, ``folds``, ``seed``, ``lb``, ``ub`` and the gate's thresholds (``gate``,
    :class:`analysis.metamodel.QualityGate` fields)."""
    # deferred: start-up: scikit-learn loads only when a meta-model is fitted
    from analysis.metamodel import QualityGate, fit_metamodel

    gate = dict(fit.get("gate") or {})
    if "slope" in gate:
        gate["slope"] = tuple(gate["slope"])
    return fit_metamodel(X, Y, list(cv_names), list(omc_names), kind=fit["kind"], lb=fit["lb"],
                         ub=fit["ub"], k=int(fit["folds"]), seed=int(fit["seed"]),
                         cross_validate=cross_validate, gate=QualityGate(**gate))  # fmt: skip


def gate_report(model: TrainedMetaModel) -> dict[str, Any]:
    """The cross-validated figures and the gate's verdict per OMC (the method's Table VIII)."""
    rep = model.report()
    return {k: rep[k] for k in ("kind", "n_doe", "folds", "gate", "gated", "quality")}


# ---------------------------------------------------------------------------- drivers
class _AssistedDriver(SearchDriver):
    """What both assisted drivers share: the DoE and the model, the split, the best simulated
    design, the generation records, the state.

    Parameters
    ----------
    strategy, settings, seed:
        The optimizer (:func:`ga.factory.make_optimizer`).
    space:
        Design variables; with a given ``model`` its CVs, in its order.
    objective:
        Targets, weights, OMC names (and ranges): an :class:`~ga.base.Objective` or its
        record (:mod:`ga.objective_record`). Without ranges they are measured on the DoE.
    groups:
        OMC → cost group (maneuver).
    runs:
        Cost group → the groups a request for it runs (itself and its calibration ramps).
    fit:
        The model this driver fits on its own DoE (:func:`fit_model`'s ``fit`` plus
        ``doe_size``); ``None`` with a given ``model``.
    model:
        A fitted :class:`~analysis.metamodel.TrainedMetaModel` (the library's caller's); its
        DoE starts the run instead of one of the driver's.
    use_omc:
        OMC the model may stand in for; default the gated ones.
    info:
        The caller's settings echoed in :meth:`report` (the service's ``optimizer.surrogate``).
    """

    kind: ClassVar[str]

    def __init__(self, strategy: str, space: DesignSpace, objective: Objective | dict, *,
                 groups: Mapping[str, str], runs: Mapping[str, Sequence[str]],
                 settings: dict | None = None, seed: int = 0, fit: dict | None = None,
                 model: TrainedMetaModel | None = None, use_omc: Sequence[str] | None = None,
                 info: dict | None = None) -> None:  # fmt: skip
        if (fit is None) == (model is None):
            raise ValueError("fit, model: give one (the driver's own DoE, or a fitted model)")
        record = objective.to_dict() if isinstance(objective, Objective) else dict(objective)
        names = list(record["names"])
        if not names:
            raise ValueError("objective: needs OMC names")
        if space.dim == 0:
            raise ValueError("space: no design variables")
        if model is not None:
            if tuple(space.names) != tuple(model.cv_names):
                raise ValueError(f"space: design variables {list(space.names)} are not the "
                                 f"meta-model's CVs {list(model.cv_names)}")  # fmt: skip
            if use_omc is not None and not set(use_omc) <= set(model.omc_names):
                extra = ", ".join(sorted(set(use_omc) - set(model.omc_names)))
                raise ValueError(f"use_omc: not outputs of the meta-model: {extra}")
        self.space, self.names, self.objective = space, names, record
        self.strategy, self.settings, self.seed = strategy, dict(settings or {}), int(seed)
        self.groups = {n: str(groups[n]) for n in names}
        self.runs = {g: sorted(set(r)) for g, r in runs.items()}
        self.fit, self.use_omc, self.info = fit, None if use_omc is None else list(use_omc), info
        self.model: TrainedMetaModel | None = model
        self.first_model = model  #: the model before any refit (refits start from it)
        self.external = model is not None
        self.split: tuple[list[str], list[str]] | None = None
        self.quality: dict | None = None
        self.doe_x: np.ndarray | None = None
        self.doe_y: np.ndarray | None = None
        self.records: list[dict] = []  #: one per closed generation
        self.current: dict = {}  #: the open generation: step, designs, OMC so far, ranking
        self.best: tuple[float, np.ndarray | None, np.ndarray | None] = (math.inf, None, None)
        self.fallbacks = self.refits = 0
        self.model_s = 0.0  #: seconds in the model: predictions, fits (not in the state)
        self.stage = DOE if model is None else "search"
        if model is not None:
            self.doe_x, self.doe_y = np.asarray(model.X, dtype=float), self._model_doe(model)
            if record.get("ranges") is None:
                absent = [n for n in names if n not in model.omc_names]
                if absent:
                    raise ValueError(f"objective: no ranges and no DoE for {', '.join(absent)}")
                self.objective = complete_ranges(record, self.doe_y)
            self._select(model)
        self.optimizer = make_optimizer(strategy, space, objective_of(self.objective),
                                        self._optimizer_settings(fit, model), seed)  # fmt: skip

    # -- hooks of the two drivers
    def _optimizer_settings(self, fit: dict | None, model) -> dict:
        return self.settings

    def _start(self) -> None:
        """The DoE is simulated and the model attached: start the search."""

    def _search_plan(self) -> Plan:
        raise NotImplementedError

    def _search_tell(self, omc: np.ndarray, prepared: Any) -> Told:
        raise NotImplementedError

    # -- the shared steps
    def _model_doe(self, model: TrainedMetaModel) -> np.ndarray:
        """The model's DoE outputs in the objective's OMC order (NaN where it has none)."""
        Y = np.asarray(model.Y, dtype=float)
        out = np.full((Y.shape[0], len(self.names)), np.nan)
        for j, n in enumerate(self.names):
            if n in model.omc_names:
                out[:, j] = Y[:, list(model.omc_names).index(n)]
        return out

    def _runs(self, names: Sequence[str]) -> set[str]:
        return {r for n in names for r in self.runs.get(self.groups[n], [self.groups[n]])}

    def _select(self, model: TrainedMetaModel) -> None:
        use = set(model.gated) if self.use_omc is None else set(self.use_omc)
        self.split = split_omc(self.names, {n for n in use if n in model.models}, self.groups,
                               self._runs)  # fmt: skip

    @property
    def sur(self) -> list[str]:
        return self.split[0] if self.split else []

    @property
    def real(self) -> list[str]:
        return self.split[1] if self.split else list(self.names)

    def _cols(self, names: Sequence[str]) -> list[int]:
        return [self.names.index(n) for n in names]

    def _error(self, omc: np.ndarray) -> np.ndarray:
        return objective_of(self.objective).error(omc)

    def _predict(self, X: np.ndarray, names: Sequence[str]) -> np.ndarray:
        t0 = time.perf_counter()
        out = self.model.predict(X, list(names))
        self.model_s += time.perf_counter() - t0
        return out

    def _keep_best(self, X: np.ndarray, O: np.ndarray, err: np.ndarray) -> None:
        """The best simulated design (first of equal errors: generation, then row order)."""
        if len(err) == 0:
            return
        i = int(np.argmin(err))
        if err[i] < self.best[0]:
            self.best = (float(err[i]), X[i].copy(), O[i].copy())

    def _fit_work(self, X: np.ndarray, Y: np.ndarray, cross_validate: bool) -> Callable:
        fit, cvs, names = self.fit, list(self.space.names), list(self.names)
        if fit is None:
            raise DriverError("optimizer.surrogate: the meta-model was given by the caller "
                              "and is not in the state; restore with from_state(state, "
                              "model=…)")  # fmt: skip

        def work() -> TrainedMetaModel:
            t0 = time.perf_counter()
            try:
                return fit_model(fit, cvs, names, X, Y, cross_validate)
            except Exception as exc:  # the job fails with the cause
                raise DriverError(f"optimizer.surrogate: the meta-model fit failed: {exc}") from exc
            finally:
                self.model_s += time.perf_counter() - t0

        return work

    def _close(self, record: dict, **told) -> Told:
        best_so_far, mutation = self.figures()
        record = {**record, "best_error": None if not math.isfinite(self.best[0])
                  else self.best[0]}  # fmt: skip
        self.records.append(record)
        self.current = {}
        return Told(record=record, best_so_far=best_so_far, mutation_rate=mutation, **told)

    # -- JobDriver
    def plan(self) -> Plan:
        if self.done:
            raise RuntimeError(f"plan: the job is done ({self.optimizer.stop_reason})")
        if self.stage == DOE:
            if self.doe_x is None:
                self.doe_x = sample("metamodel", self.fit["lb"], self.fit["ub"],
                                    int(self.fit["doe_size"]), self.seed)  # fmt: skip
            n = len(self.doe_x)
            return Plan(self.doe_x, step=DOE, record={"phase": DOE, "full": n, "partial": 0})
        return self._search_plan()

    def prepare(self, omc: np.ndarray) -> Callable[[], Any] | None:
        if self.stage == DOE:
            return self._fit_work(self.doe_x, np.asarray(omc, dtype=float), True)
        if self.model is None:  # restored: refit from the DoE (the verdicts are stored)
            return self._fit_work(self.doe_x, self.doe_y, False)
        return None

    def tell(self, omc: np.ndarray, prepared: Any = None) -> Told:
        omc = np.asarray(omc, dtype=float)
        if self.stage == DOE:
            if prepared is None:
                raise RuntimeError("tell: the DoE's model was not prepared (see prepare)")
            self.model = self.first_model = prepared
            self.doe_y = omc.copy()
            if self.objective.get("ranges") is None:
                self.objective = complete_ranges(self.objective, omc)
            err = self._error(omc)
            self._keep_best(self.doe_x, omc, err)
            self._select(self.model)
            self.quality = gate_report(self.model)
            self.stage = "search"
            self._start()
            n = len(err)
            record = {"phase": DOE, "full": n, "partial": 0}
            return self._close(record, fitness=err, best_error=float(np.min(err)),
                               simulated=np.ones(n, dtype=bool), errors=err)  # fmt: skip
        if self.model is None:
            if prepared is None:
                raise RuntimeError("tell: the model was not prepared (see prepare)")
            self.model = prepared
            if self.first_model is None:
                self.first_model = prepared
        return self._search_tell(omc, prepared)

    @property
    def done(self) -> bool:
        return self.stage != DOE and self.optimizer.done

    def result(self) -> dict:
        if not self.done:
            raise RuntimeError("result: the job is not done")
        r = self.optimizer.result()
        best_error, best_x, _ = self.best
        return {"kind": self.kind, "strategy": r.strategy, "best_error": best_error,
                "cvs": dict(zip(self.space.names, map(float, best_x), strict=True)),
                "generations": len(self.records), "stop_reason": r.stop_reason,
                **self.report()}  # fmt: skip

    def report(self) -> dict:
        """The ``surrogate`` block: split, gate, counts, per-generation history, and the best
        simulated design's actual error beside the one the model claims for it."""
        best_error, best_x, best_omc = self.best
        claim = None
        if best_x is not None and self.model is not None:
            have = [n for n in self.names if n in self.model.models]
            pred = best_omc.copy()
            if have:
                pred[self._cols(have)] = self.model.predict(best_x[None, :], have)[0]
            claim = float(self._error(pred[None, :])[0])
        hist = [{k: v for k, v in r.items() if k != "top"} for r in self.records]
        return {"surrogate": {
            "settings": self.info,
            "surrogate_omc": None if self.split is None else self.sur,
            "real_omc": None if self.split is None else self.real,
            "gate": self.quality,
            "real_evaluations": sum(int(h.get("full", 0)) for h in hist),
            "partial_evaluations": sum(int(h.get("partial", 0)) for h in hist),
            "modeled": sum(int(h.get("modeled", 0)) for h in hist),
            "fallbacks": self.fallbacks,
            "actual_error": None if best_x is None else best_error,
            "metamodel_error": claim,
            "history": [{"generation": g, **h} for g, h in enumerate(hist)],
        }}  # fmt: skip

    def state(self) -> dict:
        e, x, o = self.best
        return {
            "kind": self.kind, "strategy": self.strategy, "settings": self.settings,
            "seed": self.seed, "space": self.space.to_dict(), "objective": self.objective,
            "groups": self.groups, "runs": self.runs, "fit": self.fit, "use_omc": self.use_omc,
            "info": self.info, "external": self.external, "stage": self.stage,
            "optimizer": self.optimizer_state(),
            "split": None if self.split is None else [list(p) for p in self.split],
            "quality": self.quality, "doe_x": json_rows(self.doe_x),
            "doe_y": json_rows(self.doe_y), "records": self.records,
            "current": {k: json_rows(v) if isinstance(v, np.ndarray) else v
                        for k, v in self.current.items()},
            "best": [None if x is None else e, json_rows(x), json_rows(o)],
            "fallbacks": self.fallbacks, "refits": self.refits, **self._extra_state(),
        }  # fmt: skip

    def _extra_state(self) -> dict:
        return {}

    _ARRAYS: ClassVar[tuple[str, ...]] = ("designs", "omc", "e_meta")

    @classmethod
    def from_state(cls, state: dict, model: TrainedMetaModel | None = None) -> Self:
        d = cls.__new__(cls)
        d.strategy, d.settings, d.seed = state["strategy"], state["settings"], state["seed"]
        d.space = DesignSpace.from_dict(state["space"])
        d.objective, d.names = state["objective"], list(state["objective"]["names"])
        d.groups, d.runs, d.fit = state["groups"], state["runs"], state["fit"]
        d.use_omc, d.info, d.external = state["use_omc"], state["info"], state["external"]
        d.stage, d.optimizer = state["stage"], optimizer_from_json(state["optimizer"])
        d.split = None if state["split"] is None else tuple(state["split"])
        d.quality, d.records = state["quality"], state["records"]
        d.doe_x, d.doe_y = array_rows(state["doe_x"]), array_rows(state["doe_y"])
        d.current = {k: array_rows(v) if k in cls._ARRAYS else v
                     for k, v in state["current"].items()}  # fmt: skip
        e, x, o = state["best"]
        d.best = (math.inf if e is None else float(e), array_rows(x), array_rows(o))
        d.fallbacks, d.refits = state["fallbacks"], state["refits"]
        d.model = d.first_model = model
        d.model_s = 0.0
        d._restore_extra(state)
        return d

    def _restore_extra(self, state: dict) -> None:
        pass


class SurrogateRankingDriver(_AssistedDriver):
    """A population optimizer whose generations the model ranks and the simulator checks
    (:mod:`analysis.surrogate_optimization`, steps in the module docstring).

    Parameters (beyond :class:`_AssistedDriver`'s)
    ----------------------------------------------
    top_k_frac, min_top_k, tau_min:
        The check: ``max(min_top_k, ⌈top_k_frac·n⌉)`` designs, Kendall τ_b threshold.
    refit, refit_max_rows:
        Refit the model after a fallback on its DoE plus every design simulated in full so
        far (newest ``refit_max_rows`` rows), the surrogate OMC re-selected.
    """

    kind: ClassVar[str] = "surrogate-ranking"

    def __init__(self, strategy: str, space: DesignSpace, objective: Objective | dict, *,
                 top_k_frac: float = 0.25, min_top_k: int = 6, tau_min: float = TAU_MIN,
                 refit: bool = False, refit_max_rows: int | None = 2000, **kw) -> None:  # fmt: skip
        if not 0.0 < top_k_frac <= 1.0:
            raise ValueError(f"top_k_frac: must lie in (0, 1], got {top_k_frac}")
        if isinstance(min_top_k, bool) or int(min_top_k) != min_top_k or min_top_k < 2:
            raise ValueError(f"min_top_k: must be an integer >= 2, got {min_top_k}")
        if not -1.0 <= tau_min <= 1.0:
            raise ValueError(f"tau_min: must lie in [-1, 1], got {tau_min}")
        self.check = {"top_k_frac": float(top_k_frac), "min_top_k": int(min_top_k),
                      "tau_min": float(tau_min), "refit": bool(refit),
                      "refit_max_rows": refit_max_rows}  # fmt: skip
        self.pool: list[list] = []  #: designs simulated in full and their OMC (refit only)
        super().__init__(strategy, space, objective, **kw)

    def _extra_state(self) -> dict:
        return {"check": self.check, "pool": self.pool}

    def _restore_extra(self, state: dict) -> None:
        self.check, self.pool = state["check"], state["pool"]

    def _pool(self, X: np.ndarray, O: np.ndarray) -> None:
        if self.check["refit"]:
            self.pool += [[json_rows(x), json_rows(o)] for x, o in zip(X, O, strict=True)]

    def _search_plan(self) -> Plan:
        cur = self.current
        if cur:  # a further plan of the open generation
            rows = tuple(cur["top"]) if cur["step"] == CHECK else tuple(cur["rest"])
            return Plan(cur["designs"], *self.optimizer.asking(), rows=rows,
                        criteria=tuple(self.sur), step=cur["step"], new_generation=False,
                        record=cur["record"])  # fmt: skip
        X = self.optimizer.ask()
        n = len(X)
        if not self.sur:
            step, criteria, record = REAL, None, {"phase": REAL, "full": n, "partial": 0}
        elif self.real:
            step, criteria = PARTIAL, tuple(self.real)
            record = {"phase": PARTIAL, "full": 0, "partial": n}
        else:
            step, criteria, record = MODELED, (), {"phase": MODELED, "full": 0, "partial": 0}
        return Plan(X, *self.optimizer.asking(), criteria=criteria, step=step, record=record)

    def _search_tell(self, omc: np.ndarray, prepared: Any) -> Told:
        if not self.current:
            plan = self._search_plan()
            if plan.step == REAL:
                return self._tell_real(plan.designs, omc)
            return self._rank(plan, omc)
        if self.current["step"] == CHECK:
            return self._tell_check(omc)
        return self._tell_fallback(omc, prepared)

    def prepare(self, omc: np.ndarray) -> Callable[[], Any] | None:
        work = super().prepare(omc)
        if work is not None or self.current.get("step") != FALLBACK or not self.check["refit"]:
            return work
        cur = self.current
        O = self._fallback_omc(np.asarray(omc, dtype=float))
        X = np.vstack([np.array([p[0] for p in self.pool], dtype=float).reshape(-1, self.space.dim),
                       cur["designs"]])  # fmt: skip
        O_all = np.vstack([np.array([p[1] for p in self.pool], dtype=float).reshape(
            -1, len(self.names)), O])  # fmt: skip
        base = self.first_model
        cols = {n: j for j, n in enumerate(self.names)}
        Y = np.full((X.shape[0], len(base.omc_names)), np.nan)
        for j, n in enumerate(base.omc_names):
            if n in cols:
                Y[:, j] = O_all[:, cols[n]]
        max_rows = self.check["refit_max_rows"]

        def work() -> TrainedMetaModel:
            t0 = time.perf_counter()
            try:
                return base.refit(X, Y, cross_validate=True, max_rows=max_rows)
            finally:
                self.model_s += time.perf_counter() - t0

        return work

    def _tell_real(self, X: np.ndarray, O: np.ndarray) -> Told:
        err = self._error(O)
        self._keep_best(X, O, err)
        self._pool(X, O)
        self.optimizer.tell(fitness=err, omc=O)
        n = len(err)
        record = {"phase": REAL, "mode": REAL, "population": n, "k": 0, "full": n, "partial": 0,
                  "unchecked": 0, "surrogate_omc": 0}  # fmt: skip
        return self._close(record, fitness=err, best_error=float(np.min(err)),
                           simulated=np.ones(n, dtype=bool), errors=err)  # fmt: skip

    def _rank(self, plan: Plan, omc: np.ndarray) -> Told:
        """``partial``/``modeled`` told: the model's error of every row; the best k next."""
        X, n = plan.designs, len(plan.designs)
        O = np.full((n, len(self.names)), np.nan)
        if self.real:
            O[:, self._cols(self.real)] = omc[:, self._cols(self.real)]
        O[:, self._cols(self.sur)] = self._predict(X, self.sur)
        e_meta = self._error(O)
        k = top_k(n, self.check["top_k_frac"], self.check["min_top_k"])
        order = np.argsort(e_meta, kind="stable")
        top, rest = [int(i) for i in order[:k]], [int(i) for i in order[k:]]
        record = {**plan.record, "phase": CHECK, "top": top, "k": k}
        self.current = {"step": CHECK, "designs": X, "omc": O, "e_meta": e_meta, "top": top,
                        "rest": rest, "record": record, "partial_ok": [
                            bool(np.all(np.isfinite(O[i, self._cols(self.real)])))
                            for i in range(n)]}  # fmt: skip
        return Told(closed=False, meta_error=e_meta, meta_omc=O.copy(), record=record)

    def _tell_check(self, omc: np.ndarray) -> Told:
        cur = self.current
        X, O, e_meta, top, rest = cur["designs"], cur["omc"], cur["e_meta"], cur["top"], cur["rest"]
        si = self._cols(self.sur)
        O_real = O.copy()
        O_real[np.ix_(top, si)] = omc[:, si]
        e_top = self._error(O_real[top])
        k, n = len(top), len(X)
        tau = float(kendalltau(e_meta[top], e_top).statistic) if k >= 2 else math.nan
        if math.isfinite(tau) and tau >= self.check["tau_min"]:
            told = e_meta.copy()
            told[top] = e_top
            if rest:
                told[rest] = e_meta[rest] + max(0.0, float(e_top.max() - e_meta[rest].min()))
            self._keep_best(X[top], O_real[top], e_top)
            self._pool(X[top], O_real[top])
            self.optimizer.tell(fitness=told, omc=O_real)
            simulated = np.zeros(n, dtype=bool)
            simulated[top] = True
            errors = np.full(n, np.nan)
            errors[top] = e_top
            modeled = np.zeros(n, dtype=bool)
            modeled[rest] = [cur["partial_ok"][i] for i in rest]
            record = {**cur["record"], "mode": "surrogate", "tau": tau, "full": k,
                      "modeled": int(modeled.sum()), "population": n, "unchecked": len(rest),
                      "best_meta_error": float(e_meta.min()),
                      "surrogate_omc": len(self.sur)}  # fmt: skip
            return self._close(record, fitness=told, best_error=float(e_top.min()),
                               simulated=simulated, errors=errors, omc=O_real,
                               modeled=modeled)  # fmt: skip
        record = {**cur["record"], "phase": FALLBACK, "tau": tau, "full": n}
        self.current = {**cur, "step": FALLBACK, "omc": O_real, "record": record}
        if rest:
            return Told(closed=False, record=record)
        return self._tell_fallback(np.empty((0, len(self.names))), None)

    def _fallback_omc(self, omc: np.ndarray) -> np.ndarray:
        cur = self.current
        O_real = cur["omc"].copy()
        if cur["rest"]:
            si = self._cols(self.sur)
            O_real[np.ix_(cur["rest"], si)] = omc[:, si]
        return O_real

    def _tell_fallback(self, omc: np.ndarray, prepared: Any) -> Told:
        cur = self.current
        X, n = cur["designs"], len(cur["designs"])
        O_real = self._fallback_omc(omc)
        err = self._error(O_real)
        self._keep_best(X, O_real, err)
        self._pool(X, O_real)
        self.optimizer.tell(fitness=err, omc=O_real)
        self.fallbacks += 1
        used_sur = len(self.sur)
        refit = False
        if self.check["refit"]:
            if prepared is None:
                raise RuntimeError("tell: the refit was not prepared (see prepare)")
            self.model, refit = prepared, True
            self.refits += 1
            self._select(self.model)
        record = {**cur["record"], "mode": FALLBACK, "population": n, "unchecked": 0,
                  "best_meta_error": float(cur["e_meta"].min()), "surrogate_omc": used_sur,
                  "refit": refit}  # fmt: skip
        return self._close(record, fitness=err, best_error=float(np.min(err)),
                           simulated=np.ones(n, dtype=bool), errors=err, omc=O_real)  # fmt: skip


class SurrogateJacobianDriver(_AssistedDriver):
    """Least squares (``lsq``) with the model in the Jacobians and the simulator in every step
    (:mod:`analysis.surrogate_least_squares`, steps in the module docstring).

    Parameters (beyond :class:`_AssistedDriver`'s)
    ----------------------------------------------
    min_gain:
        Fraction of the merit a model-assisted step must remove (in [0, 1)).
    max_disagreement:
        Largest :func:`slope_disagreement` at a simulated Jacobian for the model to supply
        the next one (> 0).
    """

    kind: ClassVar[str] = "surrogate-jacobian"

    def __init__(self, strategy: str, space: DesignSpace, objective: Objective | dict, *,
                 min_gain: float = MIN_GAIN, max_disagreement: float = MAX_DISAGREEMENT,
                 **kw) -> None:  # fmt: skip
        if not 0.0 <= min_gain < 1.0:
            raise ValueError(f"min_gain: must lie in [0, 1), got {min_gain}")
        if not max_disagreement > 0.0:
            raise ValueError(f"max_disagreement: must be > 0, got {max_disagreement}")
        self.rules = {"min_gain": float(min_gain), "max_disagreement": float(max_disagreement),
                      "model_rows": False, "simulate_next": False}  # fmt: skip
        super().__init__(strategy, space, objective, **kw)
        if self.stage != DOE:
            self._start()

    def _optimizer_settings(self, fit: dict | None, model) -> dict:
        n = int(fit["doe_size"]) if fit is not None else len(model.X)
        return {**self.settings, "init_samples": n}

    def _extra_state(self) -> dict:
        return {"rules": self.rules}

    def _restore_extra(self, state: dict) -> None:
        self.rules = state["rules"]

    def _start(self) -> None:
        """The DoE is generation 0 (its best design the first centre)."""
        opt = self.optimizer
        opt.use_initial_designs(self.doe_x)
        opt.ask()
        opt.tell(omc=self.doe_y)
        if self.external:
            self._keep_best(self.doe_x, self.doe_y, self._error(self.doe_y))

    def _modelled(self) -> bool:
        return (self.optimizer.phase == "jacobian" and bool(self.sur)
                and not self.rules["simulate_next"])  # fmt: skip

    def _search_plan(self) -> Plan:
        opt = self.optimizer
        X = opt.ask()
        n = len(X)
        if self._modelled():
            step = PARTIAL if self.real else MODELED
            record = {"phase": step, "full": 0, "partial": n if self.real else 0}
            return Plan(X, *opt.asking(), criteria=tuple(self.real), step=step, record=record)
        step = JACOBIAN if opt.phase == "jacobian" and self.sur else REAL
        return Plan(X, *opt.asking(), step=step, record={"phase": step, "full": n, "partial": 0})

    def _search_tell(self, omc: np.ndarray, prepared: Any) -> Told:
        opt, rules = self.optimizer, self.rules
        plan = self._search_plan()
        X, n = plan.designs, len(plan.designs)
        base = {**plan.record, "population": n, "surrogate_omc": len(self.sur)}
        if plan.step in (PARTIAL, MODELED):
            O = np.full((n, len(self.names)), np.nan)
            ri = self._cols(self.real)
            O[:, ri] = omc[:, ri]
            t0 = time.perf_counter()
            O[:, self._cols(self.sur)] = modelled_omc(self.model, opt, X, self.names, self.sur)
            self.model_s += time.perf_counter() - t0
            fitness = np.full(n, opt.best_error)  # no modelled row is a best
            e_meta = self._error(O)
            opt.tell(fitness=fitness, omc=O)
            rules["model_rows"] = True
            modeled = np.array([bool(np.all(np.isfinite(O[i, ri]))) for i in range(n)])
            record = {**base, "mode": "jacobian-model", "modeled": int(modeled.sum())}
            return self._close(record, fitness=fitness, best_error=float(fitness.min()),
                               simulated=np.zeros(n, dtype=bool), errors=np.full(n, np.nan),
                               modeled=modeled, meta_error=e_meta, meta_omc=O)  # fmt: skip
        phase = opt.phase
        merit = opt.centre_merit() if phase == "step" else math.nan
        centre = opt.centre() if phase == "jacobian" and self.sur else None
        err = self._error(omc)
        self._keep_best(X, omc, err)
        opt.tell(fitness=err, omc=omc)
        record = {**base, "mode": REAL}
        if phase == "jacobian":
            rules["model_rows"] = False
            record["mode"] = "jacobian-real"
            if centre is not None:  # measure the model's slope against the simulated one
                t0 = time.perf_counter()
                d = slope_disagreement(self.model, objective_of(self.objective), X, omc,
                                       *centre, self.sur)  # fmt: skip
                self.model_s += time.perf_counter() - t0
                rules["simulate_next"] = not d <= rules["max_disagreement"]
                record["disagreement"] = d if math.isfinite(d) else None
        elif phase == "step" and rules["model_rows"] and not opt.done:
            gain = step_gain(opt, merit)
            if gain < rules["min_gain"]:  # the model's slope fell short
                rules["simulate_next"] = True
                record.update(mode=FALLBACK, gain=gain)
                self.fallbacks += 1
                if opt.step_failed:
                    opt.refresh_jacobian()
        return self._close(record, fitness=err, best_error=float(np.min(err)),
                           simulated=np.ones(n, dtype=bool), errors=err)  # fmt: skip


#: Driver kinds of this module (for :func:`analysis.drivers.driver_from_state`).
ASSISTED_DRIVERS = {d.kind: d for d in (SurrogateRankingDriver, SurrogateJacobianDriver)}
