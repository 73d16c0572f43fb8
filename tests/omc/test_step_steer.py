"""Step steer OMC against second-order (yaw) and first-order (a_y, β) step responses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sim.omc import extract, omc_names
from tests.omc.synthetic import VEHICLE, assert_rows_match_single, fail, make_run, mirrored

pytestmark = pytest.mark.filterwarnings("error")

DT = 0.005
T_EVENT = 1.0
T_END = 7.0
I_S = VEHICLE.steering_ratio

# (δ_H amplitude [rad], yaw gain [1/s], ζ, f_n [Hz], a_y gain [(m/s^2)/rad], T_ay [s],
#  β_ss [rad], T_β [s])
CASES = [
    (math.radians(40), 0.30, 0.50, 1.2, 4.0, 0.12, -0.010, 0.20),
    (math.radians(25), 0.25, 0.30, 1.2, 5.0, 0.08, 0.005, 0.15),
    (math.radians(60), 0.20, 1.20, 1.5, 3.0, 0.20, -0.020, 0.25),
]


def second_order_step(tau: np.ndarray, zeta: float, wn: float) -> np.ndarray:
    """Unit step response of ω_n² / (s² + 2ζω_n s + ω_n²), 0 for τ < 0."""
    tau = np.asarray(tau, dtype=float)
    tp = np.maximum(tau, 0.0)
    if zeta < 1:
        wd = wn * math.sqrt(1 - zeta**2)
        y = 1 - np.exp(-zeta * wn * tp) * (
            np.cos(wd * tp) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tp)
        )
    else:
        s1 = -wn * (zeta - math.sqrt(zeta**2 - 1))
        s2 = -wn * (zeta + math.sqrt(zeta**2 - 1))
        y = 1 + (s2 * np.exp(s1 * tp) - s1 * np.exp(s2 * tp)) / (s1 - s2)
    return np.where(tau > 0, y, 0.0)


def build(cases=CASES):
    t = np.round(np.arange(round(T_END / DT) + 1) * DT, 10)
    tau = t - T_EVENT
    sig = {k: [] for k in ("delta_h", "r", "ay", "beta")}
    for amp, gr, zeta, fn, ga, t_ay, beta_ss, t_b in cases:
        step = (tau >= 0).astype(float)
        sig["delta_h"].append(amp * step)
        sig["r"].append(gr * amp * second_order_step(tau, zeta, 2 * math.pi * fn))
        sig["ay"].append(ga * amp * step * (1 - np.exp(-np.maximum(tau, 0) / t_ay)))
        sig["beta"].append(beta_ss * np.sign(amp) * step * (1 - np.exp(-np.maximum(tau, 0) / t_b)))
    meta = {"t_event": T_EVENT, "speed": 80 / 3.6, "delta_h_amplitude": [c[0] for c in cases]}
    return make_run(
        "step_steer", t, {k: np.array(v) for k, v in sig.items()}, meta, {"steady_window": 1.0}
    )


@pytest.fixture(scope="module")
def run():
    return build()


@pytest.fixture(scope="module")
def res(run):
    return extract(run, omc_names("step_steer"))


def test_steady_state_gains(res):
    for i, (amp, gr, _, _, ga, _, beta_ss, _) in enumerate(CASES):
        assert res.column("step_yaw_gain")[i] == pytest.approx(gr, rel=1e-5)
        assert res.column("step_ay_gain")[i] == pytest.approx(ga, rel=1e-9)
        assert res.column("step_beta_gain")[i] == pytest.approx(beta_ss / (amp / I_S), rel=1e-9)


def test_overshoot_and_peak_time_of_the_second_order_response(res):
    for i in (0, 1):
        _, _, zeta, fn, *_ = CASES[i]
        wd = 2 * math.pi * fn * math.sqrt(1 - zeta**2)
        overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
        # parabolic vertex: ~1 % of dt; a sample-grid peak would be off by up to dt/2
        assert res.column("step_yaw_peak_time")[i] == pytest.approx(math.pi / wd, abs=1e-4)
        assert res.column("step_yaw_overshoot")[i] == pytest.approx(overshoot, rel=1e-5)
        beta_ss = CASES[i][6]
        assert res.column("tb_value")[i] == pytest.approx(math.pi / wd * beta_ss, rel=1e-4)


def test_response_times_against_fine_reference(res):
    for i, (_, _, zeta, fn, _, t_ay, _, _) in enumerate(CASES):
        wn = 2 * math.pi * fn
        t90 = brentq(
            lambda x, z=zeta, w=wn: second_order_step(np.array([x]), z, w)[0] - 0.9, 1e-9, 5.0
        )
        # linear interpolation between samples: error ~ ω_n dt²/8 << 1e-4 s
        assert res.column("step_yaw_response_time")[i] == pytest.approx(t90, abs=1e-4)
        assert res.column("step_ay_response_time")[i] == pytest.approx(
            t_ay * math.log(10), abs=1e-4
        )


def test_no_overshoot_gives_zero_and_missing_peak_time(res):
    assert res.column("step_yaw_overshoot")[2] == 0.0
    for name in ("step_yaw_peak_time", "tb_value"):
        assert np.isnan(res.column(name)[2])
        assert res.reasons_of(name)[2].startswith(f"{name}: no yaw-rate overshoot")


def test_run_too_short_is_missing(run):
    short = make_run(
        "step_steer",
        run.t[: round(2.5 / DT)],
        {k: v[:, : round(2.5 / DT)] for k, v in run.signals.items()},
        run.meta,
        run.settings,
    )
    out = extract(short, ["step_yaw_gain", "step_yaw_response_time"])
    assert np.all(np.isnan(out.values))
    assert all("run too short" in r for r in out.reasons.ravel())


def test_vectorised_rows_equal_single_runs(run, res):
    assert_rows_match_single(run, res)


def test_right_turn_and_failed_individual(run, res):
    np.testing.assert_allclose(extract(mirrored(run)).values, res.values, rtol=1e-12)
    out = extract(fail(run, 1, 2.0, "state became non-finite"))
    assert np.all(np.isnan(out.values[1]))
    assert set(out.reasons[1]) == {"state became non-finite"}
    np.testing.assert_array_equal(out.values[[0, 2]], res.values[[0, 2]])
