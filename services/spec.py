"""The job spec: what an engineer submits, validated against the CV, OMC and maneuver catalogues.

A spec is checked in two steps so that every error names its field:

1. :class:`JobSpec` (pydantic): structure, finite numbers, catalogue names, bounds, weights,
   optimizer settings (by building the optimizer once), and the server's cost cap.
2. :func:`resolve_spec` (needs the database for ``tire_id``): parses ``.tir`` texts, checks
   that the CVs are realisable in the base tire's MF version, and freezes everything the
   simulation needs into an :class:`EvaluationContext`-compatible dict (``Job.context``).

Units: CV bounds in catalogue (SI) units; OMC target values and ranges in SI (the OMC
catalogue's ``unit``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    field_validator,
    model_serializer,
    model_validator,
)

from ga.base import RANGE_FLOOR_RESOLUTIONS, DesignSpace, SettingsError
from ga.factory import (
    STRATEGIES,
    largest_generation,
    make_optimizer,
    strategy_class,
    surrogate_assist,
    validated_settings,
)
from services.config import get_settings
from services.context import JobContext, TireRecord
from sim.axle_designs import axle_columns, axle_label
from sim.maneuvers.catalogue import (
    DEFAULT_MANEUVERS,
    MANEUVERS,
    ManeuverSettings,
    maneuver_settings,
    steps_per_design,
)
from sim.omc import get_omc, omc_names
from sim.omc.resolution import resolutions_at
from sim.tire.cv_catalogue import get_cv, tire_size
from sim.tire.tir_io import TirError, parse_tir
from sim.vehicle.parameters import vehicle_parameters

#: The server-side cap on the number of design variables and targets of one job.
MAX_DESIGN_VARIABLES = 60
MAX_TARGETS = 200
MAX_TIR_CHARS = 1_000_000


class SpecError(ValueError):
    """A spec error with the dotted ``field`` it concerns (HTTP 422 / CLI exit 2)."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


def _exactly_one_of_schema(schema: dict) -> None:
    """JSON Schema of :class:`TireRef`: exactly one of the two keys, as a string."""
    for key in ("tire_id", "tir"):
        prop = schema["properties"][key]
        prop.pop("anyOf", None)
        prop.pop("default", None)
        prop["type"] = "string"
    schema["properties"]["tire_id"]["maxLength"] = 64
    schema["properties"]["tir"]["maxLength"] = MAX_TIR_CHARS
    schema["oneOf"] = [{"required": ["tire_id"]}, {"required": ["tir"]}]


class TireRef(_Strict):
    """A tire: an uploaded one (``tire_id``) or the text of a ``.tir`` file (``tir``):
    exactly one of the two keys (an explicit null counts as given)."""

    model_config = ConfigDict(json_schema_extra=_exactly_one_of_schema)

    tire_id: str | None = Field(default=None, max_length=64)
    tir: str | None = Field(default=None, max_length=MAX_TIR_CHARS)

    @model_validator(mode="after")
    def _one_of(self) -> TireRef:
        given = [k for k in ("tire_id", "tir") if k in self.model_fields_set]
        if len(given) != 1:
            raise ValueError("give exactly one of 'tire_id' or 'tir'")
        if getattr(self, given[0]) is None:
            raise ValueError(f"{given[0]}: must be a string, not null")
        return self

    @model_serializer(mode="wrap")
    def _only_the_given_key(self, handler):
        """Dumped with the one key given (so a stored spec validates again)."""
        return {k: v for k, v in handler(self).items() if v is not None}


class ManeuverRef(_Strict):
    """A catalogue maneuver with optional settings (field names as in ``docs/maneuvers.md``).

    ``settings`` is stored as validated: the given fields only, with their validated values
    (a number sent as a string is stored as the number).
    """

    name: str = Field(
        max_length=64, json_schema_extra={"enum": list(MANEUVERS)},
        description="A catalogue maneuver (an unknown name is a 422 listing the known ones)",
    )  # fmt: skip
    settings: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _known(self) -> ManeuverRef:
        try:
            valid = maneuver_settings(self.name, self.settings)
        except ValueError as exc:  # "maneuver NAME: field F: msg" -> "settings.F: msg"
            msg = str(exc).removeprefix(f"maneuver {self.name}: ")
            where = "settings." if msg.startswith("field ") else "settings: "
            raise ValueError(where + msg.removeprefix("field ")) from None
        self.settings = valid.model_dump(mode="json", exclude_unset=True)
        return self

    def validated(self) -> ManeuverSettings:
        """The maneuver's settings model."""
        return maneuver_settings(self.name, self.settings)


