"""The batched double-track model: physics laws, linear range, scheme order, braking, isolation."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from sim.vehicle.double_track import (
    STATUS_LOCKUP,
    STATUS_NONFINITE,
    STATUS_OK,
    simulate,
)
from sim.vehicle.linear_single_track import LinearSingleTrack
from sim.vehicle.load_transfer import roll_axis_arm
from sim.vehicle.parameters import G, VehicleParameters
from tests.paths import MF61_TIR
from tests.symmetric_tire import symmetric

V0 = 25.0
DT = 0.01


@pytest.fixture(scope="module")
def tire() -> MFParameterBatch:
    """The MF 6.1 sample without ply-steer/conicity offsets (a symmetric tire)."""
    return symmetric(read_tir(MF61_TIR).params)


@pytest.fixture(scope="module")
def car() -> VehicleParameters:
    """Default car without static camber/toe or roll camber (pure handling geometry)."""
    return VehicleParameters(
        static_camber_front_deg=0.0, static_camber_rear_deg=0.0, static_toe_front_deg=0.0,
        static_toe_rear_deg=0.0, camber_per_roll_front=0.0, camber_per_roll_rear=0.0,
    )  # fmt: skip


def ramp_to(angle_deg: float, duration: float, rise: float = 1.0, dt: float = DT) -> np.ndarray:
    t = np.arange(round(duration / dt) + 1) * dt
    return np.deg2rad(angle_deg) * np.clip(t / rise, 0.0, 1.0)


def test_straight_running_without_steer_stays_straight(tire, car):
    res = simulate(tire, car, np.zeros(301), V0, dt=DT)
    s = res.signals
    assert res.status.tolist() == [STATUS_OK]
    assert np.max(np.abs(s["vy"])) < 1e-9 and np.max(np.abs(s["r"])) < 1e-9
    assert s["vx"][0, -1] == pytest.approx(V0, abs=0.05), "speed controller holds the speed"
    assert s["Y"][0, -1] == pytest.approx(0.0, abs=1e-9)
    assert s["s"][0, -1] == pytest.approx(V0 * 3.0, rel=2e-3), "distance = speed x time"


def test_mirrored_steering_gives_mirrored_response(tire, car):
    dh = ramp_to(20.0, 3.0)
    left = simulate(tire, car, dh, V0, dt=DT).signals
    right = simulate(tire, car, -dh, V0, dt=DT).signals
    for name in ("vy", "r", "ay", "beta", "roll", "Y"):
        np.testing.assert_allclose(right[name], -left[name], rtol=1e-4, atol=1e-7, err_msg=name)
    np.testing.assert_allclose(right["Fz_fl"], left["Fz_fr"], rtol=1e-6)


def test_steady_state_matches_linear_single_track_in_the_linear_range(tire, car):
    """Small steer (a_y ~ 1 m/s^2): yaw-rate and side-slip gains of the linear model within 5 %.

    The linear model uses the axle cornering stiffnesses 2 |Kya(Fz_static)| and the pneumatic
    trails t(Fz_static) of the same tire (the aligning torques shorten the front and lengthen
    the rear yaw-moment arm: without them beta/delta is 7 % off here).
    """
    dh = ramp_to(4.0, 6.0)
    s = simulate(tire, car, dh, V0, dt=DT).signals
    front, rear = car.static_axle_loads
    ref = evaluate(tire, np.array([[front / 2, rear / 2]]), 0.0, 0.0, 0.0, V0, extras=False)
    ky, trail = np.abs(ref.Kya[0]), ref.t[0]
    lin = LinearSingleTrack(car.mass, car.lf, car.lr, 2 * ky[0], 2 * ky[1], trail[0], trail[1])
    delta = dh[-1] / car.steering_ratio
    vx = s["vx"][0, -1]
    assert 0.5 < s["ay"][0, -1] < 1.5
    assert s["r"][0, -1] / delta == pytest.approx(lin.yaw_rate_gain(vx), rel=0.05)
    assert s["beta"][0, -1] / delta == pytest.approx(lin.sideslip_gain(vx), rel=0.05)
    r = s["r"][0]
    assert abs(r[-1] - r[-101]) < 1e-3 * abs(r[-1]), "steady state reached"


def test_steady_roll_angle_obeys_the_roll_equation(tire, car):
    """φ_ss = m h' a_y / (K_φ - m g h') with h' the CoG height above the roll axis."""
    s = simulate(tire, car, ramp_to(30.0, 6.0), V0, dt=DT).signals
    hp = roll_axis_arm(car.lf, car.lr, car.cog_height, car.roll_centre_front, car.roll_centre_rear)
    k = car.roll_stiffness_front + car.roll_stiffness_rear
    ay = s["ay"][0, -1]
    assert ay > 3.0
    expected = car.mass * hp * ay / (k - car.mass * G * hp)
    assert s["roll"][0, -1] == pytest.approx(expected, rel=2e-3)
    # and the wheel loads carry the weight
    total = sum(s[f"Fz_{w}"][0, -1] for w in ("fl", "fr", "rl", "rr"))
    assert total == pytest.approx(car.mass * G, rel=1e-9)


