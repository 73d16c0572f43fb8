"""The validation case: reproduce a real tire from nothing but its driving behaviour.

A real (measured) tire is simulated on the vehicle through the five-maneuver set
:data:`VALIDATION_MANEUVERS`; its objective maneuver criteria (OMC) become the targets of an
optimization that starts from a *generic* base tire and varies the characteristic values
(CVs) :data:`FULL_CVS` within the catalogue's default bounds with the default strategy
``auto`` (:data:`FULL_OPTIMIZER`; ``--quick``: a smaller budget, :data:`QUICK_OPTIMIZER`).
Nothing
of the real tire reaches the optimizer but those target values.

Generic base tire (default)
    :func:`sim.tire.cv_translate.neutral_base` of the real tire: every MF coefficient set to
    its documented neutral value and every scaling factor to 1; only the tire's size and
    operating data are kept (radius, width, FNOMIN, LONGVL, pressures, validity ranges,
    inertia) — what an engineer knows of a tire before it exists. Another ``.tir`` may be
    given instead (``--base``).

Weights
    The method's error ``Err = Σ_i |(OMC_i − target_i)/(OMC_max,i − OMC_min,i)| · w_i · 100``
    with ``w_i = 1/n_g`` for the ``n_g`` criteria of maneuver ``g``: every maneuver counts
    the same, however many criteria it has, and a maneuver's error
    (:func:`analysis.validation.compare.maneuver_errors`) is the mean normalised deviation of
    its criteria in %. ``Err`` is the sum of the five maneuver errors, so the fitness stop
    ``Err < 1 %`` implies every maneuver error < 1 %.

Criteria the real tire does not have (the critical speed of an understeering car, the yaw
resonance of a heavily damped one) are dropped and listed here. Criteria the design space
cannot move by a difference that matters (the roll gradient, set by the suspension) are
dropped by the objective itself on generation 0: their spread there is below their
resolution (:mod:`sim.omc.resolution`, ADR 0018), and the result's ``normalisation`` names
them with their spread.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import sim
from sim.maneuvers.catalogue import maneuver_settings
from sim.omc import get_omc
from sim.tire.cv_catalogue import cv_names
from sim.tire.cv_translate import cv_to_mf, mf_to_cv, neutral_base
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import TirFile, format_tir, parse_tir
from sim.vehicle.parameters import VehicleParameters, vehicle_parameters

#: ISO 4138 ramp steer, ISO 7401 single sine, step steer and swept sine, straight braking.
VALIDATION_MANEUVERS: tuple[str, ...] = (
    "ramp_steer", "single_sine", "step_steer", "frequency_response", "straight_braking",
)  # fmt: skip

#: Design CVs of the full validation: lateral (stiffness, friction, peak slip, limit force,
#: their load dependence, camber), longitudinal (braking), offsets, relaxation, and the
#: κ-induced side force (value, camber, load, slip shape, slip-angle decay: ADR 0009).
#: The last eight were added where the corpus's floors needed them (issue 22, ADR 0020):
#: the load change of the Fy offset and peak asymmetry and camber's vertical-shift share
#: (PHY2, PVY2, PVY3: the MF terms that set the Chrono van tire's, the KT tire's and the MF
#: 6.1 sample's floors), and the five catalogue CVs a greedy selection on the tuning part's
#: design-set floors chose first (``benchmarks/corpus_floor.py --select``).
FULL_CVS: tuple[str, ...] = (
    "ky_nom", "mu_y_nom", "alpha_peak_norm", "fy_limit_ratio_nom", "ky_load_ratio",
    "mu_y_load_ratio", "alpha_peak_load_ratio", "kx_nom", "mu_x_nom", "kappa_peak_norm",
    "mu_x_load_ratio", "sigma_y_nom", "sigma_y_load_ratio", "camber_stiffness_nom",
    "ky_camber_change", "fy_offset_nom", "fy_kappa_induced", "fy_kappa_induced_camber",
    "fy_kappa_induced_load", "kappa_induced_slip_ratio", "kappa_induced_alpha_ratio",
    "fy_offset_load", "fy_peak_asym_load", "trail_nom", "fx_peak_asym_nom",
    "mz_fx_lever_nom", "camber_stiffness_load_ratio", "camber_mz_stiffness",
    "camber_thrust_peak_share",
)  # fmt: skip

#: Design CVs of ``--quick``: the full set. Fewer leave a floor (the eight of
#: :data:`REDUCED_CVS` with the four S_Vyκ shape CVs: 3.8 %; sixteen: 3.6 %, ADR 0014).
QUICK_CVS: tuple[str, ...] = FULL_CVS

#: The eight CVs that move the five maneuvers' criteria most: the meta-model-assisted quick
#: case (a population search; ADR 0013) and the normalisation of the floor's diagnosis.
REDUCED_CVS: tuple[str, ...] = (
    "ky_nom", "mu_y_nom", "alpha_peak_norm", "ky_load_ratio", "mu_x_nom", "sigma_y_nom",
    "camber_stiffness_nom", "fy_kappa_induced",
)  # fmt: skip

#: Optimizer of the full validation: the default strategy ``auto`` (ADR 0019) with the
#: full budget — more least-squares starts and generations than ``--quick``, and the
#: wall-clock limit of the earlier population search (ADR 0009).
FULL_OPTIMIZER: dict = {
    "strategy": "auto",
    "settings": {"init_samples": 24, "global_generations": 0, "starts": 10,
                 "max_generations": 1000, "target_error": 1.0, "max_wall_s": 540.0},
}  # fmt: skip
#: Optimizer of ``--quick``: ``auto`` from 24 Sobol' designs straight to least squares on
#: the OMC residuals (ADR 0014, 0019) from the five best distinct designs, each start ended
#: once it gains less than 1 % in 4 steps (``auto``'s defaults, measured on the corpus's
#: tuning part, ADR 0019). ``fd_step`` 3e-3 of the box (ADR 0018; ``auto``'s default): the
#: corpus-fitted box is wider, and 1e-2 then differences over a step too long for the
#: ramp-steer criteria.
QUICK_OPTIMIZER: dict = {
    "strategy": "auto",
    "settings": {"init_samples": 24, "global_generations": 0, "starts": 5,
                 "max_generations": 160, "target_error": 1.0},
}  # fmt: skip
#: ``--quick --surrogate``: least squares alone (the meta-model supplies Jacobian rows,
#: :class:`analysis.drivers.SurrogateJacobianDriver`), with the restarts of ADR 0018.
QUICK_LSQ_OPTIMIZER: dict = {
    "strategy": "lsq",
    "settings": {"init_samples": 24, "max_generations": 160, "target_error": 1.0,
                 "fd_step": 3e-3, "restarts": 2},
}  # fmt: skip
#: The validation's settings of the other strategies (``tireopt validate --strategy``):
#: quick and full budgets of the same order as ``auto``'s.
OTHER_OPTIMIZERS: dict[str, tuple[dict, dict]] = {
    "lsq": (QUICK_LSQ_OPTIMIZER["settings"],
            {**QUICK_LSQ_OPTIMIZER["settings"], "max_generations": 1000, "restarts": 5,
             "max_wall_s": 540.0}),
    "cmaes": ({"popsize": 24, "max_generations": 80, "derivative_tol": 0.0,
               "target_error": 1.0},
              {"popsize": 24, "max_generations": 1000, "derivative_tol": 0.0,
               "target_error": 1.0, "max_wall_s": 540.0}),
    "ga+lsq": ({"target_error": 1.0, "max_generations": 160, "global_generations": 20},
               {"target_error": 1.0, "max_generations": 1000, "max_wall_s": 540.0}),
    "ga": ({"target_error": 1.0, "max_generations": 20},
           {"target_error": 1.0, "max_wall_s": 540.0}),
    "de": ({"target_error": 1.0, "max_generations": 20},
           {"target_error": 1.0, "max_wall_s": 540.0}),
}  # fmt: skip


def default_optimizer(strategy: str, quick: bool) -> dict:
    """The validation's optimizer for ``strategy`` (``--quick`` or full budget); a strategy
    it has no settings for gets that strategy's own defaults."""
    if strategy == "auto":
        return dict(QUICK_OPTIMIZER if quick else FULL_OPTIMIZER)
    pair = OTHER_OPTIMIZERS.get(strategy)
    return {"strategy": strategy, "settings": {} if pair is None else dict(pair[0 if quick else 1])}


