"""First version of the batched double-track model: laws, linear range, isolation of failures."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from sim.vehicle.double_track import STATUS_NONFINITE, STATUS_OK, simulate
from sim.vehicle.linear_single_track import LinearSingleTrack
from sim.vehicle.parameters import VehicleParameters
from tests.paths import MF61_TIR
from tests.symmetric_tire import symmetric

V0 = 25.0
DT = 1e-3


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


def ramp_to(angle_deg: float, duration: float, rise: float = 1.0) -> np.ndarray:
    t = np.arange(round(duration / DT) + 1) * DT
    return np.deg2rad(angle_deg) * np.clip(t / rise, 0.0, 1.0)


def test_straight_running_without_steer_stays_straight(tire, car):
    res = simulate(tire, car, np.zeros(3001), V0)
    s = res.signals
    assert res.status.tolist() == [STATUS_OK]
    assert np.max(np.abs(s["vy"])) < 1e-9 and np.max(np.abs(s["r"])) < 1e-9
    assert s["vx"][0, -1] == pytest.approx(V0, abs=0.05), "speed controller holds the speed"
    assert s["Y"][0, -1] == pytest.approx(0.0, abs=1e-9)


def test_mirrored_steering_gives_mirrored_response(tire, car):
    dh = ramp_to(20.0, 3.0)
    left = simulate(tire, car, dh, V0).signals
    right = simulate(tire, car, -dh, V0).signals
    for name in ("vy", "r", "ay", "beta", "roll", "Y"):
        np.testing.assert_allclose(right[name], -left[name], rtol=1e-4, atol=1e-7, err_msg=name)
    np.testing.assert_allclose(right["Fz_fl"], left["Fz_fr"], rtol=1e-6)


def test_steady_state_matches_linear_single_track_in_the_linear_range(tire, car):
    """Small steer (a_y ~ 1 m/s^2): yaw-rate and side-slip gains of the linear model within 5 %.

    The linear model uses the axle cornering stiffnesses 2 |Kya(Fz_static)| and the pneumatic
    trails t(Fz_static) of the same tire (the aligning torques shorten the front and lengthen
    the rear yaw-moment arm: without them beta/delta is 7 % off here).
    """
    dh = ramp_to(4.0, 5.0)
    s = simulate(tire, car, dh, V0).signals
    front, rear = car.static_axle_loads
    ref = evaluate(tire, np.array([[front / 2, rear / 2]]), 0.0, 0.0, 0.0, V0, extras=False)
    ky, trail = np.abs(ref.Kya[0]), ref.t[0]
    lin = LinearSingleTrack(car.mass, car.lf, car.lr, 2 * ky[0], 2 * ky[1], trail[0], trail[1])
    delta = dh[-1] / car.steering_ratio
    vx = s["vx"][0, -1]
    assert 0.5 < s["ay"][0, -1] < 1.5
    assert s["r"][0, -1] / delta == pytest.approx(lin.yaw_rate_gain(vx), rel=0.05)
    assert s["beta"][0, -1] / delta == pytest.approx(lin.sideslip_gain(vx), rel=0.05)
    # steady state reached: yaw rate constant over the last second
    r = s["r"][0]
    assert abs(r[-1] - r[-101]) < 1e-3 * abs(r[-1])


def test_failed_individual_is_frozen_without_disturbing_the_others(tire, car):
    broken = tire.tile(2).replace(PCY1=np.array([tire["PCY1"][0], np.nan]))
    dh = ramp_to(30.0, 2.0)
    both = simulate(broken, car, dh, V0)
    alone = simulate(tire, car, dh, V0)
    assert both.status.tolist() == [STATUS_OK, STATUS_NONFINITE]
    assert both.reasons[1] == "state became non-finite"
    for name, value in alone.signals.items():
        np.testing.assert_array_equal(both.signals[name][0], value[0], err_msg=name)
    assert np.isnan(both.signals["r"][1, -1])