class Target(_Strict):
    """One criterion: target value (SI), weight ≥ 0 and optionally its range (> 0, SI)."""

    omc: str = Field(max_length=64)
    value: float
    weight: float = Field(default=1.0, ge=0)
    range: float | None = Field(default=None, gt=0)

    @field_validator("omc")
    @classmethod
    def _known(cls, v: str) -> str:
        return get_omc(v).name


class TargetsFromTire(_Strict):
    """Targets = the simulated OMC of ``tire`` (the validation workflow)."""

    tire: TireRef
    omc: list[str] | None = Field(default=None, max_length=MAX_TARGETS)
    weights: dict[str, Annotated[float, Field(ge=0)]] | None = None

    @field_validator("omc")
    @classmethod
    def _known(cls, v: list[str] | None) -> list[str] | None:
        return None if v is None else [get_omc(n).name for n in v]


class DesignVariable(_Strict):
    """A CV varied within ``[lb, ub]`` (catalogue units; default bounds if omitted), on the
    tire of all four wheels (``axle="both"``) or of one axle only (:mod:`sim.axle_designs`)."""

    cv: str = Field(max_length=64)
    lb: float | None = None
    ub: float | None = None

    @field_validator("cv")
    @classmethod
    def _known_cv(cls, v: str) -> str:
        return get_cv(v).name

    axle: Literal["both", "front", "rear"] = Field(
        "both",
        description="Which tire the CV belongs to: 'both' (all four wheels) or one axle's. "
        "A job with any 'front'/'rear' variable mounts a front and a rear tire.",
    )

    @property
    def label(self) -> str:
        """The variable's name in the job's context, results and OMC-free outputs:
        the CV, or ``"<cv>@front"`` / ``"<cv>@rear"``."""
        return axle_label(self.cv, self.axle)

    @model_validator(mode="after")
    def _bounds(self) -> DesignVariable:
        """Given bounds must be ordered and physical; omitted ones stay ``None`` until the
        base tire is known (:meth:`bounds_for`: the catalogue's, scaled to its size)."""
        cv = get_cv(self.cv)
        for side, v in (("lb", self.lb), ("ub", self.ub)):
            if v is not None and not cv.physical_lb <= v <= cv.physical_ub:
                raise ValueError(
                    f"{self.cv}: {side} {v:g} leaves the physical range "
                    f"[{cv.physical_lb:g}, {cv.physical_ub:g}] {cv.unit}"
                )
        if self.lb is not None and self.ub is not None and not self.lb < self.ub:
            raise ValueError(f"{self.cv}: lb must be < ub (got lb={self.lb:g}, ub={self.ub:g})")
        return self

    def bounds_for(self, base: dict | None) -> tuple[float, float]:
        """``(lb, ub)``: the given ones, the omitted ones the catalogue's default for the
        ``base`` tire's parameters (FNOMIN, UNLOADED_RADIUS; ``None``: the reference size).
        Raises ValueError naming the CV if a given bound and a default one cross."""

        dlb, dub = get_cv(self.cv).bounds_for(*tire_size(base))
        lb = dlb if self.lb is None else self.lb
        ub = dub if self.ub is None else self.ub
        if not lb < ub:
            which = "the given lb" if self.lb is not None else "the given ub"
            raise ValueError(f"{self.cv}: lb must be < ub (got lb={lb:g}, ub={ub:g}; {which} "
                             "crosses the default bound for this tire's size)")  # fmt: skip
        return float(lb), float(ub)


