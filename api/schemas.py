"""Response models of the API (request bodies are :mod:`services.spec` models)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from services.spec import ManeuverRef, TireRef
from services.states import JobStatus


class ErrorMessage(BaseModel):
    """Every 4xx except request validation (422): ``{"detail": "<what is wrong>"}``."""

    detail: str


class HealthStatus(BaseModel):
    """``/healthz`` and ``/readyz``: ``ok`` / ``ready`` / ``unavailable`` (with the reason)."""

    status: str
    detail: str | None = Field(default=None, description="Why not ready (exception type)")


class JobSummary(BaseModel):
    id: str
    name: str | None
    status: JobStatus
    seed: int
    version: int
    evaluations: int
    generations: int = Field(description="Generations told so far")
    max_generations: int = Field(description="Generation cap of the job (its progress scale)")
    best_error: float | None = Field(description="Best Err so far [%]")
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


class JobOut(JobSummary):
    spec: dict[str, Any] | None = Field(
        None,
        description="The submitted spec as validated: only with ?include=spec (it holds "
        "the tires' .tir texts), and in the response of POST /v1/jobs",
    )
    error_message: str | None
    omc: list[str] = Field(description="OMC names of the objective, in order")
    design_variables: list[str]


class GenerationOut(BaseModel):
    number: int
    status: str
    size: int
    best_error: float | None
    median_error: float | None
    mutation_rate: float | None
    created_at: datetime
    evaluated_at: datetime | None
    surrogate: dict[str, Any] | None = Field(
        None,
        description="Surrogate-assisted jobs: the generation's phase (doe, partial, check, "
        "fallback, real), its mode once told (surrogate or fallback), Kendall τ, designs "
        "simulated in full/partially and only modelled, and the re-simulated rows' indices",
    )
    phase: str | None = Field(
        None,
        description="Composite strategies (auto, ga+lsq): the phase that asked the "
        "generation: start (Sobol' sample), global (CMA-ES or the GA) or local (least squares)",
    )
    lsq_start: int | None = Field(
        None, description="Local phase: the least-squares start (0 = the best earlier design)"
    )


class IndividualOut(BaseModel):
    id: int
    generation: int
    index: int
    status: str
    cvs: dict[str, float]
    omc: list[float | None] | None
    error: float | None
    reason: str | None
    attempt: int
    eval_s: float | None
    scope: str | None = Field(
        None,
        description="The criteria subset the row was last evaluated for, as the job's driver "
        "named it (a meta-model-assisted job: 'partial' = the real OMC only, 'check'/"
        "'fallback' = the rest of them); None: every OMC",
    )
    meta_error: float | None = Field(
        None, description="Surrogate jobs: the error the meta-model ranked this design by [%]"
    )


class EventOut(BaseModel):
    seq: int
    kind: str
    payload: dict[str, Any]
    created_at: datetime


class OMCRow(BaseModel):
    omc: str
    target: float
    value: float | None
    error: float | None = Field(description="This criterion's term of Err [%]")
    weight: float
    range: float
    resolution: float | None = Field(
        None, description="The smallest difference that matters (sim.omc.resolution), SI"
    )
    deviation_resolutions: float | None = Field(
        None, description="|value − target| / resolution: comparable across runs"
    )
    dropped: bool = Field(
        False, description="Dropped on generation 0: its spread was below its resolution"
    )


class ResultOut(BaseModel):
    status: str
    best_error: float | None
    stop_reason: str | None
    generations: int
    evaluations: int
    wall_s: float
    cvs: dict[str, float]
    omc_table: list[OMCRow]
    best_individual: dict[str, int] | None
    mf_parameters: dict[str, float] = Field(
        description="MF parameters changed from the base (a per-axle design: the front tire's)"
    )
    mf_parameters_by_axle: dict[str, dict[str, float]] | None = Field(
        None,
        description="Per-axle designs only: the changed MF parameters of the 'front' and the "
        "'rear' tire",
    )
    kind: str = Field(
        "optimize", description="Job kind: optimize, sensitivity, correlation or metamodel"
    )
    analysis: dict[str, Any] | None = Field(
        None, description="A study's analysis (Sobol indices, or correlation matrices)"
    )
    surrogate: dict[str, Any] | None = Field(
        None,
        description="Surrogate-assisted jobs: OMC split, gate figures, simulation counts, "
        "per-generation checks, and the best design's actual and meta-model error",
    )
    normalisation: dict[str, Any] | None = Field(
        None,
        description="How Err was normalised: method, range floor k (range = max(generation-0 "
        "spread, k · resolution)), the criteria dropped with their spread, and the mean "
        "deviation in resolutions",
    )


class TireUpload(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str = Field(min_length=1, max_length=200)
    tir: str = Field(min_length=1, max_length=1_000_000, description="Text of the .tir file")


class TireSummary(BaseModel):
    id: str
    name: str
    mf_version: str
    created_at: datetime


class TireOut(TireSummary):
    parameters: dict[str, float]
    warnings: list[str] = Field(
        default_factory=list,
        description="Dialect rules applied when reading the file (e.g. FITTYP inferred from "
        "PROPERTY_FILE_FORMAT = 'PAC2002'), one line each",
    )


class CVValue(BaseModel):
    name: str
    value: float | None
    unit: str


class SimulationRequest(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    tires: list[TireRef] = Field(min_length=1, max_length=16)
    vehicle: dict[str, Any] | str = "default"
    maneuvers: list[ManeuverRef] = Field(min_length=1, max_length=8)
    omc: list[str] | None = Field(default=None, max_length=200)


class SimulationOut(BaseModel):
    omc: list[str]
    values: list[list[float | None]] = Field(description="One row per tire, SI units")
    status: list[str]
    reasons: list[str]


class CVEntry(BaseModel):
    name: str
    symbol: str
    unit: str
    group: str
    description: str
    default_bounds: list[float] = Field(
        description="Default bounds at the reference size (FNOMIN 6752 N, R0 0.3936 m); a "
        "job's defaults are these scaled to its base tire by bounds_scale"
    )
    bounds_scale: str = Field(
        "",
        description="How the default bounds follow the base tire: '' (dimensionless, the "
        "same), 'load' (× FNOMIN/6752 N), 'radius' (× R0/0.3936 m), 'moment' (both), "
        "'vertical' (load over radius)",
    )
    physical_bounds: list[float | None] = Field(
        description="Bounds a design variable may not leave (null: unbounded on that side)"
    )


class SettingEntry(BaseModel):
    name: str
    type: str = Field(description="JSON type: integer, number, boolean or string")
    default: Any
    minimum: float | None = Field(default=None, description="Inclusive lower limit")
    maximum: float | None = Field(default=None, description="Inclusive upper limit")
    exclusive_minimum: float | None = None
    exclusive_maximum: float | None = None
    choices: list[Any] | None = Field(default=None, description="Allowed values (strings)")
    description: str


class OptimizerEntry(BaseModel):
    strategy: str
    title: str
    settings: list[SettingEntry]


class BestOut(BaseModel):
    individual: IndividualOut | None = Field(description="Lowest Err so far (null: none yet)")
    omc_table: list[OMCRow]


class TireCurvesOut(BaseModel):
    """Pure-slip curves (γ = 0, ISO-W) at each load; ``fy``/``fx``/``mz`` one row per load."""

    loads: list[float] = Field(description="Vertical loads [N]")
    alpha: list[float | None] = Field(description="Slip angles [rad]")
    alpha_deg: list[float | None] = Field(description="The same slip angles [deg]")
    kappa: list[float | None] = Field(description="Slip ratios [-]")
    fy: list[list[float | None]] = Field(description="Lateral force F_y(α) [N]")
    fx: list[list[float | None]] = Field(description="Longitudinal force F_x(κ) [N]")
    mz: list[list[float | None]] = Field(description="Aligning torque M_z(α) [N m]")


class RampSteerCurveOut(BaseModel):
    """Rising branch of the ramp steer (ISO 8855), resampled in a_y."""

    ay: list[float | None] = Field(description="Lateral acceleration [m/s²]")
    beta: list[float | None] = Field(description="Side-slip angle β [rad]")
    delta_h: list[float | None] = Field(description="Steering-wheel angle δ_H [rad]")


class JobCurvesOut(BaseModel):
    individual_id: int | None = Field(description="The best individual the curves are of")
    tires: dict[str, TireCurvesOut] = Field(
        description="base, target (if any), best (if any; a per-axle design: 'best front' "
        "and 'best rear')"
    )
    ramp_steer: dict[str, RampSteerCurveOut]


class OMCEntry(BaseModel):
    name: str
    symbol: str
    unit: str
    maneuver: str
    definition: str
    resolution_floor: float | None = Field(
        None, description="Resolution floor (SI): resolution = max(2 % · |value|, floor)"
    )
    resolution_basis: str | None = Field(None, description="How the floor follows")


class ManeuverEntry(BaseModel):
    name: str
    title: str
    standard: str
    settings: dict[str, Any] = Field(description="Default settings (units in the names)")
    omc: list[str]
