"""Straight-line braking (ISO 21994-like): stopping distance, MFDD, lateral drift.

Brake onset ``t_event``; the run ends normally when ``v_x`` falls to the stop speed
(setting ``stop_speed``, default 1 m/s): status 0 and NaN after the last sample.
The last finite sample is the end of braking; it must have
``v_x <= STOP_MARGIN * stop_speed`` (otherwise the vehicle did not stop).
"""

from __future__ import annotations

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row, setting
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "straight_braking"
#: The record must end at v_x <= STOP_MARGIN * stop_speed.
STOP_MARGIN = 2.0
#: Window of the final deceleration used to extrapolate to standstill [s].
FINAL_DECEL_WINDOW = 0.1
#: MFDD speed limits as fractions of the initial speed (UN R13-H).
MFDD_HIGH, MFDD_LOW = 0.8, 0.1

SIGNALS = ("vx", "s", "X", "Y", "psi")
META = ("t_event", "speed")


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["vx"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    t_event = per_row(run, "t_event")
    v_nom = per_row(run, "speed")
    v_stop = setting(run, "stop_speed", 1.0)
    table = CriterionTable(b)

    vx, dist = sig["vx"], sig["s"]
    k_end = so.valid_until(*sig.values())
    k_last = k_end - 1
    k_ev = so.time_index(t_event, t0, dt, n, "ceil")
    no_brake = (t0 + k_last * dt <= t_event, "record ends before the brake onset")
    v0 = so.at_time(vx, t_event, t0, dt)
    s0 = so.at_time(dist, t_event, t0, dt)
    v_end = so.take(vx, k_last)
    not_stopped = (
        v_end > STOP_MARGIN * v_stop,
        f"vehicle did not stop (v_x > {STOP_MARGIN:g} x stop_speed at the end of the record)",
    )
    m = max(1, round(FINAL_DECEL_WINDOW / dt))
    k_prev = np.maximum(k_last - m, k_ev)
    decel = (so.take(vx, k_prev) - v_end) / ((k_last - k_prev) * dt)
    no_decel = (~(decel > 0), "not decelerating at the end of the record")
    stop = so.take(dist, k_last) - s0 + v_end**2 / (2 * np.where(decel > 0, decel, np.nan))
    table.put("stopping_distance", stop * (v_nom / v0) ** 2, no_brake, not_stopped, no_decel)

    f_b, ok_b = so.first_crossing(-vx, -MFDD_HIGH * v0, k_ev, k_end)
    f_e, ok_e = so.first_crossing(-vx, -MFDD_LOW * v0, k_ev, k_end)
    v_b, v_e = MFDD_HIGH * v0, MFDD_LOW * v0
    ds = so.at_index(dist, f_e) - so.at_index(dist, f_b)
    table.put(
        "mfdd",
        (v_b**2 - v_e**2) / (2 * ds),
        no_brake,
        (~ok_b, f"v_x never falls to {MFDD_HIGH:g} v0"),
        (~ok_e, f"v_x never falls to {MFDD_LOW:g} v0 before the end of the record"),
    )

    x0, y0 = so.at_time(sig["X"], t_event, t0, dt), so.at_time(sig["Y"], t_event, t0, dt)
    psi0 = so.at_time(sig["psi"], t_event, t0, dt)
    dx, dy = so.take(sig["X"], k_last) - x0, so.take(sig["Y"], k_last) - y0
    table.put(
        "braking_lateral_drift",
        -dx * np.sin(psi0) + dy * np.cos(psi0),
        no_brake,
        not_stopped,
    )
    return table


EXTRACTOR = Extractor(MANEUVER, SIGNALS, META, META, _compute)

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "stopping_distance", "s_stop", "m", "m", 1.0,
            "Stopping distance from the brake onset t_event: s(end) - s(t_event) + "
            "v_end^2 / (2 a_end), the rest below the final speed v_end extrapolated at the "
            "mean deceleration a_end of the last 0.1 s, corrected to the nominal initial "
            "speed by (v_nom / v_x(t_event))^2. s = distance travelled along the path.",
        ),
        (
            "mfdd", "MFDD", "m/s^2", "m/s^2", 1.0,
            "Mean fully developed deceleration (UN R13-H, SI form) (v_b^2 - v_e^2) / "
            "(2 (s_e - s_b)), v_b = 0.8 v0, v_e = 0.1 v0, v0 = v_x(t_event); s_b, s_e the "
            "distance travelled at the first fall of v_x to v_b, v_e (interpolated).",
        ),
        (
            "braking_lateral_drift", "Δy_stop", "m", "m", 1.0,
            "Lateral deviation at the end of braking from the straight line through the "
            "position and heading ψ at t_event, left positive (ISO 8855).",
        ),
    ),
)  # fmt: skip