class GateSpec(_Strict):
    """Thresholds of the meta-model's quality gate (:class:`analysis.metamodel.QualityGate`;
    its docstring justifies the defaults). All must hold for an OMC to be modelled."""

    min_r: float = Field(default=0.99, ge=0, le=1, description="Pearson R of predicted vs actual")
    min_r2: float = Field(default=0.98, ge=0, le=1, description="R² of the predictions as they are")
    max_nrmse: float = Field(default=0.03, gt=0, le=1, description="RMSE / the OMC's range")
    slope_min: float = Field(default=0.95, gt=0, le=1)
    slope_max: float = Field(default=1.05, ge=1, le=10)
    max_abs_intercept_frac: float = Field(default=0.03, ge=0, le=1)
    min_samples: int = Field(default=16, ge=4, le=100_000)
    max_missing_frac: float = Field(default=0.1, ge=0, le=1)

    def gate_fields(self) -> dict:
        """The :class:`analysis.metamodel.QualityGate` keywords (JSON: ``slope`` a pair)."""
        d = self.model_dump()
        slope = [d.pop("slope_min"), d.pop("slope_max")]
        return {**d, "slope": slope}

    def quality_gate(self):
        # deferred: start-up: scikit-learn loads only when a meta-model is fitted
        from analysis.metamodel import QualityGate

        fields = self.gate_fields()
        return QualityGate(**{**fields, "slope": tuple(fields["slope"])})


class SurrogateSpec(_Strict):
    """Surrogate-assisted optimization (:mod:`analysis.drivers.surrogate`).

    Generation 0 simulates a Sobol' DoE of ``doe_size`` designs; one ``model`` per OMC is
    trained on it and ``folds``-fold cross-validated, and the quality gate
    (:class:`analysis.metamodel.QualityGate`) picks the OMC it may stand in for. Every later
    generation is ranked with the model; its best ``max(min_top_k, ⌈top_k_frac·n⌉)`` are
    simulated, and if Kendall's τ between their model and real errors is below ``tau_min`` the
    whole generation is simulated (fallback).
    """

    model: Literal["gp", "mlp"] = Field(default="gp", description="the regressor per OMC")
    doe_size: int = Field(default=128, ge=16, le=4096, description="designs of the training DoE")
    folds: int = Field(default=5, ge=2, le=20, description="cross-validation folds of the gate")
    top_k_frac: float = Field(default=0.25, gt=0, le=1,
                              description="share of each generation re-simulated")  # fmt: skip
    min_top_k: int = Field(default=6, ge=2, le=1000, description="at least this many re-simulated")
    tau_min: float = Field(default=0.85, ge=-1, le=1, description="Kendall-τ fallback threshold")
    gate: GateSpec = Field(default_factory=GateSpec)


def strategy_catalogue() -> list[tuple[str, str, type]]:
    """Every registered strategy (:data:`ga.factory.REGISTRY`, in its order) with its title
    and settings model: what the catalogue lists."""
    return [(s, strategy_class(s).title, strategy_class(s).settings_type) for s in STRATEGIES]


def default_max_generations(strategy: str | None) -> int:
    """``max_generations`` of ``strategy``'s settings when a job does not set it (a spec
    stored without a strategy has the default one)."""
    return int(validated_settings(strategy or STRATEGIES[0], {}).max_generations)


class OptimizerSpec(_Strict):
    """``strategy`` and its settings (:mod:`ga.factory`; GA names as in ``ga.settings``):
    ``auto`` (the default: a global phase handing over to multi-start least squares,
    :mod:`ga.auto`, ADR 0019), ``ga+lsq`` (the method's GA, then least squares), ``ga`` (the
    method's GA alone), ``cmaes``, ``de``, ``lsq``. ``surrogate`` switches on the
    meta-model-assisted loop (:class:`SurrogateSpec`) of a single strategy: with a
    population strategy the meta-model ranks each generation, with ``lsq`` it supplies the
    Jacobian rows of the criteria it is trusted with (the DoE then starts the run)."""

    strategy: Literal[STRATEGIES] = STRATEGIES[0]  # type: ignore[valid-type]
    settings: dict[str, Any] = Field(default_factory=dict)
    surrogate: SurrogateSpec | None = None


