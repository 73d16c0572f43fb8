"""Ramp steer (ISO 4138 constant speed, slowly increasing steering-wheel angle).

The samples after ``t_event`` are used as quasi-steady-state points and cross-plotted
against the lateral acceleration ``a_y``. Signals are mirrored to a left turn
(multiplied by the sign of the mean δ_H after ``t_event``), so a right-turn run
gives the same criteria.

Quasi-steady data
    Samples ``t >= t_event`` up to (excluding) the first sample at which the
    side-slip rate ``|dβ/dt|`` — central difference over ``SMOOTH_WINDOW`` = 0.5 s —
    exceeds ``BETA_RATE_LIMIT`` = 5 deg/s, or at which a signal is no longer
    finite (a braking-style normal end of the run at the limit).

Fit band
    Quasi-steady samples with ``ay_fit_lo <= a_y <= ay_fit_hi`` (settings, default
    1 and 4 m/s²) up to the first sample at which ``a_y`` reaches ``ay_fit_hi``
    (the first pass through the band); at least ``MIN_FIT_SAMPLES`` samples and the
    band's upper limit must be reached.
"""

from __future__ import annotations

import math

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import signal_ops as so
from sim.omc.checks import per_row, setting
from sim.omc.definition import Extractor, definitions
from sim.omc.table import CriterionTable

MANEUVER = "ramp_steer"
#: Length of the moving average of a_y and of the side-slip-rate difference [s].
SMOOTH_WINDOW = 0.5
#: Side-slip rate above which the run has left quasi-steady conditions [rad/s] (5 deg/s).
BETA_RATE_LIMIT = math.radians(5.0)
#: Window of the saturation check of ay_max [s].
SATURATION_WINDOW = 1.0
#: a_y counts as saturated if, over the last SATURATION_WINDOW, it rose by less than this
#: fraction of the rise the fit-band gradient predicts for the δ_H increase.
SATURATION_FRACTION = 0.1
#: Minimum number of samples in the fit band.
MIN_FIT_SAMPLES = 5
#: Lateral accelerations of the β/δ and δ_H read-outs [m/s²].
AY_READ = {"beta_delta_4": 4.0, "beta_delta_7": 7.0, "delta_h_4": 4.0}

SIGNALS = ("delta_h", "ay", "beta", "roll", "r", "vx")
_DEG = 180.0 / math.pi


