"""Ramp steer OMC against closed-form quasi-steady characteristics.

The synthetic car has δ_H = K a_y exactly (K = i_s (L/v² + EG)), side slip
β = c a_y + d a_y³, roll φ = g a_y and r = a_y / v. a_y rises at k_a = 1.25 m/s³ and
then, per individual, keeps rising (linear), peaks on a parabola and spins, or
saturates exponentially (plateau).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.omc import extract, omc_names
from sim.omc.ramp_steer import SMOOTH_WINDOW
from tests.omc.synthetic import VEHICLE, assert_rows_match_single, fail, make_run, mirrored

pytestmark = pytest.mark.filterwarnings("error")

DT = 0.01
T_EVENT = 1.005  # between samples: the band [1, 4] m/s^2 holds midpoint-sampled a_y
T_END = 17.0
KA = 1.25  # a_y rise rate in the linear range [m/s^3]
C_BETA, D_BETA = -0.003, -2e-5  # β = c a_y + d a_y^3 [rad/(m/s^2)], [rad/(m/s^2)^3]
G_ROLL = 0.008  # [rad/(m/s^2)]
I_S, L = VEHICLE.steering_ratio, VEHICLE.length
HALF = round(0.5 * SMOOTH_WINDOW / DT)

# (speed [m/s], EG [rad/(m/s^2)], profile)
CASES = [
    (80 / 3.6, 0.003, ("linear",)),
    (80 / 3.6, -0.001, ("linear",)),
    (80 / 3.6, 0.002, ("peak", 6.5, 0.5)),
    (100 / 3.6, 0.002, ("plateau", 5.0, 8.0)),
    (60 / 3.6, 0.004, ("peak", 3.5, 0.5)),
]


def lateral_acceleration(tau: np.ndarray, profile: tuple) -> np.ndarray:
    """a_y(τ), τ = t - t_event (0 before the event)."""
    tau = np.maximum(tau, 0.0)
    ay = KA * tau
    if profile[0] == "peak":  # parabola a_peak - q (τ - τ_p)^2, tangent to the line at τ_1
        a_peak, q = profile[1:]
        tau1 = (a_peak - KA**2 / (4 * q)) / KA
        tau_p = tau1 + KA / (2 * q)
        ay = np.where(tau < tau1, ay, a_peak - q * (tau - tau_p) ** 2)
    elif profile[0] == "plateau":  # exponential approach to a_lim, tangent at τ_1
        a1, a_lim = profile[1:]
        tau1 = a1 / KA
        expo = a_lim - (a_lim - a1) * np.exp(-KA * (tau - tau1) / (a_lim - a1))
        ay = np.where(tau < tau1, ay, expo)
    return ay


def peak_time(profile: tuple) -> float:
    a_peak, q = profile[1:]
    return T_EVENT + (a_peak - KA**2 / (4 * q)) / KA + KA / (2 * q)


def gradient(v: float, eg: float) -> float:
    """Steering-wheel-angle gradient K [rad/(m/s^2)]."""
    return I_S * (L / v**2 + eg)


def build(cases=CASES):
    t = np.round(np.arange(round(T_END / DT) + 1) * DT, 10)
    tau = np.maximum(t - T_EVENT, 0.0)
    sig = {k: [] for k in ("delta_h", "ay", "beta", "roll", "r", "vx")}
    for v, eg, profile in cases:
        k = gradient(v, eg)
        ay = lateral_acceleration(tau, profile)
        beta = C_BETA * ay + D_BETA * ay**3
        if profile[0] == "peak":  # spin-out 1.5 s after the peak: fast β, wild a_y
            t_spin = peak_time(profile) + 1.5
            spin = np.maximum(t - t_spin, 0.0)
            beta = beta - math.radians(20.0) * spin
            ay = ay + 8.0 * spin
        sig["delta_h"].append(k * KA * tau)
        sig["ay"].append(ay)
        sig["beta"].append(beta)
        sig["roll"].append(G_ROLL * ay)
        sig["r"].append(ay / v)
        sig["vx"].append(np.full(t.size, v))
    signals = {k: np.array(v) for k, v in sig.items()}
    meta = {"t_event": T_EVENT, "speed": np.array([c[0] for c in cases])}
    settings = {"rate": KA * gradient(*CASES[0][:2]), "ay_fit_lo": 1.0, "ay_fit_hi": 4.0}
    return make_run("ramp_steer", t, signals, meta, settings)


def uniform_moment(k: int, lo: float = 1.0, hi: float = 4.0) -> float:
    """E[a^k] for a uniform on [lo, hi]."""
    return (hi ** (k + 1) - lo ** (k + 1)) / ((k + 1) * (hi - lo))


@pytest.fixture(scope="module")
def run():
    return build()


@pytest.fixture(scope="module")
def res(run):
    return extract(run, omc_names("ramp_steer"))


def test_gradients_in_the_fit_band(res):
    var = uniform_moment(2) - uniform_moment(1) ** 2
    cov13 = uniform_moment(4) - uniform_moment(1) * uniform_moment(3)
    dbeta = C_BETA + D_BETA * cov13 / var  # LS slope of the cubic over a uniform band
    assert abs(dbeta - C_BETA) > 0.1 * abs(C_BETA), "the cubic term must matter"
    ok = [0, 1, 2, 3]
    for i in ok:
        v, eg, _ = CASES[i]
        k = gradient(v, eg)
        assert res.column("ddeltah_day")[i] == pytest.approx(k, rel=1e-9)
        assert res.column("understeer_gradient")[i] == pytest.approx(eg, rel=1e-7)
        assert res.column("dbeta_day")[i] == pytest.approx(dbeta, rel=2e-4)
        assert res.column("roll_gradient")[i] == pytest.approx(G_ROLL, rel=1e-9)
        assert res.column("yaw_gain_ramp")[i] == pytest.approx(1 / (k * v), rel=1e-9)


def test_characteristic_and_critical_speed(res):
    vch, vcrit = res.column("characteristic_speed"), res.column("critical_speed")
    assert vch[0] == pytest.approx(math.sqrt(L / 0.003), rel=1e-6)
    assert np.isnan(vch[1]) and "oversteer" in res.reasons_of("characteristic_speed")[1]
    assert vcrit[1] == pytest.approx(math.sqrt(L / 0.001), rel=1e-6)
    assert np.isnan(vcrit[0]) and res.reasons_of("critical_speed")[0].startswith("critical_speed:")


def test_side_slip_ratio_and_steering_angle_at_4_and_7(res):
    for i in range(4):
        v, eg, _ = CASES[i]
        k = gradient(v, eg)
        b4 = 4 * C_BETA + 64 * D_BETA
        assert res.column("beta_delta_4")[i] == pytest.approx(b4 / (4 * k / I_S), rel=1e-6)
        assert res.column("delta_h_4")[i] == pytest.approx(4 * k, rel=1e-9)
    b7 = 7 * C_BETA + 343 * D_BETA
    for i in (0, 1):
        k = gradient(*CASES[i][:2])
        assert res.column("beta_delta_7")[i] == pytest.approx(b7 / (7 * k / I_S), rel=1e-6)
    # plateau: a_y = 7 on the exponential part, δ_H still linear in time
    v, eg, (_, a1, a_lim) = CASES[3]
    tau7 = a1 / KA + (a_lim - a1) / KA * math.log((a_lim - a1) / (a_lim - 7.0))
    delta7 = gradient(v, eg) * KA * tau7 / I_S
    assert res.column("beta_delta_7")[3] == pytest.approx(b7 / delta7, rel=1e-5)
    # the car that peaks at 6.5 m/s^2 never reaches 7
    assert np.isnan(res.column("beta_delta_7")[2])
    assert "does not reach 7 m/s^2" in res.reasons_of("beta_delta_7")[2]


def test_ay_max_smoothed_peak_before_the_spin(res):
    _, _, (_, a_peak, q) = CASES[2]
    # centred mean of a - q (t - t_p)^2 over 2h+1 samples centred on t_p
    expected = a_peak - q * DT**2 * HALF * (HALF + 1) / 3
    assert res.column("ay_max")[2] == pytest.approx(expected, abs=1e-9)
    assert res.column("ay_max")[2] != pytest.approx(a_peak + 8.0, abs=1.0), "spike ignored"
    _, _, (_, a_peak5, q5) = CASES[4]
    assert res.column("ay_max")[4] == pytest.approx(a_peak5 - q5 * DT**2 * HALF * (HALF + 1) / 3)


def test_ay_max_plateau_and_still_rising(run, res):
    t = run.t
    ay = lateral_acceleration(t - T_EVENT, CASES[3][2])
    assert res.column("ay_max")[3] == pytest.approx(np.mean(ay[-(2 * HALF + 1) :]), abs=1e-9)
    for i in (0, 1):
        assert np.isnan(res.column("ay_max")[i])
        assert "still rising" in res.reasons_of("ay_max")[i]


def test_fit_band_not_reached_is_missing_with_reason(res):
    for name in ("ddeltah_day", "dbeta_day", "understeer_gradient", "characteristic_speed"):
        assert np.isnan(res.column(name)[4])
        assert res.reasons_of(name)[4].startswith(f"{name}:")
    assert "fit band" in res.reasons_of("ddeltah_day")[4]
    assert np.isnan(res.column("beta_delta_4")[4])
    present = ~np.isnan(res.values)
    assert np.all(res.reasons[present] == "")
    assert np.all(res.reasons[~present] != "")


def test_vectorised_rows_equal_single_runs(run, res):
    assert_rows_match_single(run, res)


def test_right_turn_gives_the_same_criteria(run, res):
    right = extract(mirrored(run), list(res.names))
    np.testing.assert_allclose(right.values, res.values, rtol=1e-12)


def test_failed_individual_does_not_disturb_the_others(run, res):
    bad = fail(run, 0, 3.0, "spin-out (|beta| > 0.5 rad)")
    out = extract(bad, list(res.names))
    assert np.all(np.isnan(out.values[0]))
    assert set(out.reasons[0]) == {"spin-out (|beta| > 0.5 rad)"}
    np.testing.assert_array_equal(out.values[1:], res.values[1:])
    np.testing.assert_array_equal(out.reasons[1:], res.reasons[1:])


def test_normal_end_with_nan_tail_counts_as_limit(run):
    """A run that the maneuver ends normally (NaN tail, status 0) has reached its limit."""
    one = build([CASES[0]])
    sig = {k: v.copy() for k, v in one.signals.items()}
    cut = one.t > 7.0
    for v in sig.values():
        v[:, cut] = np.nan
    cut_run = make_run("ramp_steer", one.t, sig, one.meta, one.settings)
    out = extract(cut_run, ["ay_max", "beta_delta_4"])
    ay = KA * (one.t - T_EVENT)
    last = np.flatnonzero(~cut)[-1]
    assert out.column("ay_max")[0] == pytest.approx(np.mean(ay[last - 2 * HALF : last + 1]))
    assert np.isfinite(out.column("beta_delta_4")[0])