#: Job kinds: an optimization, or an analysis of the design space (a *study*).
JOB_KINDS = ("optimize", "sensitivity", "correlation", "metamodel")
STUDY_KINDS = ("sensitivity", "correlation", "metamodel")


class StudySpec(_Strict):
    """Settings of an analysis job (``kind`` ``sensitivity``, ``correlation`` or
    ``metamodel``).

    ``sensitivity``: Sobol first-order and total indices of every OMC with respect to the
    design variables within their bounds, from a Saltelli sample of ``n·(d + 2)`` designs
    (:func:`analysis.sensitivity.sobol_analysis`; ``n`` a power of 2) with bootstrap
    intervals. ``correlation``: Pearson and Spearman matrices of the OMC over ``n`` Sobol
    designs and a suggested minimal independent set (|r| > ``threshold`` pairs thinned).
    ``metamodel``: one ``model`` (MLP or Gaussian process) per OMC trained on ``n`` Sobol
    designs, its ``folds``-fold figures (the method's Table VIII) and the quality gate's
    verdict per OMC (:func:`analysis.metamodel.fit_metamodel`).
    """

    n: int = Field(default=64, ge=2, le=65536, description="Base sample size")
    omc: list[str] | None = Field(
        default=None, max_length=MAX_TARGETS, description="OMC analysed (default: all)"
    )
    n_bootstrap: int = Field(default=200, ge=2, le=10_000)
    conf: float = Field(default=0.95, gt=0, lt=1)
    threshold: float = Field(default=0.9, ge=0, le=1)
    model: Literal["mlp", "gp"] = Field(default="mlp", description="metamodel: the regressor")
    folds: int = Field(default=5, ge=2, le=20, description="metamodel: cross-validation folds")

    @field_validator("omc")
    @classmethod
    def _known(cls, v: list[str] | None) -> list[str] | None:
        return None if v is None else [get_omc(n).name for n in v]


