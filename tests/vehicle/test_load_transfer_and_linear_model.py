"""Load transfer laws and the linear single-track reference model."""

from __future__ import annotations

import numpy as np
import pytest

from sim.vehicle.linear_single_track import LinearSingleTrack
from sim.vehicle.load_transfer import roll_angle, wheel_loads
from sim.vehicle.parameters import DEFAULT_VEHICLE as V
from sim.vehicle.parameters import G

ARGS = (
    V.mass,
    V.lf,
    V.lr,
    V.cog_height,
    V.track_front,
    V.track_rear,
    V.roll_centre_front,
    V.roll_centre_rear,
    V.roll_stiffness_front_share,
)


@pytest.mark.parametrize(("ax", "ay"), [(0.0, 0.0), (-8.0, 0.0), (2.0, 5.0), (-4.0, -7.0)])
def test_wheel_loads_balance_weight_and_moments(ax, ay):
    fl, fr, rl, rr = wheel_loads(*ARGS, ax, ay)
    m, h, L = V.mass, V.cog_height, V.length
    assert fl + fr + rl + rr == pytest.approx(m * G)
    # pitch: moment of the loads about the CoG balances the inertial force m*ax at height h
    assert (rl + rr) * V.lr - (fl + fr) * V.lf == pytest.approx(m * ax * h, abs=1e-6)
    # roll: sum of axle transfers times tracks balances m*ay*h (positive ay loads the right side)
    roll = (fr - fl) * V.track_front / 2 + (rr - rl) * V.track_rear / 2
    assert roll == pytest.approx(m * ay * h, abs=1e-6)
    assert pytest.approx(V.lf + V.lr) == L


def test_roll_stiffness_share_moves_transfer_to_the_stiffer_axle():
    base = np.array(wheel_loads(*ARGS, 0.0, 6.0))
    stiff_front = np.array(wheel_loads(*ARGS[:-1], 0.8, 0.0, 6.0))
    assert stiff_front[1] - stiff_front[0] > base[1] - base[0]  # more front transfer
    assert stiff_front[3] - stiff_front[2] < base[3] - base[2]
    assert stiff_front.sum() == pytest.approx(base.sum())


def test_roll_angle_sign_and_gradient():
    phi = roll_angle(
        V.mass,
        V.lf,
        V.lr,
        V.cog_height,
        V.roll_centre_front,
        V.roll_centre_rear,
        V.roll_stiffness_front + V.roll_stiffness_rear,
        4.0,
    )
    assert phi > 0, "ISO 8855: a left turn rolls the body to the right (positive roll)"
    grad_deg_per_g = np.rad2deg(phi) / 4.0 * G
    assert 2.0 < grad_deg_per_g < 6.0, "typical passenger-car roll gradient (deg/g)"


def _numerical_steady_state(car: LinearSingleTrack, v: float, delta: float):
    """Solve the linear bicycle-model equations for v_y, r at steady state."""
    cf, cr, lf, lr, m = car.c_front, car.c_rear, car.lf, car.lr, car.m
    af, ar = lf - car.trail_front, lr + car.trail_rear  # yaw arms incl. Mz = -t Fy
    # m (dvy + v r) = Fyf + Fyr, Iz dr = af Fyf - ar Fyr, Fyf = cf (delta - (vy + lf r)/v),
    # Fyr = -cr (vy - lr r)/v; steady state: dvy = dr = 0
    a = np.array(
        [
            [(cf + cr) / v, m * v + (cf * lf - cr * lr) / v],
            [(cf * af - cr * ar) / v, (cf * af * lf + cr * ar * lr) / v],
        ]
    )
    rhs = np.array([cf * delta, cf * af * delta])
    vy, r = np.linalg.solve(a, rhs)
    return vy, r


@pytest.mark.parametrize("v", [10.0, 22.2, 33.3])
@pytest.mark.parametrize("c_rear", [90e3, 140e3, 200e3])
@pytest.mark.parametrize("trails", [(0.0, 0.0), (0.035, 0.03)])
def test_closed_forms_equal_the_numerical_steady_state(v, c_rear, trails):
    car = LinearSingleTrack(
        m=V.mass,
        lf=V.lf,
        lr=V.lr,
        c_front=120e3,
        c_rear=c_rear,
        trail_front=trails[0],
        trail_rear=trails[1],
    )
    delta = 0.01
    vy, r = _numerical_steady_state(car, v, delta)
    assert r / delta == pytest.approx(car.yaw_rate_gain(v), rel=1e-10)
    assert (vy / v) / delta == pytest.approx(car.sideslip_gain(v), rel=1e-9)
    ay = r * v
    assert car.steer_for_ay(v, ay) == pytest.approx(delta, rel=1e-10)
    assert (vy / v) / ay == pytest.approx(car.sideslip_per_ay(v), rel=1e-9)


def test_neutral_car_and_characteristic_speed():
    # neutral steer: lr/cf = lf/cr -> EG = 0, yaw gain v/L at any speed, beta/delta -> lr/L at v->0
    neutral = LinearSingleTrack(
        m=V.mass, lf=V.lf, lr=V.lr, c_front=100e3 * V.lr / V.lf, c_rear=100e3
    )
    assert neutral.understeer_gradient == pytest.approx(0.0, abs=1e-15)
    assert neutral.yaw_rate_gain(30.0) == pytest.approx(30.0 / V.length)
    assert neutral.sideslip_gain(1e-3) == pytest.approx(V.lr / V.length, rel=1e-6)
    assert neutral.characteristic_speed == np.inf
    under = LinearSingleTrack(m=V.mass, lf=V.lf, lr=V.lr, c_front=100e3, c_rear=160e3)
    speeds = np.linspace(5, 60, 5501)
    gains = [under.yaw_rate_gain(s) for s in speeds]
    assert speeds[int(np.argmax(gains))] == pytest.approx(under.characteristic_speed, abs=0.02)


def test_more_rear_cornering_stiffness_means_more_understeer_and_less_sideslip():
    soft = LinearSingleTrack(m=V.mass, lf=V.lf, lr=V.lr, c_front=120e3, c_rear=120e3)
    stiff = LinearSingleTrack(m=V.mass, lf=V.lf, lr=V.lr, c_front=120e3, c_rear=180e3)
    assert stiff.understeer_gradient > soft.understeer_gradient
    assert stiff.sideslip_per_ay(25.0) > soft.sideslip_per_ay(25.0)  # less negative beta
