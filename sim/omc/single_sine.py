"""Single sine (ISO 7401 sinusoidal input, one period): peak gains and time lags.

δ_H = A sin(2π f (t - t_event)) for one period ``P = 1/f``. All extremes are
located on the samples and refined by a parabolic sub-sample vertex. Search
windows (relative to ``t_event``), with the sign of the first δ_H half wave
taken as positive (left):

* δ_H first peak (maximum) in ``[0, P/2]``, second (minimum) in ``[P/2, P]``;
* response first peak (maximum) in ``[0, 3P/4]``, second (minimum) in ``[P/2, 5P/4]``.

A peak on the border of its window is not a peak (missing). The record must
reach ``t_event + 5P/4``.
"""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "single_sine"
SIGNALS = ("delta_h", "r", "ay", "beta")
_DEG = 180.0 / math.pi


def _peak(
    x: np.ndarray, lo: np.ndarray, hi: np.ndarray, t0: float, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time [s], value and validity of the interior maximum of ``x`` in ``[lo, hi)``."""
    k, found = so.masked_argmax(x, so.window(x.shape[1], lo, hi))
    off, val = so.parabolic_vertex(x, k)
    ok = found & (k > lo) & (k < hi - 1)
    return t0 + (k + off) * dt, val, ok


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["r"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    t_event = per_row(run, "t_event")
    period = 1.0 / per_row(run, "frequency")
    table = CriterionTable(b)

    k_end = so.valid_until(*sig.values())
    short = t0 + (k_end - 1) * dt < t_event + 1.25 * period
    too_short = (short, "record ends before t_event + 5/4 period")

    def idx(frac: float) -> np.ndarray:
        return so.time_index(t_event + frac * period, t0, dt, n, "round")

    side = np.sign(so.at_time(sig["delta_h"], t_event + 0.25 * period, t0, dt))
    side[side == 0] = 1.0
    s = side[:, None]
    dh = s * sig["delta_h"]
    t_d1, d1, ok_d1 = _peak(dh, idx(0.0), idx(0.5) + 1, t0, dt)
    t_d2, d2, ok_d2 = _peak(-dh, idx(0.5), idx(1.0) + 1, t0, dt)
    no_d1 = (~ok_d1 | (d1 <= 0), "no first steering-wheel-angle peak")
    no_d2 = (~ok_d2 | (d2 <= 0), "no second steering-wheel-angle peak")

    for label, key in (("yaw", "r"), ("ay", "ay")):
        y = s * sig[key]
        t_y1, y1, ok_y1 = _peak(y, idx(0.0), idx(0.75) + 1, t0, dt)
        t_y2, _, ok_y2 = _peak(-y, idx(0.5), idx(1.25) + 1, t0, dt)
        what = "yaw-rate" if key == "r" else "a_y"
        no_y1 = (~ok_y1 | (y1 <= 0), f"no distinct first-half-wave {what} peak")
        no_y2 = (~ok_y2, f"no distinct second-half-wave {what} peak")
        table.put(f"sine_{label}_gain", y1 / d1, too_short, no_d1, no_y1)
        table.put(f"sine_{label}_lag", t_y1 - t_d1, too_short, no_d1, no_y1)
        table.put(f"sine_{label}_lag2", t_y2 - t_d2, too_short, no_d2, no_y2)

    beta = np.abs(sig["beta"])
    k0 = so.time_index(t_event, t0, dt, n, "ceil")
    k_b, found = so.masked_argmax(beta, so.window(n, k0, k_end))
    _, b_pk = so.parabolic_vertex(beta, k_b)
    interior = (k_b > k0) & (k_b < k_end - 1)
    table.put(
        "sine_beta_peak",
        np.where(interior, b_pk, so.take(beta, k_b)),
        too_short,
        (~found, "no side-slip data after t_event"),
    )
    return table


EXTRACTOR = Extractor(
    MANEUVER, SIGNALS, ("t_event", "frequency"), ("t_event", "frequency"), _compute
)

_LAG = (
    "from the {w} δ_H peak to the {w} {y} peak (parabolic sub-sample vertices; windows in "
    "the module docstring); positive = response lags"
)

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "sine_yaw_gain", "ψ̇_1/δ_H,1", "1/s", "1/s", 1.0,
            "Yaw-rate peak of the first half wave over the first δ_H peak (≈ amplitude A).",
        ),
        (
            "sine_ay_gain", "a_y,1/δ_H,1", "(m/s^2)/rad", "(m/s^2)/deg", math.pi / 180,
            "Lateral-acceleration peak of the first half wave over the first δ_H peak.",
        ),
        (
            "sine_yaw_lag", "Δt_ψ̇,1", "s", "s", 1.0,
            "Yaw-rate time lag " + _LAG.format(w="first", y="yaw-rate") + ".",
        ),
        (
            "sine_ay_lag", "Δt_ay,1", "s", "s", 1.0,
            "a_y time lag " + _LAG.format(w="first", y="a_y") + ".",
        ),
        (
            "sine_yaw_lag2", "Δt_ψ̇,2", "s", "s", 1.0,
            "Yaw-rate time lag " + _LAG.format(w="second (negative)", y="yaw-rate") + ".",
        ),
        (
            "sine_ay_lag2", "Δt_ay,2", "s", "s", 1.0,
            "a_y time lag " + _LAG.format(w="second (negative)", y="a_y") + ".",
        ),
        (
            "sine_beta_peak", "|β|_max", "rad", "deg", _DEG,
            "Peak side-slip magnitude: max |β| from t_event to the end of the record "
            "(parabolic sub-sample vertex when interior).",
        ),
    ),
)  # fmt: skip