class JobSpec(_Strict):
    """A job: base tire, vehicle, maneuvers, targets, design variables, optimizer, seed.

    ``kind`` ``optimize`` (default) searches CVs for the targets; ``sensitivity`` and
    ``correlation`` are studies (:class:`StudySpec`): no targets and no optimizer, one
    generation of sample designs through the same coordinator and executors, the analysis
    in the result's ``analysis``.
    """

    kind: Literal["optimize", "sensitivity", "correlation", "metamodel"] = "optimize"
    study: StudySpec | None = None

    name: str | None = Field(default=None, max_length=200)
    base_tire: TireRef
    vehicle: dict[str, Any] | Literal["default"] = "default"
    maneuvers: list[ManeuverRef] = Field(
        default_factory=lambda: [ManeuverRef(name=n) for n in DEFAULT_MANEUVERS],
        min_length=1,
        max_length=8,
    )
    targets: list[Target] | None = Field(default=None, min_length=1, max_length=MAX_TARGETS)
    targets_from_tire: TargetsFromTire | None = None
    design_variables: list[DesignVariable] = Field(min_length=1, max_length=MAX_DESIGN_VARIABLES)
    optimizer: OptimizerSpec = Field(default_factory=OptimizerSpec)
    seed: int = Field(default=0, ge=0, le=2**31 - 1)

    @field_validator("vehicle")
    @classmethod
    def _vehicle(cls, v: dict | str) -> dict | str:
        """Validated and stored as validated (the given fields, their validated values)."""
        if isinstance(v, dict):
            return vehicle_parameters(v).model_dump(mode="json", exclude_unset=True)
        return v

    @model_validator(mode="after")
    def _consistent(self) -> JobSpec:
        names = [m.name for m in self.maneuvers]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"maneuvers: listed more than once: {', '.join(dup)}")
        if self.kind in STUDY_KINDS:
            return self._consistent_study(names)
        if self.study is not None:
            raise ValueError("study: only for kind 'sensitivity', 'correlation' or 'metamodel'")
        if (self.targets is None) == (self.targets_from_tire is None):
            raise ValueError("give exactly one of 'targets' or 'targets_from_tire'")
        for t in self.targets or []:
            if get_omc(t.omc).maneuver not in names:
                raise ValueError(
                    f"targets: '{t.omc}' needs maneuver '{get_omc(t.omc).maneuver}' in 'maneuvers'"
                )
        if self.targets is not None:
            seen = [t.omc for t in self.targets]
            dup = sorted({n for n in seen if seen.count(n) > 1})
            if dup:
                raise ValueError(f"targets: listed more than once: {', '.join(dup)}")
            if not any(t.weight > 0 for t in self.targets):
                raise ValueError("targets: at least one weight must be > 0")
        if self.targets_from_tire is not None:
            tft = self.targets_from_tire
            for n in tft.omc or []:
                if get_omc(n).maneuver not in names:
                    raise ValueError(
                        f"targets_from_tire.omc: '{n}' needs maneuver "
                        f"'{get_omc(n).maneuver}' in 'maneuvers'"
                    )
            chosen = self.target_omc_names()
            for n in tft.weights or {}:
                if get_omc(n).name not in chosen:
                    raise ValueError(f"targets_from_tire.weights: '{n}' is not a target OMC")
        self._check_design_labels()
        self.check_optimizer()
        return self

    def _consistent_study(self, names: list[str]) -> JobSpec:
        if self.optimizer.surrogate is not None:
            raise ValueError("optimizer.surrogate: only for kind 'optimize'")
        for i, d in enumerate(self.design_variables):
            if d.axle != "both":
                raise ValueError(
                    f"design_variables[{i}].axle: per-axle designs are for kind 'optimize' "
                    f"only (got '{d.axle}', kind {self.kind})"
                )
        if self.targets is not None or self.targets_from_tire is not None:
            raise ValueError(f"kind '{self.kind}': a study takes no 'targets' or "
                             "'targets_from_tire'")  # fmt: skip
        if self.study is None:
            self.study = StudySpec()
        for n in self.study.omc or []:
            if get_omc(n).maneuver not in names:
                raise ValueError(
                    f"study.omc: '{n}' needs maneuver '{get_omc(n).maneuver}' in 'maneuvers'"
                )
        self._check_design_labels()
        n = self.study.n
        if self.kind == "sensitivity" and n & (n - 1):
            raise ValueError(f"study.n: must be a power of 2 for a sensitivity study (got {n})")
        self._check_cost_of(self.study_size(), "study.n", "designs")
        return self

    def _check_design_labels(self) -> None:
        labels = self.design_labels()
        dup = sorted({n for n in labels if labels.count(n) > 1})
        if dup:
            raise ValueError(f"design_variables: listed more than once: {', '.join(dup)}")
        axle_columns(labels)  # a CV on 'both' and on one axle: named

    def design_labels(self) -> list[str]:
        """The design variables' labels (:attr:`DesignVariable.label`), in order."""
        return [d.label for d in self.design_variables]

    def study_size(self) -> int:
        """Designs a study simulates: ``n (d + 2)`` (sensitivity) or ``n`` (the others)."""
        assert self.study is not None
        d = len(self.design_variables)
        return self.study.n * (d + 2) if self.kind == "sensitivity" else self.study.n

    # derived ------------------------------------------------------------------------------
    def maneuver_names(self) -> list[str]:
        return [m.name for m in self.maneuvers]

    def target_omc_names(self) -> list[str]:
        """The OMC the objective compares (a study: analyses), in objective order."""
        if self.kind in STUDY_KINDS:
            assert self.study is not None
            return list(self.study.omc) if self.study.omc else omc_names(self.maneuver_names())
        if self.targets is not None:
            return [t.omc for t in self.targets]
        tft = self.targets_from_tire
        assert tft is not None
        return list(tft.omc) if tft.omc is not None else omc_names(self.maneuver_names())

    def design_space(self, base: dict | None = None) -> DesignSpace:
        """The design box: given bounds, the others the defaults for the ``base`` tire's
        parameters (``None``: the catalogue's reference size)."""
        pairs = [d.bounds_for(base) for d in self.design_variables]
        return DesignSpace.from_bounds(
            self.design_labels(), [p[0] for p in pairs], [p[1] for p in pairs]
        )

    def check_optimizer(self) -> None:
        """Validate the optimizer's settings, cap the job's cost on the validated values,
        then build the optimizer once (bad settings raise naming the setting).

        The settings are stored as validated (the given fields, their values coerced): a
        population sent as the string ``"2000"`` counts, and is stored, as 2000.
        """
        strategy = self.optimizer.strategy
        if self.optimizer.surrogate is not None and surrogate_assist(strategy) is None:
            able = ", ".join(s for s in STRATEGIES if surrogate_assist(s) is not None)
            raise ValueError(f"optimizer.surrogate: not with strategy '{strategy}'; choose "
                             f"one of {able}")  # fmt: skip
        try:
            settings = validated_settings(strategy, self.optimizer.settings)
        except SettingsError as exc:
            raise ValueError(f"optimizer.{exc}") from None
        self.optimizer.settings = settings.model_dump(mode="json", exclude_unset=True)
        self._check_cost(settings)
        try:
            make_optimizer(strategy, self.design_space(), None, settings, 0)
        except SettingsError as exc:
            raise ValueError(f"optimizer.settings: {exc}") from None

    def _check_cost(self, settings) -> None:
        """The server's caps (:class:`services.config.Settings`) on what the job may simulate:
        designs × maneuvers (``max_job_cost``) and designs × integration steps
        (``max_job_steps``), designs = largest generation × ``max_generations`` (+ the DoE)."""
        d = len(self.design_variables)
        pop = largest_generation(self.optimizer.strategy, settings, d)
        field = "optimizer.settings." + next(
            (k for k in ("pop0", "popsize", "init_samples") if k in self.optimizer.settings),
            "max_generations",
        )  # fmt: skip
        self._check_cost_of(pop * settings.max_generations, field,
                            "population × generations")  # fmt: skip
        sur = self.optimizer.surrogate
        if sur is not None:
            self._check_cost_of(pop * settings.max_generations + sur.doe_size,
                                "optimizer.surrogate.doe_size",
                                "population × generations + the DoE's")  # fmt: skip

    def steps_per_design(self) -> int:
        """Integration steps of one design through the job's maneuvers, the calibration ramp
        steers included (an upper bound: :func:`sim.maneuvers.catalogue.steps_per_design`)."""

        return steps_per_design([m.validated() for m in self.maneuvers])

    def _check_cost_of(self, designs: int, field: str, what: str) -> None:
        caps = get_settings()
        runs = designs * len(self.maneuvers)
        if runs > caps.max_job_cost:
            raise ValueError(
                f"{field}: {what} × maneuvers = {runs:.4g} maneuver runs exceeds the server's "
                f"cap of {caps.max_job_cost}"
            )
        steps = designs * self.steps_per_design()
        if steps > caps.max_job_steps:
            raise ValueError(
                f"{field}: {what} × integration steps = {steps:.4g} exceeds the server's cap "
                f"of {caps.max_job_steps:.4g} (steps = simulated time / dt_s of each maneuver)"
            )