#: A population search over :data:`REDUCED_CVS` (``benchmarks/bench_surrogate.py``: the
#: meta-model ranking populations, ADR 0013); ``--quick --surrogate`` is least squares.
REDUCED_OPTIMIZER: dict = {
    "strategy": "cmaes",
    "settings": {"popsize": 24, "max_generations": 20, "derivative_tol": 0.0,
                 "target_error": 1.0},
}  # fmt: skip


@dataclass(frozen=True)
class ReferenceCriteria:
    """The real tire's criteria: kept names and values (SI), weights, and dropped ones."""

    names: list[str]
    values: list[float]
    weights: dict[str, float]
    dropped: dict[str, str] = field(default_factory=dict)


def reference_criteria(
    real: MFParameterBatch, vehicle: VehicleParameters, maneuvers: tuple[str, ...]
) -> ReferenceCriteria:
    """Simulate the real tire once: every OMC of ``maneuvers``, the missing ones dropped.

    Weights ``1/n_g`` per maneuver ``g`` over the kept criteria (module docstring).
    """

    ev = sim.evaluate(real, vehicle=vehicle, maneuvers=list(maneuvers))
    names, values, dropped = [], [], {}
    for j, n in enumerate(ev.names):
        v = float(ev.omc[0, j])
        if np.isfinite(v):
            names.append(n)
            values.append(v)
        else:
            dropped[n] = str(ev.missing[0, j] or "not defined for this tire")
    counts: dict[str, int] = {}
    for n in names:
        g = get_omc(n).maneuver
        counts[g] = counts.get(g, 0) + 1
    weights = {n: 1.0 / counts[get_omc(n).maneuver] for n in names}
    return ReferenceCriteria(names, values, weights, dropped)


