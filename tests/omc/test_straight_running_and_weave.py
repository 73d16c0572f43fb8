"""Straight-running drift and weave OMC against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.omc import extract, omc_names
from tests.omc.synthetic import assert_rows_match_single, fail, make_run, mirrored

pytestmark = pytest.mark.filterwarnings("error")

DT = 0.01


# ------------------------------------------------------------------ straight running
T_SR = 2.0
V = 100 / 3.6
# (v_x [m/s], v_y [m/s] constant crab after t_event, heading ψ0 [rad], origin, final r [rad/s])
SR_CASES = [
    (V, 0.05, 0.0, (0.0, 0.0), 0.0),
    (V, -0.12, 0.8, (50.0, -30.0), 0.0),
    (25.0, 0.02, -2.5, (10.0, 10.0), 0.004),
]


def sr_run(t_end: float = 8.0):
    t = np.round(np.arange(round(t_end / DT) + 1) * DT, 10)
    tau = t - T_SR
    sig = {k: [] for k in ("X", "Y", "psi", "s", "r")}
    for vx, vy, psi0, (x0, y0), r_end in SR_CASES:
        speed = math.hypot(vx, vy)
        # before t_event: straight along ψ0 - 0.3 rad without crab, ending at the origin
        before = tau < 0
        h = np.where(before, psi0 - 0.3, psi0)
        fwd = np.where(before, speed * tau, vx * tau)
        lat = np.where(before, 0.0, vy * tau)
        sig["X"].append(x0 + fwd * np.cos(h) - lat * np.sin(h))
        sig["Y"].append(y0 + fwd * np.sin(h) + lat * np.cos(h))
        sig["psi"].append(h)
        sig["s"].append(speed * t)
        sig["r"].append(np.where(t > t_end - 2.5, r_end, -0.01))
    meta = {"t_event": T_SR, "speed": V}
    return make_run("straight_running", t, {k: np.array(v) for k, v in sig.items()}, meta)


def test_drift_per_100_m_and_final_yaw_rate():
    run = sr_run()
    res = extract(run, omc_names("straight_running"))
    for i, (vx, vy, _, _, r_end) in enumerate(SR_CASES):
        assert res.column("sr_drift")[i] == pytest.approx(vy / math.hypot(vx, vy), rel=1e-9)
        assert res.column("sr_yaw_rate")[i] == pytest.approx(r_end, abs=1e-15)
    assert_rows_match_single(run, res)
    np.testing.assert_allclose(extract(mirrored(run)).values, -res.values, rtol=1e-9, atol=1e-15)
    out = extract(fail(run, 2, 3.0))
    assert np.all(np.isnan(out.values[2]))
    np.testing.assert_array_equal(out.values[:2], res.values[:2])


def test_drift_needs_100_m():
    res = extract(sr_run(t_end=4.5), ["sr_drift", "sr_yaw_rate"])
    assert np.all(np.isnan(res.column("sr_drift")))
    assert "less than 100 m travelled" in res.reasons_of("sr_drift")[0]
    assert np.all(np.isfinite(res.column("sr_yaw_rate")))


# ------------------------------------------------------------------ weave
T_START = 0.5  # sine starts
# (A [rad], f [Hz], a_y gain [(m/s^2)/rad], phase lag φ [rad], a_y offset [m/s^2],
#  yaw gain [1/s], yaw lag [rad])
WEAVE_CASES = [
    (math.radians(20), 0.2, 6.0, 0.25, 0.0, 0.30, 0.10),
    (math.radians(15), 0.2, 8.0, 0.40, 0.1, 0.35, 0.15),
    (math.radians(25), 0.25, 5.0, 0.15, -0.05, 0.25, 0.05),
]


def weave_run(t_end: float = 23.0):
    t = np.round(np.arange(round(t_end / DT) + 1) * DT, 10)
    sig = {k: [] for k in ("delta_h", "ay", "r")}
    t_event = []
    for amp, f, g, phi, off, gr, phr in WEAVE_CASES:
        w = 2 * np.pi * f
        th = w * (t - T_START)
        t_ev = T_START + 1 / f  # one settling period
        settle = t < t_ev  # a different response while settling: must be ignored
        on = t >= T_START
        sig["delta_h"].append(np.where(on, amp * np.sin(th), 0.0))
        ay = g * amp * np.sin(th - phi) + off
        sig["ay"].append(np.where(settle, 0.5 * ay + 0.3, ay))
        sig["r"].append(np.where(on, gr * amp * np.sin(th - phr), 0.0))
        t_event.append(t_ev)
    meta = {"t_event": np.array(t_event), "t_event0": T_START,
            "frequency": np.array([c[1] for c in WEAVE_CASES]), "speed": V}  # fmt: skip
    return make_run("weave", t, {k: np.array(v) for k, v in sig.items()}, meta)


@pytest.fixture(scope="module")
def weave():
    run = weave_run()
    return run, extract(run, omc_names("weave"))


def test_weave_sensitivity_gain_and_lag(weave):
    run, res = weave
    for i, (_, f, g, phi, _, gr, _) in enumerate(WEAVE_CASES):
        # record after t_event is 3.x periods: only whole periods give g cos φ
        assert (run.t[-1] - run.meta["t_event"][i]) * f % 1 > 0.2
        assert res.column("weave_sensitivity")[i] == pytest.approx(g * math.cos(phi), rel=1e-6)
        assert res.column("weave_yaw_gain")[i] == pytest.approx(gr, rel=1e-6)
        assert res.column("weave_ay_lag")[i] == pytest.approx(phi / (2 * np.pi * f), abs=1e-6)


def test_weave_hysteresis_width_at_zero_ay(weave):
    _, res = weave
    for i, (amp, _, g, phi, off, _, _) in enumerate(WEAVE_CASES):
        eps = math.asin(off / (g * amp))  # an offset moves the zero crossings
        width = 2 * amp * math.sin(phi) * math.cos(eps)
        # linear interpolation at the crossings: error ~ A ω² sin φ dt² / 8 ~ 1e-5 relative
        assert res.column("weave_hysteresis")[i] == pytest.approx(width, rel=5e-5)


def test_weave_rows_mirror_failure_and_short(weave):
    run, res = weave
    assert_rows_match_single(run, res)
    mir = extract(mirrored(run)).values
    np.testing.assert_allclose(mir, res.values, rtol=1e-9, atol=1e-12)  # loop width too
    out = extract(fail(run, 1, 12.0))
    assert np.all(np.isnan(out.values[1]))
    np.testing.assert_array_equal(out.values[[0, 2]], res.values[[0, 2]])
    short = extract(weave_run(t_end=9.0), ["weave_sensitivity"])
    assert np.isnan(short.values[0, 0])
    assert "less than one whole period" in short.reasons[0, 0]