def parse_tire_text(field: str, text: str) -> dict:
    """``{'parameters', 'version', 'tir'}`` of a ``.tir`` text; SpecError naming the line."""
    try:
        tir = parse_tir(text)
    except TirError as exc:
        raise SpecError(field, str(exc)) from None
    return {"parameters": dict(tir.params), "version": tir.version, "tir": text}


TireLookup = Callable[[str], dict | None]
"""``tire_id -> {'parameters', 'version', 'tir', 'name'}`` of the caller's tire, or None."""


def _resolve_tire(field: str, ref: TireRef, lookup: TireLookup) -> dict:
    if ref.tire_id is not None:
        found = lookup(ref.tire_id)
        if found is None:
            raise SpecError(f"{field}.tire_id", f"unknown tire '{ref.tire_id}'")
        return found
    assert ref.tir is not None
    return parse_tire_text(f"{field}.tir", ref.tir)


def resolve_spec(spec: JobSpec, lookup: TireLookup) -> dict:
    """The job's evaluation context (:class:`services.context.JobContext`) in its stored
    JSON form (``Job.context``); readers use :meth:`JobContext.from_stored`.

    Raises
    ------
    SpecError
        Unknown tire id, unparsable ``.tir`` text (the message names the line), or a CV not
        realisable in the base tire's MF version.
    """
    base = _resolve_tire("base_tire", spec.base_tire, lookup)
    target_tire = None
    if spec.targets_from_tire is not None:
        target_tire = _resolve_tire("targets_from_tire.tire", spec.targets_from_tire.tire, lookup)
    for i, d in enumerate(spec.design_variables):
        cv = get_cv(d.cv)
        if not cv.realisable(base["version"]):
            raise SpecError(
                f"design_variables[{i}].cv",
                f"'{d.cv}' is not realisable in MF {base['version']} (the base tire's version)",
            )
    bounds = []
    for i, d in enumerate(spec.design_variables):
        try:
            bounds.append(d.bounds_for(base["parameters"]))
        except ValueError as exc:
            raise SpecError(f"design_variables[{i}]", str(exc)) from None
    vehicle = vehicle_parameters(spec.vehicle)

    def record(t: dict) -> TireRecord:
        return TireRecord(t["parameters"], t["version"], t["tir"])

    sur = spec.optimizer.surrogate
    return JobContext(
        base_tire=record(base), target_tire=None if target_tire is None else record(target_tire),
        vehicle=vehicle.model_dump(mode="json"),
        maneuvers=[(m.name, dict(m.settings)) for m in spec.maneuvers],
        omc=spec.target_omc_names(), cv_names=spec.design_labels(),
        lb=[b[0] for b in bounds], ub=[b[1] for b in bounds],
        surrogate=None if sur is None else sur.model_dump(mode="json"),
    ).stored()  # fmt: skip


