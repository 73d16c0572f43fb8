"""Maneuver-level physics: linear range, step vs ramp, step size, mirror symmetry, axle balance.

Every test runs the real chain (maneuver settings -> runner/calibration -> compiled
double-track model -> OMC extraction) and compares with a reference that does not come
from that chain: the analytic linear single-track model, a second maneuver, the same
maneuver at half the step, the mirrored maneuver, or the sign of a physical effect.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.evaluation import evaluate
from sim.maneuvers.catalogue import maneuver_names
from sim.maneuvers.runner import run_maneuvers
from sim.omc import extract, omc_names
from sim.tire.magic_formula import evaluate as mf_evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from sim.vehicle.linear_single_track import LinearSingleTrack
from sim.vehicle.parameters import DEFAULT_VEHICLE, G, VehicleParameters
from tests.paths import MF61_TIR
from tests.symmetric_tire import symmetric

RAMP_SPEED = 80.0 / 3.6  # the ramp steer's default speed [m/s]


@pytest.fixture(scope="module")
def mf61() -> MFParameterBatch:
    """The MF 6.1 sample tire as it is (with its ply-steer/conicity offsets)."""
    return read_tir(MF61_TIR).to_batch()


@pytest.fixture(scope="module")
def sym_tire() -> MFParameterBatch:
    """The MF 6.1 sample without offsets (``tests.symmetric_tire``)."""
    return symmetric(read_tir(MF61_TIR).params)


@pytest.fixture(scope="module")
def clean_car() -> VehicleParameters:
    """Default car without static camber/toe or roll camber (as in tests/vehicle)."""
    return VehicleParameters(
        static_camber_front_deg=0.0, static_camber_rear_deg=0.0, static_toe_front_deg=0.0,
        static_toe_rear_deg=0.0, camber_per_roll_front=0.0, camber_per_roll_rear=0.0,
    )  # fmt: skip


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.polyfit(x, y, 1)[0])


def _axle_models(tire: MFParameterBatch, car: VehicleParameters, ay: np.ndarray, v: float):
    """Linear single-track models at the steady lateral accelerations ``ay``.

    Axle cornering stiffness = |Kya| of the outer plus the inner wheel at their loads
    Fz ± ΔFz (load transfer of the steady roll equilibrium, written out here, not taken
    from the vehicle code): per axle ``ΔFz_i = (m_i h_RC,i a_y + K_φi φ) / t_i`` with
    ``φ = m h' a_y / (K_φ - m g h')``, h' the CoG height above the roll axis. The axle's
    pneumatic trail is the Kya-weighted mean of its wheels' trails (ΣM_z = -Σ t_i K_i α).
    """
    m, lf, lr, length = car.mass, car.lf, car.lr, car.length
    hp = car.cog_height - (lr * car.roll_centre_front + lf * car.roll_centre_rear) / length
    k_f, k_r = car.roll_stiffness_front, car.roll_stiffness_rear
    phi = m * hp * ay / (k_f + k_r - m * G * hp)
    d_front = (m * lr / length * car.roll_centre_front * ay + k_f * phi) / car.track_front
    d_rear = (m * lf / length * car.roll_centre_rear * ay + k_r * phi) / car.track_rear
    f_static, r_static = (x / 2 for x in car.static_axle_loads)
    loads = np.stack(
        [f_static - d_front, f_static + d_front, r_static - d_rear, r_static + d_rear], axis=1
    )  # (n, 4) wheels FL FR RL RR
    out = mf_evaluate(tire, loads.reshape(1, -1), 0.0, 0.0, 0.0, v, extras=False)
    ky = np.abs(out.Kya[0]).reshape(-1, 4)
    trail = out.t[0].reshape(-1, 4)
    models = []
    for k, t in zip(ky, trail, strict=True):
        cf, cr = k[0] + k[1], k[2] + k[3]
        tf, tr = (t[0] * k[0] + t[1] * k[1]) / cf, (t[2] * k[2] + t[3] * k[3]) / cr
        models.append(LinearSingleTrack(m, lf, lr, cf, cr, tf, tr))
    return models


def test_ramp_steer_linear_range_matches_the_linear_single_track_model(sym_tire, clean_car):
    """Ramp steer at 80 km/h, fit band 0.2-1 m/s²: EG, yaw gain, dβ/da_y, dδ_H/da_y within 5 %.

    Reference: at each a_y of the band the linear single-track model with the axle cornering
    stiffnesses 2|Kya| at the transferred loads Fz ± ΔFz (the load sensitivity of Kya makes
    the axle softer as a_y grows) and the axles' pneumatic trails (the aligning torques shorten
    the front and lengthen the rear yaw-moment arm; without them the measured EG is twice the
    model's), giving
    δ(a_y) = L a_y/v² + EG(a_y) a_y and β(a_y) = a_y dβ/da_y(a_y); the reference gradients are
    least-squares lines through these points over the band, as the OMC are fitted.

    Why this band and this tire/car: EG is a small difference (here 5 % of the steering
    gradient dδ/da_y), so it amplifies every sub-percent effect the linear model lacks.
    (1) The MF 6.1 sample tire is far from linear already at 1 deg slip (tangent stiffness
    -12 %), which with the default 1-4 m/s² band puts EG 28 % and dβ/da_y 19 % above the
    linear model; at a_y <= 1 m/s² (slip <= 0.27 deg) the tangent is within 2 % of Kya.
    (2) The rolling resistance (QSY*) and aero drag, balanced by the rear-wheel drive, give
    left/right F_x differences under load transfer, a yaw moment that loads the front axle
    ~0.5 % more per a_y (EG +19 % instead of +3 %). The tire's rolling-resistance
    coefficients and the car's drag area are therefore zeroed: the linear model has no
    longitudinal forces. Measured: EG +2.8 %, yaw gain -0.1 %, dβ/da_y +1.0 %, dδ_H/da_y
    +0.1 % (static loads instead of Fz ± ΔFz: EG +4.0 %).
    """
    tire = sym_tire.replace(QSY1=0.0, QSY2=0.0, QSY3=0.0, QSY4=0.0)
    car = clean_car.model_copy(update={"drag_area": 0.0})
    lo, hi = 0.2, 1.0
    ramp = ("ramp_steer", {"delta_h_max_deg": 15.0, "ay_fit_lo": lo, "ay_fit_hi": hi})
    names = ["understeer_gradient", "yaw_gain_ramp", "dbeta_day", "ddeltah_day"]
    res = evaluate(tire, vehicle=car, maneuvers=[ramp], omc=names)
    assert res.status.tolist() == [0], res.reasons
    got = res.row(0)

    v, i_s = RAMP_SPEED, car.steering_ratio
    ay = np.linspace(lo, hi, 41)
    models = _axle_models(tire, car, ay, v)
    delta = np.array([lin.steer_for_ay(v, a) for lin, a in zip(models, ay, strict=True)])
    beta = np.array([a * lin.sideslip_per_ay(v) for lin, a in zip(models, ay, strict=True)])
    ddh = _slope(ay, i_s * delta)
    expected = {
        "understeer_gradient": ddh / i_s - car.length / v**2,
        "yaw_gain_ramp": _slope(i_s * delta, ay / v),  # r = a_y / v in the steady state
        "dbeta_day": _slope(ay, beta),
        "ddeltah_day": ddh,
    }
    assert expected["understeer_gradient"] > 0 and expected["dbeta_day"] < 0  # an understeerer
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=0.05), name


def _first_crossing(x: np.ndarray, level: float) -> float:
    """Fractional sample index of the first upward crossing of ``level``."""
    k = int(np.argmax(x >= level))
    assert k > 0 and x[k] >= level
    return k - 1 + (level - x[k - 1]) / (x[k] - x[k - 1])


def _at(x: np.ndarray, f: float) -> float:
    k = math.floor(f)
    return float(x[k] + (f - k) * (x[k + 1] - x[k]))


def test_step_steer_steady_yaw_gain_equals_the_ramp_yaw_gain_at_the_same_ay(mf61):
    """step_yaw_gain vs the ramp steer's r/δ_H at the step's own steady a_y: within 2 %.

    Both are steady-state r/δ_H at 80 km/h; the step's amplitude comes from that very ramp
    (calibration for 4 m/s²). Measured +0.8 %: along the 2 deg/s ramp δ_H leads the
    quasi-static value by rate x lag (~0.13 s), so the ramp's r/δ_H reads slightly low.
    """
    runs = run_maneuvers(mf61, DEFAULT_VEHICLE, ["ramp_steer", "step_steer"])
    step, ramp = runs["step_steer"], runs["ramp_steer"]
    assert step.status.tolist() == [0] and ramp.status.tolist() == [0]
    window = step.t >= step.t[-1] - step.settings["steady_window"]
    ay_ss = float(np.mean(step.signals["ay"][0, window]))
    assert 3.5 < ay_ss < 4.5

    f = _first_crossing(ramp.signals["ay"][0], ay_ss)
    ramp_gain = _at(ramp.signals["r"][0], f) / _at(ramp.signals["delta_h"][0], f)
    step_gain = extract(step, ["step_yaw_gain"]).values[0, 0]
    assert step_gain == pytest.approx(ramp_gain, rel=0.02)


def test_halving_the_time_step_changes_every_omc_by_less_than_half_a_percent(mf61):
    """All eight catalogue maneuvers at dt_scale 1 and 0.5 (MF 6.1 sample, default car).

    Rule: every OMC present in both runs, |a - b| / |b| < 0.5 %. No absolute floor is
    needed: the smallest values (the straight-running drift and yaw rate of the tire's
    ply-steer/conicity, ~1e-3 in SI) are well resolved, not round-off. A criterion missing
    at one step must be missing at the other, for the same reason (e.g. no critical speed).
    Measured worst: weave_hysteresis 0.40 %, braking_lateral_drift 0.36 % (of 44 present).
    """
    fine = evaluate(mf61, maneuvers=maneuver_names(), dt_scale=0.5)
    coarse = evaluate(mf61, maneuvers=maneuver_names(), dt_scale=1.0)
    assert fine.names == coarse.names == tuple(omc_names(maneuver_names()))
    np.testing.assert_array_equal(np.isnan(coarse.omc), np.isnan(fine.omc))
    np.testing.assert_array_equal(coarse.missing, fine.missing)
    present = ~np.isnan(fine.omc[0])
    assert present.sum() >= 40  # the comparison covers nearly the whole catalogue
    a, b = coarse.omc[0, present], fine.omc[0, present]
    rel = np.abs(a - b) / np.abs(b)
    worst = int(np.argmax(rel))
    name = np.array(fine.names)[present][worst]
    assert rel.max() < 5e-3, f"{name}: {a[worst]} vs {b[worst]}"


def test_mirrored_step_steer_gives_mirrored_signals_and_equal_omc(sym_tire):
    """δ_H step of +20 deg vs -20 deg: lateral signals change sign, OMC are equal.

    Tire: the symmetric tire with also QDZ3 and QBZ4 set to 0 -- the MF 6.1 trail terms
    ``(1 + QDZ3 γ)`` and ``(1 + QBZ4 γ)`` (TNO/MFeval form, no |γ|) make M_z depend on the
    sign of the camber, so only with them zero is the tire a mirror image of itself,
    M_z(-α, -γ) = -M_z(α, γ). Car: no static toe/camber, but the default roll camber, so
    the mirroring of the roll-induced camber is part of the test.
    """
    tire = sym_tire.replace(QDZ3=0.0, QBZ4=0.0)
    car = VehicleParameters(
        static_camber_front_deg=0.0, static_camber_rear_deg=0.0, static_toe_front_deg=0.0,
        static_toe_rear_deg=0.0,
    )  # fmt: skip
    assert car.camber_per_roll_front != 0 and car.camber_per_roll_rear != 0
    left = run_maneuvers(tire, car, [("step_steer", {"delta_h_deg": 20.0})])["step_steer"]
    right = run_maneuvers(tire, car, [("step_steer", {"delta_h_deg": -20.0})])["step_steer"]
    assert left.status.tolist() == right.status.tolist() == [0]
    assert left.signals["ay"][0, -1] > 3.0  # a real turn, well past the linear range
    for name in ("delta_h", "r", "ay", "beta", "roll", "Y", "vy", "psi"):
        scale = np.max(np.abs(left.signals[name]))
        np.testing.assert_allclose(
            right.signals[name], -left.signals[name], rtol=0, atol=1e-9 * scale, err_msg=name
        )
    for name in ("vx", "X", "s"):
        np.testing.assert_allclose(right.signals[name], left.signals[name], rtol=1e-12)
    a, b = extract(left), extract(right)
    np.testing.assert_array_equal(a.reasons, b.reasons)
    np.testing.assert_allclose(b.values, a.values, rtol=1e-9, atol=0)
    assert np.isfinite(a.values).sum() >= 5


def test_stiffer_rear_axle_gives_more_understeer_and_less_side_slip(mf61):
    """Rear tire LKY x 1.3 (per-axle tires through the runner): EG up, β/δ up, rear slip down.

    A stiffer rear axle needs less slip for its share of the lateral force, so the car's
    side slip β (≈ l_r/R - α_r) is less negative and δ = L/R + α_f - α_r grows faster with
    a_y. Magnitudes: the linear single-track model predicts ΔEG = Δ(dβ/da_y)
    = m l_f / (L C_r) (1 - 1/1.3) (C_r = 2|Kya| at the static load, no trails) -- checked
    within 15 % (measured +6 % for both: the tire's nonlinearity in the 1-4 m/s² band).
    """
    base = mf61.tile(2)
    rear = base.replace(LKY=mf61["LKY"][0] * np.array([1.0, 1.3]))
    runs = run_maneuvers((base, rear), DEFAULT_VEHICLE, [("ramp_steer", {"delta_h_max_deg": 40})])
    ramp = runs["ramp_steer"]
    assert ramp.status.tolist() == [0, 0]
    o = extract(ramp, ["understeer_gradient", "beta_delta_4", "dbeta_day"])
    eg, bd4, dbeta = (o.column(n) for n in ("understeer_gradient", "beta_delta_4", "dbeta_day"))
    assert eg[1] > eg[0] > 0
    assert bd4[0] < bd4[1] < 0
    assert dbeta[0] < dbeta[1]

    car = DEFAULT_VEHICLE
    fz_rear = car.static_axle_loads[1] / 2
    c_rear = 2 * abs(float(mf_evaluate(mf61, fz_rear, 0.0, 0.0, 0.0, RAMP_SPEED).Kya[0]))
    predicted = car.mass * car.lf / (car.length * c_rear) * (1 - 1 / 1.3)
    assert eg[1] - eg[0] == pytest.approx(predicted, rel=0.15)
    assert dbeta[1] - dbeta[0] == pytest.approx(predicted, rel=0.15)

    # rear slip angle at the first a_y = 4 m/s² sample: smaller with the stiffer tire
    s = ramp.signals
    slip = []
    for b in range(2):
        k = int(np.argmax(s["ay"][b] >= 4.0))
        slip.append(abs(s["alpha_rl"][b, k] + s["alpha_rr"][b, k]) / 2)
    assert slip[1] < slip[0]