def neutral_base_text(real: TirFile) -> str:
    """``.tir`` text of the generic base tire for ``real`` (module docstring).

    The real file's comments are not carried over.
    """

    neutral = neutral_base(real.to_batch())
    changed = {k: float(v[0]) for k, v in neutral.values.items()}
    text = format_tir(real, changed)
    lines = [ln for ln in text.splitlines() if not ln.lstrip().startswith(("!", "$"))]
    header = "$ generic base tire: neutral MF coefficients, size and operating data of the target"
    return "\r\n".join([header, *lines]) + "\r\n"


def validation_spec(
    real_text: str,
    base_text: str | None = None,
    vehicle: dict | str = "default",
    *,
    quick: bool = False,
    seed: int = 0,
    optimizer: dict | None = None,
    cvs: tuple[str, ...] | None = None,
    name: str | None = None,
    surrogate: dict | None = None,
) -> tuple[dict, ReferenceCriteria]:
    """The job spec (``POST /v1/jobs`` JSON) of a validation, and the real tire's criteria.

    ``base_text=None``: the generic base of the real tire (:func:`neutral_base_text`).
    ``surrogate``: the ``optimizer.surrogate`` block (ADR 0013) to run it meta-model-assisted.
    Targets are given as ``targets_from_tire`` (the real tire in the job's context, so that
    the job's report can overlay it; the optimizer receives only the target values).
    """

    real_tir = parse_tir(real_text)
    car = vehicle_parameters(vehicle)
    for m in VALIDATION_MANEUVERS:
        maneuver_settings(m)  # the defaults must exist
    crit = reference_criteria(real_tir.to_batch(), car, VALIDATION_MANEUVERS)
    base = neutral_base_text(real_tir) if base_text is None else base_text
    if quick:  # with a surrogate, the meta-model supplies Jacobian rows (ADR 0013, addendum)
        default_cvs = QUICK_CVS
        default_opt = QUICK_OPTIMIZER if surrogate is None else QUICK_LSQ_OPTIMIZER
    else:
        default_cvs, default_opt = FULL_CVS, FULL_OPTIMIZER
    chosen = cvs if cvs is not None else default_cvs
    opt = optimizer if optimizer is not None else default_opt
    spec = {
        "name": name or ("validation (quick)" if quick else "validation"),
        "base_tire": {"tir": base},
        "vehicle": vehicle,
        "maneuvers": [{"name": m} for m in VALIDATION_MANEUVERS],
        "targets_from_tire": {"tire": {"tir": real_text}, "omc": crit.names,
                              "weights": crit.weights},
        "design_variables": [{"cv": c} for c in chosen],
        "optimizer": {"strategy": opt["strategy"], "settings": dict(opt["settings"])},
        "seed": seed,
    }  # fmt: skip
    if surrogate is not None:
        spec["optimizer"]["surrogate"] = dict(surrogate)
    return spec, crit


def clone_on_base(
    real: MFParameterBatch,
    base: MFParameterBatch,
    exclude: tuple[str, ...] = (),
    names: list[str] | tuple[str, ...] | None = None,
) -> tuple[MFParameterBatch, list[str], str]:
    """The real tire's own CVs (``names``, default every one its version defines, but
    ``exclude``; those it has no value of are left out) translated onto ``base``: the floor of
    a design set (ADR 0009). Returns the parameters, the CVs carried, and the translation's
    reason if it was infeasible (else ``""``)."""

    names = [n for n in (cv_names(real.version) if names is None else names)
             if n not in exclude]  # fmt: skip
    cvs = mf_to_cv(real, names)
    ok = np.isfinite(cvs[0])
    used = [n for n, k in zip(names, ok, strict=True) if k]
    res = cv_to_mf(cvs[:, ok], base, used)
    return res.params, used, res.reasons[0]