def objective_from_spec(
    spec: JobSpec, target_values: list[float] | None = None, names: list[str] | None = None
) -> dict:
    """The objective as ``ga.base.Objective.to_dict`` data (ranges None unless all given).

    ``given_ranges`` keeps the user's ranges (None where not given): the others are measured
    on generation 0 (:func:`services.objective.complete_ranges`).

    ``target_values``: the simulated OMC of the target tire (``targets_from_tire``) for the
    criteria ``names`` (default :meth:`JobSpec.target_omc_names`).
    """
    if spec.kind in STUDY_KINDS:  # no objective (errors stay None until the study sets 0)
        names = spec.target_omc_names()
        k = len(names)
        return {"targets": [0.0] * k, "weights": [1.0] * k, "ranges": None,
                "given_ranges": [None] * k, "names": names, "study": True}  # fmt: skip
    if spec.targets is not None:
        ranges = [t.range for t in spec.targets]
        data = {
            "targets": [t.value for t in spec.targets],
            "weights": [t.weight for t in spec.targets],
            "ranges": None if any(r is None for r in ranges) else ranges,
            "given_ranges": ranges,
            "names": [t.omc for t in spec.targets],
        }
    else:
        assert spec.targets_from_tire is not None and target_values is not None
        names = list(names) if names is not None else spec.target_omc_names()
        w = spec.targets_from_tire.weights or {}
        data = {
            "targets": list(target_values),
            "weights": [float(w.get(n, 1.0)) for n in names],
            "ranges": None,
            "given_ranges": [None] * len(names),
            "names": names,
        }
    return {**data, **normalisation_of(data["names"], data["targets"])}


def normalisation_of(names: list[str], targets: list[float]) -> dict:
    """The objective's resolution-based normalisation (ADR 0018): each criterion's resolution
    at its target (:mod:`sim.omc.resolution`), the range floor ``k``, and each criterion's
    maneuver (a dropped criterion's weight goes to the rest of its maneuver)."""

    return {"resolutions": resolutions_at(names, targets).tolist(),
            "range_floor": RANGE_FLOOR_RESOLUTIONS,
            "groups": [get_omc(n).maneuver for n in names]}  # fmt: skip