def _compute(run: ManeuverRun) -> CriterionTable:
    sig = {k: np.asarray(run.signals[k], dtype=float) for k in SIGNALS}
    b, n = sig["ay"].shape
    t0, dt = float(run.t[0]), so.uniform_step(run.t)
    i_s, length = run.vehicle.steering_ratio, run.vehicle.length
    lo, hi = setting(run, "ay_fit_lo", 1.0), setting(run, "ay_fit_hi", 4.0)
    t_event = per_row(run, "t_event")
    table = CriterionTable(b)

    k_data = so.valid_until(*sig.values())
    k_ev = so.time_index(t_event, t0, dt, n, "ceil")
    side = np.sign(so.masked_mean(sig["delta_h"], so.window(n, k_ev, k_data))[0])
    side[side == 0] = 1.0
    dh, ay, beta, roll, r = (side[:, None] * sig[k] for k in ("delta_h", "ay", "beta", "roll", "r"))
    vx = sig["vx"]

    # quasi-steady window [k_ev, k_stop)
    k = np.arange(n)
    half = max(1, round(0.5 * SMOOTH_WINDOW / dt))
    rate = so.central_rate(beta, half, dt)
    after = k[None, :] >= k_ev[:, None]
    stop = after & ((k[None, :] >= k_data[:, None]) | (np.abs(rate) > BETA_RATE_LIMIT))
    k_stop, left = so.first_true(stop)
    k_stop = np.where(left, k_stop, n)
    steady = so.window(n, k_ev, k_stop)

    # read-outs at the first crossing of a_y levels
    crossings: dict[float, tuple[np.ndarray, np.ndarray]] = {}
    for level in sorted(set(AY_READ.values())):
        crossings[level] = so.first_crossing(ay, level, k_ev, k_stop)
    for name, level in AY_READ.items():
        fidx, found = crossings[level]
        dh_c = so.at_index(dh, fidx)
        never = ~found
        cause = f"a_y does not reach {level:g} m/s^2 under quasi-steady conditions"
        if name.startswith("beta_delta"):
            beta_c = so.at_index(beta, fidx)
            table.put(
                name,
                beta_c / (dh_c / i_s),
                (never, cause),
                (dh_c <= 0, "steering-wheel angle not positive at the crossing"),
            )
        else:
            table.put(name, dh_c, (never, cause))

    # fit band (first pass through [lo, hi])
    f_hi, reach_hi = so.first_crossing(ay, hi, k_ev, k_stop)
    k_hi = np.ceil(f_hi).astype(np.intp)
    band = steady & (k[None, :] <= k_hi[:, None]) & (ay >= lo) & (ay <= hi)
    ddh, count = so.masked_slope(ay, dh, band)
    dbeta, _ = so.masked_slope(ay, beta, band)
    droll, _ = so.masked_slope(ay, roll, band)
    yaw_gain, _ = so.masked_slope(dh, r, band)
    v2, _ = so.masked_mean(vx * vx, band)
    no_band = (~reach_hi, f"a_y does not reach the fit band limit {hi:g} m/s^2 quasi-steadily")
    few = (count < MIN_FIT_SAMPLES, f"fewer than {MIN_FIT_SAMPLES} samples in the fit band")
    eg = ddh / i_s - length / v2
    table.put("dbeta_day", dbeta, no_band, few)
    table.put("ddeltah_day", ddh, no_band, few)
    table.put("understeer_gradient", eg, no_band, few)
    table.put("roll_gradient", droll, no_band, few)
    table.put("yaw_gain_ramp", yaw_gain, no_band, few)
    fit_missing = ~reach_hi | (count < MIN_FIT_SAMPLES)
    fit_cause = "understeer gradient unavailable (fit band not covered)"
    table.put(
        "characteristic_speed",
        np.sqrt(length / np.where(eg > 0, eg, np.nan)),
        (fit_missing, fit_cause),
        (eg <= 0, "understeer gradient <= 0 (neutral or oversteer): no characteristic speed"),
    )
    table.put(
        "critical_speed",
        np.sqrt(-length / np.where(eg < 0, eg, np.nan)),
        (fit_missing, fit_cause),
        (eg >= 0, "understeer gradient >= 0 (neutral or understeer): no critical speed"),
    )

    # ay_max: max of the smoothed a_y whose whole window is quasi-steady, if saturated
    ay_s = so.moving_average(ay, half)
    cand = steady & (k[None, :] + half < k_stop[:, None]) & np.isfinite(ay_s)
    k_max, has = so.masked_argmax(ay_s, cand)
    k_last, _ = so.last_true(cand)
    k_prev = k_last - max(1, round(SATURATION_WINDOW / dt))
    d_ay = so.take(ay_s, k_last) - so.take(ay_s, k_prev)
    d_dh = so.take(dh, k_last) - so.take(dh, k_prev)
    gain_ok = np.isfinite(ddh) & (ddh > 0) & ~fit_missing
    plateau = (
        has
        & (k_prev >= k_ev)
        & gain_ok
        & (d_ay < SATURATION_FRACTION * d_dh / np.where(gain_ok, ddh, 1.0))
    )
    table.put(
        "ay_max",
        so.take(ay_s, k_max),
        (~has, f"less than {SMOOTH_WINDOW:g} s of quasi-steady data after t_event"),
        (~(left | plateau), "a_y still rising at the end of the quasi-steady data (no limit)"),
    )
    return table


