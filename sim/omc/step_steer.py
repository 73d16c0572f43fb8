"""Step steer (ISO 7401 step input): steady-state gains, response and peak times, overshoot.

Time origin ``t_event`` = 50 % of the final steering-wheel angle. Steady state: the
mean over the last ``steady_window`` seconds (setting, default 1 s) of the finite
record, which must start at least ``MIN_SETTLE`` = 1 s after ``t_event``. Responses
are mirrored to a left turn (multiplied by the sign of δ_H,ss).
"""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row, setting
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "step_steer"
#: Minimum time from t_event to the start of the steady-state window [s].
MIN_SETTLE = 1.0
#: Response level of the response times (fraction of the steady state).
RESPONSE_LEVEL = 0.9
#: Smallest relative overshoot that counts as a peak (0.1 %).
OVERSHOOT_MIN = 1e-3

SIGNALS = ("delta_h", "r", "ay", "beta")
_DEG = 180.0 / math.pi


def _response(
    y: np.ndarray,
    y_ss: np.ndarray,
    side: np.ndarray,
    k_ev: np.ndarray,
    k_ss0: np.ndarray,
    k_end: np.ndarray,
    t0: float,
    dt: float,
    t_event: np.ndarray,
) -> dict[str, np.ndarray]:
    """Response time, peak time and overshoot of one response (mirrored by ``side``)."""
    b = y.shape[0]
    ys = side[:, None] * y
    yss = side * y_ss
    f_resp, found = so.first_crossing(ys, RESPONSE_LEVEL * yss, np.zeros(b, np.intp), k_end)
    k_pk, any_pk = so.masked_argmax(ys, so.window(y.shape[1], k_ev, k_ss0))
    interior = any_pk & (k_pk > k_ev) & (k_pk < k_ss0 - 1)
    above = so.take(ys, k_pk) > (1.0 + OVERSHOOT_MIN) * yss
    off, y_pk = so.parabolic_vertex(ys, k_pk)
    peak = interior & above
    return {
        "response_time": t0 + f_resp * dt - t_event,
        "response_found": found,
        "peak_time": t0 + (k_pk + off) * dt - t_event,
        "peak": peak,
        "unsettled": any_pk & above & ~interior,
        "overshoot": np.where(peak, (y_pk - yss) / yss, 0.0),
        "wrong_sign": ~(yss > 0),
    }


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["r"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    i_s = run.vehicle.steering_ratio
    t_event = per_row(run, "t_event")
    width = setting(run, "steady_window", 1.0)
    table = CriterionTable(b)

    k_end = so.valid_until(*sig.values())
    m = max(2, round(width / dt))
    k_ss0 = k_end - m
    short = (k_ss0 < 0) | (t0 + k_ss0 * dt < t_event + MIN_SETTLE)
    ss = so.window(n, k_ss0, k_end)
    mean = {k: so.masked_mean(v, ss)[0] for k, v in sig.items()}
    dh_ss = mean["delta_h"]
    side = np.sign(dh_ss)
    no_steer = side == 0
    side[no_steer] = 1.0
    too_short = (
        short,
        f"run too short: steady window must start >= {MIN_SETTLE:g} s after t_event",
    )
    zero = (no_steer, "steady-state steering-wheel angle is zero")
    k_ev = so.time_index(t_event, t0, dt, n, "ceil")

    table.put("step_yaw_gain", mean["r"] / dh_ss, too_short, zero)
    table.put("step_ay_gain", mean["ay"] / dh_ss, too_short, zero)
    table.put("step_beta_gain", mean["beta"] / (dh_ss / i_s), too_short, zero)

    yaw = _response(sig["r"], mean["r"], side, k_ev, k_ss0, k_end, t0, dt, t_event)
    acc = _response(sig["ay"], mean["ay"], side, k_ev, k_ss0, k_end, t0, dt, t_event)
    for name, res, what in (
        ("step_yaw_response_time", yaw, "yaw rate"),
        ("step_ay_response_time", acc, "a_y"),
    ):
        table.put(
            name,
            res["response_time"],
            too_short,
            zero,
            (res["wrong_sign"], f"steady-state {what} is zero or opposite to the steering"),
            (~res["response_found"], f"{what} never reaches {RESPONSE_LEVEL:.0%} of steady state"),
        )
    wrong = (yaw["wrong_sign"], "steady-state yaw rate is zero or opposite to the steering")
    unsettled = (yaw["unsettled"], "yaw rate still rising into the steady-state window")
    no_peak = (~yaw["peak"], f"no yaw-rate overshoot (peak <= {OVERSHOOT_MIN:.1%} above r_ss)")
    table.put("step_yaw_overshoot", yaw["overshoot"], too_short, zero, wrong, unsettled)
    table.put("step_yaw_peak_time", yaw["peak_time"], too_short, zero, wrong, unsettled, no_peak)
    table.put(
        "tb_value",
        yaw["peak_time"] * side * mean["beta"],
        too_short,
        zero,
        wrong,
        unsettled,
        (~yaw["peak"], "no yaw-rate overshoot peak, so no peak time"),
    )
    return table


EXTRACTOR = Extractor(MANEUVER, SIGNALS, ("t_event",), ("t_event",), _compute)

_SS = "steady state = mean over the last steady_window (default 1 s) of the record"

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "step_yaw_gain", "(ψ̇/δ_H)_ss", "1/s", "1/s", 1.0,
            f"Steady-state yaw-velocity gain r_ss / δ_H,ss (steering-wheel basis), {_SS}.",
        ),
        (
            "step_ay_gain", "(a_y/δ_H)_ss", "(m/s^2)/rad", "(m/s^2)/deg", math.pi / 180,
            f"Steady-state lateral-acceleration gain a_y,ss / δ_H,ss, {_SS}.",
        ),
        (
            "step_beta_gain", "(β/δ)_ss", "-", "-", 1.0,
            f"Steady-state side-slip gain β_ss / (δ_H,ss / i_s) (road-wheel basis), {_SS}.",
        ),
        (
            "step_yaw_response_time", "T_ψ̇", "s", "s", 1.0,
            "Yaw-rate response time: from t_event (50 % of the final δ_H) to the first time "
            "r reaches 90 % of r_ss, linearly interpolated between samples.",
        ),
        (
            "step_ay_response_time", "T_ay", "s", "s", 1.0,
            "Lateral-acceleration response time: from t_event to the first time a_y reaches "
            "90 % of a_y,ss, linearly interpolated between samples.",
        ),
        (
            "step_yaw_peak_time", "T_ψ̇,max", "s", "s", 1.0,
            "Yaw-rate peak response time: from t_event to the maximum of r between t_event "
            "and the steady-state window (parabolic sub-sample vertex); missing if that "
            "maximum is not an interior peak more than 0.1 % above r_ss (no overshoot).",
        ),
        (
            "step_yaw_overshoot", "U_ψ̇", "-", "%", 100.0,
            "Yaw-rate overshoot (r_max - r_ss) / r_ss with r_max the parabolic peak value "
            "(see step_yaw_peak_time); 0 if there is no overshoot peak; missing if r is "
            "still rising into the steady-state window.",
        ),
        (
            "tb_value", "TB", "s rad", "deg s", _DEG,
            "TB value T_ψ̇,max * β_ss (Bergman): peak response time times the steady side "
            "slip, signed (ISO 8855, mirrored to a left turn); missing without overshoot.",
        ),
    ),
)  # fmt: skip
