"""Braking in a turn (ISO 7975): change of the circular response at t_n = t_0 + t_eval.

``t_0 = t_event`` (brake onset) and ``t_n = t_event + t_eval`` (setting, default
1 s); all signals are linearly interpolated at both times. Angles are mirrored to
a left turn (multiplied by the sign of r(t_0)).
"""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row, setting
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "braking_in_turn"
SIGNALS = ("r", "beta", "X", "Y", "psi", "vx", "vy", "ax")
_DEG = 180.0 / math.pi


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["r"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    t_event = per_row(run, "t_event")
    t_n = t_event + setting(run, "t_eval", 1.0)
    table = CriterionTable(b)

    k_end = so.valid_until(*sig.values())
    short = (t0 + (k_end - 1) * dt < t_n - 1e-9 * dt, "record ends before t_n")
    at0 = {k: so.at_time(v, t_event, t0, dt) for k, v in sig.items()}
    atn = {k: so.at_time(v, t_n, t0, dt) for k, v in sig.items()}
    r0 = at0["r"]
    side = np.sign(r0)
    straight = (side == 0, "no yaw rate at t_event (not cornering)")
    side[side == 0] = 1.0

    table.put("bit_yaw_ratio", atn["r"] / r0, short, straight)
    table.put("bit_beta_change", side * (atn["beta"] - at0["beta"]), short, straight)
    table.put(
        "bit_yaw_angle_deviation",
        side * (atn["psi"] - at0["psi"] - r0 * (t_n - t_event)),
        short,
        straight,
    )

    speed = np.hypot(at0["vx"], at0["vy"])
    course = at0["psi"] + np.arctan2(at0["vy"], at0["vx"])
    radius = speed / np.where(r0 != 0, r0, np.nan)  # signed, centre to the left if > 0
    cx = at0["X"] - radius * np.sin(course)
    cy = at0["Y"] + radius * np.cos(course)
    dev = np.hypot(atn["X"] - cx, atn["Y"] - cy) - np.abs(radius)
    table.put("bit_path_deviation", dev, short, straight)

    k0 = so.time_index(t_event, t0, dt, n, "ceil")
    kn = so.time_index(t_n, t0, dt, n, "floor")
    decel, _ = so.masked_mean(-sig["ax"], so.window(n, k0, kn + 1))
    table.put("bit_mean_decel", decel, short)
    return table


EXTRACTOR = Extractor(MANEUVER, SIGNALS, ("t_event",), ("t_event",), _compute)

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "bit_yaw_ratio", "ψ̇_n/ψ̇_0", "-", "-", 1.0,
            "Yaw-rate ratio r(t_n) / r(t_0).",
        ),
        (
            "bit_beta_change", "Δβ", "rad", "deg", _DEG,
            "Side-slip change β(t_n) - β(t_0), mirrored to a left turn.",
        ),
        (
            "bit_yaw_angle_deviation", "Δψ", "rad", "deg", _DEG,
            "Yaw-angle deviation ψ(t_n) - ψ(t_0) - r(t_0) (t_n - t_0) from the unbraked "
            "circle, mirrored to a left turn (> 0: the car turns in more).",
        ),
        (
            "bit_path_deviation", "Δr_path", "m", "m", 1.0,
            "Distance of the position at t_n from the initial circle, positive outwards: "
            "|P(t_n) - C| - R with R = v/|r| and centre C at R to the inside of the velocity "
            "direction ψ + atan2(v_y, v_x), v = |(v_x, v_y)|, all at t_0.",
        ),
        (
            "bit_mean_decel", "a_x,mean", "m/s^2", "m/s^2", 1.0,
            "Mean deceleration: mean of -a_x over the samples t_0 <= t <= t_n.",
        ),
    ),
)  # fmt: skip