EXTRACTOR = Extractor(MANEUVER, SIGNALS, ("t_event",), ("t_event",), _compute)

_BAND = (
    "least-squares line over the fit band (quasi-steady samples with ay_fit_lo <= a_y <= "
    "ay_fit_hi, default 1-4 m/s^2, first pass only; raw samples, no filtering)"
)
_CROSS = (
    "at the first quasi-steady sample reaching a_y = {a} m/s^2, linearly interpolated "
    "between that sample and the one before; missing if a_y never reaches {a} m/s^2 "
    "before leaving quasi-steady conditions"
)

DEFINITIONS = definitions(
    EXTRACTOR,
    (
        (
            "ay_max", "a_y,max", "m/s^2", "m/s^2", 1.0,
            "Maximum steady lateral acceleration: maximum of a_y smoothed by a centred "
            f"{SMOOTH_WINDOW:g} s moving average, over the quasi-steady data after t_event "
            "(every smoothing window inside them; quasi-steady ends where |dβ/dt| over "
            f"{SMOOTH_WINDOW:g} s exceeds 5 deg/s or the record ends). Missing unless the limit "
            "was reached: the run left quasi-steady conditions, or over the last "
            f"{SATURATION_WINDOW:g} s the smoothed a_y rose by less than "
            f"{SATURATION_FRACTION:g} x (Δδ_H / ddeltah_day).",
        ),
        (
            "beta_delta_4", "β/δ|4", "-", "-", 1.0,
            "Side slip over road-wheel angle β/(δ_H/i_s) "
            + _CROSS.format(a=4) + ". Signs ISO 8855, mirrored to a left turn.",
        ),
        (
            "beta_delta_7", "β/δ|7", "-", "-", 1.0,
            "Side slip over road-wheel angle β/(δ_H/i_s) "
            + _CROSS.format(a=7) + ". Signs ISO 8855, mirrored to a left turn.",
        ),
        (
            "delta_h_4", "δ_H|4", "rad", "deg", _DEG,
            "Steering-wheel angle " + _CROSS.format(a=4) + ".",
        ),
        (
            "dbeta_day", "dβ/da_y", "rad/(m/s^2)", "deg/(m/s^2)", _DEG,
            "Side-slip gradient: slope of β vs a_y, " + _BAND + ".",
        ),
        (
            "ddeltah_day", "dδ_H/da_y", "rad/(m/s^2)", "deg/(m/s^2)", _DEG,
            "Steering-wheel-angle gradient: slope of δ_H vs a_y, " + _BAND + ".",
        ),
        (
            "understeer_gradient", "EG", "rad/(m/s^2)", "deg/(m/s^2)", _DEG,
            "Understeer gradient (road wheel, ISO 8855): EG = ddeltah_day / i_s - L / v^2, "
            "L wheelbase, v^2 the mean of v_x^2 over the fit band (Ackermann gradient at "
            "constant speed).",
        ),
        (
            "roll_gradient", "dφ/da_y", "rad/(m/s^2)", "deg/(m/s^2)", _DEG,
            "Roll gradient: slope of the body roll angle φ vs a_y, " + _BAND + ".",
        ),
        (
            "yaw_gain_ramp", "dψ̇/dδ_H", "1/s", "1/s", 1.0,
            "Yaw-velocity gain: slope of r vs δ_H (steering-wheel basis), " + _BAND + ".",
        ),
        (
            "characteristic_speed", "v_ch", "m/s", "km/h", 3.6,
            "Characteristic speed sqrt(L / EG), EG = understeer_gradient [rad/(m/s^2)]; "
            "missing if EG <= 0 (neutral/oversteer).",
        ),
        (
            "critical_speed", "v_crit", "m/s", "km/h", 3.6,
            "Critical speed sqrt(-L / EG) of an oversteering car; missing if EG >= 0.",
        ),
    ),
)  # fmt: skip
