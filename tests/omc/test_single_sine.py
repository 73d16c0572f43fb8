"""Single-sine OMC: responses that are delayed, scaled copies of the input.

With y(t) = G δ_H(t - τ) the peak gain is G and both half-wave lags are τ exactly;
delays are not multiples of the sample interval, so sub-sample peaks are needed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.omc import extract, omc_names
from tests.omc.synthetic import assert_rows_match_single, fail, make_run, mirrored

pytestmark = pytest.mark.filterwarnings("error")

DT = 0.01
T_EVENT = 1.0
T_END = 6.0

# (A [rad], f [Hz], G_r [1/s], τ_r [s], G_a [(m/s^2)/rad], τ_a [s], G_β [-], τ_β [s])
CASES = [
    (math.radians(60), 0.5, 0.25, 0.1234, 3.0, 0.1876, 0.05, 0.2511),
    (math.radians(30), 0.5, 0.31, 0.0567, 4.5, 0.0921, 0.03, 0.1503),
    (math.radians(45), 1.0, 0.20, 0.0733, 2.5, 0.1377, 0.04, 0.0999),
]


def one_period(t: np.ndarray, amp: float, f: float) -> np.ndarray:
    tau = t - T_EVENT
    return np.where((tau >= 0) & (tau <= 1 / f), amp * np.sin(2 * np.pi * f * tau), 0.0)


def build():
    t = np.round(np.arange(round(T_END / DT) + 1) * DT, 10)
    sig = {k: [] for k in ("delta_h", "r", "ay", "beta")}
    for amp, f, gr, tr, ga, ta, gb, tb in CASES:
        sig["delta_h"].append(one_period(t, amp, f))
        sig["r"].append(gr * one_period(t - tr, amp, f))
        sig["ay"].append(ga * one_period(t - ta, amp, f))
        sig["beta"].append(-gb * one_period(t - tb, amp, f))
    meta = {
        "t_event": T_EVENT,
        "frequency": np.array([c[1] for c in CASES]),
        "delta_h_amplitude": np.array([c[0] for c in CASES]),
        "speed": 80 / 3.6,
    }
    return make_run("single_sine", t, {k: np.array(v) for k, v in sig.items()}, meta)


@pytest.fixture(scope="module")
def run():
    return build()


@pytest.fixture(scope="module")
def res(run):
    return extract(run, omc_names("single_sine"))


def test_gains_and_lags_equal_the_delays(res):
    for i, (amp, _, gr, tr, ga, ta, gb, _) in enumerate(CASES):
        assert res.column("sine_yaw_gain")[i] == pytest.approx(gr, rel=1e-5)
        assert res.column("sine_ay_gain")[i] == pytest.approx(ga, rel=1e-5)
        # sample-grid peaks would be off by up to dt/2 = 5 ms
        for name, tau in (
            ("sine_yaw_lag", tr), ("sine_yaw_lag2", tr), ("sine_ay_lag", ta), ("sine_ay_lag2", ta),
        ):  # fmt: skip
            assert res.column(name)[i] == pytest.approx(tau, abs=1e-5), name
        assert res.column("sine_beta_peak")[i] == pytest.approx(gb * amp, rel=1e-5)


def test_record_too_short_is_missing(run):
    n = round(2.1 / DT)
    short = make_run(
        "single_sine", run.t[:n], {k: v[:, :n] for k, v in run.signals.items()}, run.meta
    )
    out = extract(short, ["sine_yaw_lag", "sine_yaw_gain"])
    assert np.all(np.isnan(out.values[:2]))
    assert "record ends before" in out.reasons[0, 0]


def test_response_without_a_peak_is_missing():
    t = np.round(np.arange(601) * DT, 10)
    dh = one_period(t, 0.5, 0.5)
    r = np.where(t > T_EVENT, 0.05 * (t - T_EVENT), 0.0)  # monotonic: no half-wave peak
    run = make_run(
        "single_sine", t, {"delta_h": dh, "r": r}, {"t_event": T_EVENT, "frequency": 0.5}
    )
    out = extract(run, ["sine_yaw_lag", "sine_yaw_lag2"])
    assert np.all(np.isnan(out.values))
    assert "no distinct first-half-wave yaw-rate peak" in out.reasons[0, 0]


def test_vectorised_rows_mirror_and_failure(run, res):
    assert_rows_match_single(run, res)
    np.testing.assert_allclose(extract(mirrored(run)).values, res.values, rtol=1e-12)
    out = extract(fail(run, 2, 1.5))
    assert np.all(np.isnan(out.values[2])) and set(out.reasons[2]) == {"spin-out"}
    np.testing.assert_array_equal(out.values[:2], res.values[:2])
