"""Straight-line braking and braking-in-turn OMC against constant-deceleration kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.omc import extract, omc_names
from tests.omc.synthetic import assert_rows_match_single, fail, make_run, mirrored

pytestmark = pytest.mark.filterwarnings("error")

DT = 0.01
V_NOM = 100 / 3.6
STOP = 1.0


# ------------------------------------------------------------------ straight-line braking
T_BRAKE = 0.5
# (initial speed [m/s], deceleration [m/s^2], drift angle [rad], heading [rad], origin [m])
BRAKE_CASES = [
    (V_NOM, 9.0, 0.002, 0.0, (0.0, 0.0)),
    (26.0, 10.0, -0.004, 0.3, (100.0, -50.0)),
    (V_NOM + 0.7, 8.0, 0.0, -1.2, (-20.0, 5.0)),
]


def brake_run(cases=BRAKE_CASES, t_end: float = 5.0):
    t = np.round(np.arange(round(t_end / DT) + 1) * DT, 10)
    tau = np.maximum(t - T_BRAKE, 0.0)
    sig = {k: [] for k in ("vx", "s", "X", "Y", "psi", "ax")}
    for v0, a, drift, psi0, (x0, y0) in cases:
        v = v0 - a * tau
        s = v0 * np.minimum(t, T_BRAKE) + v0 * tau - 0.5 * a * tau**2
        stopped = np.flatnonzero(v < STOP)
        if stopped.size:  # normal end at the first sample below the stop speed
            end = stopped[0]
            v, s = v.copy(), s.copy()
            v[end + 1 :] = np.nan
            s[end + 1 :] = np.nan
        s_brake = v0 * T_BRAKE
        lat = drift * np.maximum(s - s_brake, 0.0)  # lateral drift along the path after onset
        sig["vx"].append(v)
        sig["s"].append(s)
        sig["X"].append(x0 + s * math.cos(psi0) - lat * math.sin(psi0))
        sig["Y"].append(y0 + s * math.sin(psi0) + lat * math.cos(psi0))
        sig["psi"].append(np.full(t.size, psi0))
        sig["ax"].append(np.where(t >= T_BRAKE, -a, 0.0))
    meta = {"t_event": T_BRAKE, "speed": V_NOM}
    return make_run(
        "straight_braking", t, {k: np.array(v) for k, v in sig.items()}, meta, {"stop_speed": STOP}
    )


@pytest.fixture(scope="module")
def brake():
    run = brake_run()
    return run, extract(run, omc_names("straight_braking"))


def test_stopping_distance_corrected_to_nominal_speed(brake):
    _, res = brake
    for i, (_, a, *_) in enumerate(BRAKE_CASES):
        assert res.column("stopping_distance")[i] == pytest.approx(V_NOM**2 / (2 * a), rel=1e-9)
        assert res.column("mfdd")[i] == pytest.approx(a, rel=1e-4)
    assert BRAKE_CASES[1][0] != V_NOM, "one run starts off the nominal speed"


def test_lateral_drift_at_stop(brake):
    run, res = brake
    for i, (v0, a, drift, *_) in enumerate(BRAKE_CASES):
        last = np.flatnonzero(np.isfinite(run.signals["vx"][i]))[-1]
        v_last = v0 - a * (run.t[last] - T_BRAKE)
        travelled = (v0**2 - v_last**2) / (2 * a)
        assert res.column("braking_lateral_drift")[i] == pytest.approx(drift * travelled, abs=1e-9)


def test_not_stopping_is_missing():
    run = brake_run([(V_NOM, 4.0, 0.0, 0.0, (0.0, 0.0))], t_end=4.0)
    res = extract(run, ["stopping_distance", "mfdd", "braking_lateral_drift"])
    assert np.all(np.isnan(res.values))
    assert "did not stop" in res.reasons_of("stopping_distance")[0]
    assert "never falls to 0.1 v0" in res.reasons_of("mfdd")[0]


def test_braking_rows_and_failure(brake):
    run, res = brake
    assert_rows_match_single(run, res)
    out = extract(fail(run, 1, 1.5, "wheel lock"))
    assert np.all(np.isnan(out.values[1])) and set(out.reasons[1]) == {"wheel lock"}
    np.testing.assert_array_equal(out.values[[0, 2]], res.values[[0, 2]])


# ------------------------------------------------------------------ braking in a turn
T0 = 3.0
T_EVAL = 1.0
# (speed [m/s], R0 [m], R1 [m] after onset, decel [m/s^2], β0 [rad], dβ/dt [rad/s])
BIT_CASES = [
    (22.0, 100.0, 120.0, 4.0, -0.01, 0.02),
    (20.0, 80.0, 70.0, 6.0, 0.005, -0.01),
    (25.0, 125.0, 125.0, 2.0, -0.02, 0.0),
]


def bit_run(cases=BIT_CASES, t_end: float = 5.0):
    """Circle R0 up to T0, then (braking at constant deceleration) a circle R1 tangent to it."""
    t = np.round(np.arange(round(t_end / DT) + 1) * DT, 10)
    after = t > T0 + 1e-9
    tau = np.where(after, t - T0, 0.0)
    sig = {k: [] for k in ("r", "beta", "X", "Y", "psi", "vx", "vy", "ax")}
    for v0, r0, r1, a, b0, db in cases:
        v = v0 - a * tau
        arc = v0 * np.minimum(t, T0) + v0 * tau - 0.5 * a * tau**2
        arc0 = v0 * T0
        chi0 = arc0 / r0
        p0 = np.array([r0 * math.sin(chi0), r0 - r0 * math.cos(chi0)])  # centre (0, R0)
        c1 = p0 + r1 * np.array([-math.sin(chi0), math.cos(chi0)])
        chi = np.where(after, chi0 + (arc - arc0) / r1, arc / r0)
        x = np.where(after, c1[0] + r1 * np.sin(chi), r0 * np.sin(chi))
        y = np.where(after, c1[1] - r1 * np.cos(chi), r0 - r0 * np.cos(chi))
        beta = b0 + db * tau
        sig["r"].append(np.where(after, v / r1 - db, v0 / r0))
        sig["beta"].append(beta)
        sig["X"].append(x)
        sig["Y"].append(y)
        sig["psi"].append(chi - beta)
        sig["vx"].append(v * np.cos(beta))
        sig["vy"].append(v * np.sin(beta))
        sig["ax"].append(np.where(t >= T0, -a, 0.0))
    meta = {"t_event": T0, "speed": np.array([c[0] for c in cases]), "delta_h_amplitude": 0.5}
    settings = {"t_eval": T_EVAL, "decel": 4.0, "ay_initial": 5.0}
    return make_run("braking_in_turn", t, {k: np.array(v) for k, v in sig.items()}, meta, settings)


@pytest.fixture(scope="module")
def bit():
    run = bit_run()
    return run, extract(run, omc_names("braking_in_turn"))


def test_bit_yaw_ratio_beta_change_yaw_angle_and_decel(bit):
    _, res = bit
    for i, (v0, r0, r1, a, _, db) in enumerate(BIT_CASES):
        vn = v0 - a * T_EVAL
        assert res.column("bit_yaw_ratio")[i] == pytest.approx((vn / r1 - db) / (v0 / r0), rel=1e-9)
        assert res.column("bit_beta_change")[i] == pytest.approx(db * T_EVAL, abs=1e-12)
        arc = v0 * T_EVAL - 0.5 * a * T_EVAL**2
        dpsi = arc / r1 - db * T_EVAL - v0 / r0 * T_EVAL
        assert res.column("bit_yaw_angle_deviation")[i] == pytest.approx(dpsi, abs=1e-9)
        assert res.column("bit_mean_decel")[i] == pytest.approx(a, rel=1e-12)


def test_bit_path_deviation_law_of_cosines(bit):
    _, res = bit
    for i, (v0, r0, r1, a, _, _) in enumerate(BIT_CASES):
        theta = (v0 * T_EVAL - 0.5 * a * T_EVAL**2) / r1
        dist = math.sqrt(r1**2 + (r1 - r0) ** 2 - 2 * r1 * (r1 - r0) * math.cos(theta))
        assert res.column("bit_path_deviation")[i] == pytest.approx(dist - r0, abs=1e-8)
    dev = res.column("bit_path_deviation")
    assert dev[0] > 0.1 and dev[1] < -0.1 and abs(dev[2]) < 1e-8, "outwards positive"


def test_bit_mirror_rows_failure_and_short_record(bit):
    run, res = bit
    assert_rows_match_single(run, res)
    np.testing.assert_allclose(extract(mirrored(run)).values, res.values, rtol=1e-9, atol=1e-12)
    out = extract(fail(run, 0, 3.5))
    assert np.all(np.isnan(out.values[0]))
    np.testing.assert_array_equal(out.values[1:], res.values[1:])
    exact = extract(bit_run(t_end=T0 + T_EVAL), ["bit_yaw_ratio"])  # t_n = last sample
    np.testing.assert_allclose(exact.values[:, 0], res.column("bit_yaw_ratio"), rtol=1e-12)
    short = extract(bit_run(t_end=3.8), ["bit_yaw_ratio"])
    assert np.all(np.isnan(short.values)) and "record ends before t_n" in short.reasons[0, 0]