def test_scheme_is_third_order_and_stable_at_large_steps(tire, car):
    """ETD3RK: halving the step cuts the error by ~8; 20 ms still stable (RK4 failed at 8 ms)."""
    t_end = 4.0

    def final(dt):
        n = round(t_end / dt)
        t = np.arange(n + 1) * dt
        dh = np.deg2rad(20.0) * np.sin(2 * np.pi * 0.5 * t)
        s = simulate(tire, car, dh, V0, dt=dt).signals
        return np.array([s["r"][0, -1], s["vy"][0, -1], s["roll"][0, -1]])

    ref = final(0.00125)
    e10 = np.abs(final(0.01) - ref).max()
    e5 = np.abs(final(0.005) - ref).max()
    assert 6.0 < e10 / e5 < 12.0
    assert np.all(np.isfinite(final(0.02)))


def test_per_axle_tires(tire, car):
    same = simulate((tire, tire), car, ramp_to(20.0, 3.0), V0, dt=DT).signals
    single = simulate(tire, car, ramp_to(20.0, 3.0), V0, dt=DT).signals
    np.testing.assert_array_equal(same["r"], single["r"])
    # a stiffer rear tire reduces the rear slip angle and the (negative) side slip
    stiff = tire.replace(LKY=tire["LKY"] * 1.3)
    rear = simulate((tire, stiff), car, ramp_to(20.0, 4.0), V0, dt=DT).signals
    assert abs(rear["alpha_rl"][0, -1]) < abs(single["alpha_rl"][0, -1])
    assert rear["beta"][0, -1] > single["beta"][0, -1]
    assert rear["r"][0, -1] < single["r"][0, -1], "more understeer: less yaw rate"


def _brake(tire, car, abs_control):
    t = np.arange(round(5.0 / DT) + 1) * DT
    demand = 15.0 * np.clip((t - 0.5) / 0.15, 0.0, 1.0)
    v_ref = np.where(t < 0.5, 27.0, np.nan)
    return simulate(tire, car, np.zeros(t.size), 27.0, dt=DT, v_ref=v_ref, brake_decel=demand,
                    abs_control=abs_control, stop_speed=1.0)  # fmt: skip


def test_slip_controlled_braking_holds_the_peak_slip_and_stops(tire, car):
    res = _brake(tire, car, abs_control=True)
    s = res.signals
    assert res.status.tolist() == [STATUS_OK]
    assert 2.0 < res.t_end[0] < 4.0
    # the kinematic slip of each wheel sits at the peak of its own Fx(kappa) curve
    kappa = np.linspace(-0.4, 0.0, 401)
    front, _ = car.static_axle_loads
    peak = kappa[np.argmin(evaluate(tire, front / 2, kappa[None, :], 0.0, 0.0, 20.0).Fx[0])]
    k = np.searchsorted(res.t, 1.5)
    assert s["kappa_fl"][0, k] == pytest.approx(peak, abs=0.02)
    # deceleration limited by friction: below the peak mu_x g, above 85 % of it
    mu = -float(evaluate(tire, front / 2, peak, 0.0, 0.0, 20.0).Fx[0]) / (front / 2)
    ax = -s["ax"][0, k]
    assert 0.85 * mu * G < ax < 1.02 * mu * G


def test_braking_without_slip_control_is_flagged_as_lock_up(tire, car):
    res = _brake(tire, car, abs_control=False)
    assert res.status.tolist() == [STATUS_LOCKUP]
    assert res.reasons == ["unintended wheel lock-up"]


def test_failed_individual_is_frozen_without_disturbing_the_others(tire, car):
    broken = tire.tile(2).replace(PCY1=np.array([tire["PCY1"][0], np.nan]))
    dh = ramp_to(30.0, 2.0)
    both = simulate(broken, car, dh, V0, dt=DT)
    alone = simulate(tire, car, dh, V0, dt=DT)
    assert both.status.tolist() == [STATUS_OK, STATUS_NONFINITE]
    assert both.reasons[1] == "state became non-finite"
    for name, value in alone.signals.items():
        np.testing.assert_array_equal(both.signals[name][0], value[0], err_msg=name)
    assert np.isnan(both.signals["r"][1, -1])


def test_bad_inputs_are_rejected_by_name(tire, car):
    with pytest.raises(ValueError, match="delta_h"):
        simulate(tire, car, np.zeros((3, 10)), V0)
    with pytest.raises(ValueError, match="brake_decel"):
        simulate(tire, car, np.zeros(10), V0, brake_decel=-1.0)
    with pytest.raises(ValueError, match="sigma_y"):
        simulate(tire.replace(PKY1=np.array([0.0])), car, np.zeros(10), V0)
