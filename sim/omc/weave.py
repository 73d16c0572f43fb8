"""Weave (ISO 13674-1-like on-centre test): sensitivity, hysteresis, gain, lag.

δ_H = A sin(2π f t') at constant speed. The analysis window holds the largest whole
number N >= 1 of periods ``1/f`` from the first sample at/after ``t_event`` (after the
settling periods) that fits in the finite record: ``round(N / (f dt))`` samples. Whole
periods make the Fourier coefficients at ``f`` unbiased by offsets and the
least-squares slope independent of where the window starts.
"""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "weave"
SIGNALS = ("delta_h", "ay", "r")
_DEG = 180.0 / math.pi


def _crossings(ay: np.ndarray, dh: np.ndarray, win: np.ndarray, up: bool) -> tuple:
    """Mean δ_H at the a_y zero crossings (upward or downward) inside ``win``, and count."""
    a0, a1 = ay[:, :-1], ay[:, 1:]
    both = win[:, :-1] & win[:, 1:]
    hit = both & ((a0 < 0) & (a1 >= 0) if up else (a0 >= 0) & (a1 < 0))
    frac = np.where(hit, a0 / np.where(hit, a0 - a1, 1.0), 0.0)
    d = dh[:, :-1] + frac * (dh[:, 1:] - dh[:, :-1])
    return so.masked_mean(d, hit)


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["ay"].shape
    t = np.asarray(run.t, dtype=float)
    t0, dt = float(t[0]), so.uniform_step(t)
    t_event = per_row(run, "t_event")
    freq = per_row(run, "frequency")
    table = CriterionTable(b)

    k_end = so.valid_until(*sig.values())
    k_a = so.time_index(t_event, t0, dt, n, "ceil")
    periods = np.floor(np.maximum(k_end - k_a, 0) * dt * freq + 1e-9)
    k_b = np.minimum(k_a + np.rint(periods / (freq * dt)).astype(np.intp), k_end)
    win = so.window(n, k_a, k_b)
    short = (~(periods >= 1), "less than one whole period after t_event")

    dh, ay, r = sig["delta_h"], sig["ay"], sig["r"]
    slope, _ = so.masked_slope(dh, ay, win)
    table.put("weave_sensitivity", slope, short)

    up, n_up = _crossings(ay, dh, win, up=True)
    down, n_down = _crossings(ay, dh, win, up=False)
    table.put(
        "weave_hysteresis",
        up - down,
        short,
        ((n_up < 1) | (n_down < 1), "a_y does not cross zero both ways in the window"),
    )

    omega = 2 * np.pi * freq
    c_dh = so.fundamental(dh, win, t, omega)
    c_ay = so.fundamental(ay, win, t, omega)
    c_r = so.fundamental(r, win, t, omega)
    table.put("weave_yaw_gain", np.abs(c_r) / np.abs(c_dh), short)
    table.put("weave_ay_lag", np.angle(c_dh / c_ay) / omega, short)
    return table


EXTRACTOR = Extractor(
    MANEUVER, SIGNALS, ("t_event", "frequency"), ("t_event", "frequency"), _compute
)

_WIN = "over the whole periods of the analysis window (module docstring)"

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "weave_sensitivity", "da_y/dδ_H", "(m/s^2)/rad", "(m/s^2)/(100 deg)",
            100.0 * math.pi / 180,
            "Steering sensitivity: least-squares slope of a_y vs δ_H " + _WIN + ".",
        ),
        (
            "weave_hysteresis", "Δδ_H|ay=0", "rad", "deg", _DEG,
            "Width of the a_y-δ_H loop at a_y = 0: mean δ_H at the upward a_y zero crossings "
            "minus mean δ_H at the downward ones (δ_H linearly interpolated at each crossing), "
            + _WIN + "; positive when a_y lags δ_H.",
        ),
        (
            "weave_yaw_gain", "|ψ̇/δ_H|_f", "1/s", "1/s", 1.0,
            "Yaw-rate gain: amplitude ratio of the Fourier components of r and δ_H at the "
            "weave frequency " + _WIN + ".",
        ),
        (
            "weave_ay_lag", "Δt_ay", "s", "s", 1.0,
            "Time lag of a_y behind δ_H: phase difference of their Fourier components at the "
            "weave frequency (wrapped to ±half a period) divided by 2π f, " + _WIN + ".",
        ),
    ),
)  # fmt: skip
