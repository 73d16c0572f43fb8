"""Straight running with δ_H = 0: drift and yaw rate caused by tire offsets (ply steer,
conicity)."""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "straight_running"
#: Distance travelled after t_event at which the drift is read [m].
DRIFT_DISTANCE = 100.0
#: Averaging window of the yaw rate at the end of the record [s].
YAW_WINDOW = 2.0

SIGNALS = ("X", "Y", "psi", "s", "r")


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["r"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    t_event = per_row(run, "t_event")
    table = CriterionTable(b)

    k_end = so.valid_until(*sig.values())
    k_ev = so.time_index(t_event, t0, dt, n, "ceil")
    x0, y0 = so.at_time(sig["X"], t_event, t0, dt), so.at_time(sig["Y"], t_event, t0, dt)
    psi0 = so.at_time(sig["psi"], t_event, t0, dt)
    travelled = sig["s"] - so.at_time(sig["s"], t_event, t0, dt)[:, None]
    f, found = so.first_crossing(travelled, DRIFT_DISTANCE, k_ev, k_end)
    dx, dy = so.at_index(sig["X"], f) - x0, so.at_index(sig["Y"], f) - y0
    lateral = -dx * np.sin(psi0) + dy * np.cos(psi0)
    table.put(
        "sr_drift",
        lateral / DRIFT_DISTANCE,
        (~found, f"less than {DRIFT_DISTANCE:g} m travelled after t_event"),
    )

    m = max(1, round(YAW_WINDOW / dt))
    short = t0 + (k_end - m) * dt < t_event
    r_mean, _ = so.masked_mean(sig["r"], so.window(n, k_end - m, k_end))
    table.put("sr_yaw_rate", r_mean, (short, f"less than {YAW_WINDOW:g} s of record after t_event"))
    return table


EXTRACTOR = Extractor(MANEUVER, SIGNALS, ("t_event",), ("t_event",), _compute)

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "sr_drift", "Δy/100 m", "m/m", "m/100 m", 100.0,
            "Lateral drift: lateral deviation (left positive) from the straight line through "
            "the position and heading ψ at t_event, read where the distance travelled since "
            "t_event reaches 100 m (interpolated), per distance travelled.",
        ),
        (
            "sr_yaw_rate", "ψ̇_drift", "rad/s", "deg/s", 180.0 / math.pi,
            "Mean yaw rate over the last 2 s of the record (which must lie after t_event).",
        ),
    ),
)  # fmt: skip
