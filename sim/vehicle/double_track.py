"""Batched double-track (four-wheel) handling model, compiled time loop (first version).

Axes ISO 8855 (x forward, y left, z up, yaw and roll by the right-hand rule);
tires in ISO-W through :func:`sim.tire.mf_kernel.mf_point`. SI units inside;
the steering-wheel angle δ_H is an input in rad.

States per individual (``STATE_NAMES``): v_x, v_y, r; wheel spins ω_FL..RR;
transient slip angles α'_i and slip ratios κ'_i (first-order relaxation,
``σ dα'/dt = |v_l| (α - α')``, Pacejka 2012 §7.2); path X, Y, ψ; lagged
accelerations a_x,f, a_y,f that drive the quasi-static load transfer and roll
(time constant :data:`LOAD_LAG` breaks the algebraic loop Fz(a_y(Fz))); the
integral of the speed error of the PI speed controller.

Equations (``../shared/design/vehicle-and-maneuvers-notes.md`` §1.2):
wheel velocities ``v_x,i = v_x - y_i r``, ``v_y,i = v_y + x_i r``, rotated into
the wheel axes by δ_i; kinematic slips ``α_i = atan(v_s,i / |v_l,i|)`` (ISO-W:
a wheel moving to its left has α > 0 and gets Fy < 0) and
``κ_i = (ω_i R_e,i - v_l,i) / max(|v_l,i|, V_MIN)``; body
``m (v̇_x - r v_y) = Σ F_X,i - ½ ρ c_w A v_x |v_x|``, ``m (v̇_y + r v_x) = Σ F_Y,i``,
``I_z ṙ = Σ (x_i F_Y,i - y_i F_X,i) + Σ M_z,i``; wheels
``I_w ω̇_i = T_i - R_e,i F_x,i + M_y,i``.
Inclination angles: γ_W = -s γ_static + k_γφ φ (s = +1 left, -1 right; ISO-W
positive γ tilts the wheel top towards -y, which body roll φ > 0 also does).

Scheme: classical RK4 with a fixed step (this first version favours
correctness; ADR 0004 sets the budget the production scheme must meet).
An individual whose state becomes non-finite, spins out (|β| > :data:`SPIN_BETA`)
or stops is frozen with a reason; the others continue.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from sim.tire import mf_index
from sim.tire.magic_formula import evaluate
from sim.tire.mf_kernel import N_OUT, mf_point
from sim.tire.parameters import MFParameterBatch
from sim.vehicle.load_transfer import roll_angle, wheel_loads
from sim.vehicle.parameters import VehicleParameters

STATE_NAMES = (
    "vx", "vy", "r", "w_fl", "w_fr", "w_rl", "w_rr",
    "a_fl", "a_fr", "a_rl", "a_rr", "k_fl", "k_fr", "k_rl", "k_rr",
    "X", "Y", "psi", "ax_f", "ay_f", "e_int",
)  # fmt: skip
N_STATE = len(STATE_NAMES)
SIGNAL_NAMES = (
    "vx", "vy", "r", "ax", "ay", "beta", "roll", "delta_h",
    "Fz_fl", "Fz_fr", "Fz_rl", "Fz_rr", "alpha_fl", "alpha_fr", "alpha_rl", "alpha_rr",
    "kappa_fl", "kappa_fr", "kappa_rl", "kappa_rr", "Fy_fl", "Fy_fr", "Fy_rl", "Fy_rr",
    "Fx_fl", "Fx_fr", "Fx_rl", "Fx_rr", "X", "Y", "psi",
)  # fmt: skip
N_SIGNAL = len(SIGNAL_NAMES)

LOAD_LAG = 0.02  #: time constant of the accelerations used for load transfer [s]
V_MIN = 1.0  #: slip-ratio denominator floor [m/s]
SPIN_BETA = 0.5  #: side-slip angle treated as a spin-out [rad]
KP_SPEED, KI_SPEED = 4.0, 1.0  #: PI speed controller gains [1/s], [1/s^2]

STATUS_OK, STATUS_NONFINITE, STATUS_SPIN, STATUS_STOPPED = 0, 1, 2, 3
STATUS_REASONS = {
    STATUS_OK: "",
    STATUS_NONFINITE: "state became non-finite",
    STATUS_SPIN: f"spin-out (|beta| > {SPIN_BETA} rad)",
    STATUS_STOPPED: "vehicle stopped (vx < V_MIN)",
}

# vehicle vector layout
(V_M, V_IZ, V_LF, V_LR, V_H, V_TF, V_TR, V_IS, V_KROLL, V_KFRONT, V_HRCF, V_HRCR, V_IW,
 V_DRAG, V_DRIVE_F) = range(15)  # fmt: skip
N_VEH = 15


def vehicle_vector(v: VehicleParameters) -> np.ndarray:
    """The scalar vehicle parameters in the kernel's layout (SI)."""
    out = np.empty(N_VEH)
    out[V_M], out[V_IZ], out[V_LF], out[V_LR] = v.mass, v.yaw_inertia, v.lf, v.lr
    out[V_H], out[V_TF], out[V_TR], out[V_IS] = (
        v.cog_height,
        v.track_front,
        v.track_rear,
        (v.steering_ratio),
    )
    out[V_KROLL] = v.roll_stiffness_front + v.roll_stiffness_rear
    out[V_KFRONT] = v.roll_stiffness_front_share
    out[V_HRCF], out[V_HRCR], out[V_IW] = v.roll_centre_front, v.roll_centre_rear, v.wheel_inertia
    out[V_DRAG] = 0.5 * v.air_density * v.drag_area
    out[V_DRIVE_F] = v.drive_share_front
    return out


def wheel_geometry(v: VehicleParameters) -> np.ndarray:
    """Per-wheel (FL, FR, RL, RR) rows: x, y, static steer (toe), static γ_W, dγ_W/dφ."""
    side = np.array([1.0, -1.0, 1.0, -1.0])
    x = np.array([v.lf, v.lf, -v.lr, -v.lr])
    y = side * np.array([v.track_front, v.track_front, v.track_rear, v.track_rear]) / 2
    toe = np.deg2rad([v.static_toe_front_deg] * 2 + [v.static_toe_rear_deg] * 2)
    camber = np.deg2rad([v.static_camber_front_deg] * 2 + [v.static_camber_rear_deg] * 2)
    per_roll = np.array([v.camber_per_roll_front] * 2 + [v.camber_per_roll_rear] * 2)
    # toe-in steers the left wheel to the right (negative) and the right wheel to the left
    return np.stack([x, y, -side * toe, -side * camber, per_roll])


@njit(cache=True)
def _rhs(s, ds, aux, delta_h, v_ref, veh, geo, pm, row0, re, sig_a, sig_k, pres, is52, out):
    """Time derivative ``ds`` of one individual's state ``s``; ``aux`` gets the signals."""
    vx, vy, r = s[0], s[1], s[2]
    m, iz = veh[V_M], veh[V_IZ]
    fz = wheel_loads(m, veh[V_LF], veh[V_LR], veh[V_H], veh[V_TF], veh[V_TR], veh[V_HRCF],
                     veh[V_HRCR], veh[V_KFRONT], s[19], s[18])  # fmt: skip
    phi = roll_angle(m, veh[V_LF], veh[V_LR], veh[V_H], veh[V_HRCF], veh[V_HRCR],
                     veh[V_KROLL], s[18])  # fmt: skip
    delta = delta_h / veh[V_IS]
    sum_x = 0.0
    sum_y = 0.0
    sum_mz = 0.0
    e = v_ref - vx
    drive = 0.0
    if v_ref > 0.0:
        drive = m * (KP_SPEED * e + KI_SPEED * s[20]) * (re[0] + re[2]) * 0.5
    for i in range(4):
        d_i = geo[2, i] + (delta if i < 2 else 0.0)
        c, sn = math.cos(d_i), math.sin(d_i)
        vxi = vx - geo[1, i] * r
        vyi = vy + geo[0, i] * r
        vl = vxi * c + vyi * sn
        vs = -vxi * sn + vyi * c
        avl = abs(vl)
        alpha = math.atan2(vs, max(avl, 1e-9))
        kappa = (s[3 + i] * re[i] - vl) / max(avl, V_MIN)
        ds[7 + i] = avl / sig_a[i] * (alpha - s[7 + i])
        ds[11 + i] = avl / sig_k[i] * (kappa - s[11 + i])
        gamma = geo[3, i] + geo[4, i] * phi
        fzi = fz[i] if fz[i] > 0.0 else 0.0
        mf_point(pm[row0 + i], fzi, s[11 + i], s[7 + i], gamma, vl, pres[i], is52, True, out)
        fx, fy, my, mz = out[0], out[1], out[3], out[4]
        fxb = fx * c - fy * sn
        fyb = fx * sn + fy * c
        sum_x += fxb
        sum_y += fyb
        sum_mz += geo[0, i] * fyb - geo[1, i] * fxb + mz
        share = veh[V_DRIVE_F] if i < 2 else 1.0 - veh[V_DRIVE_F]
        torque = 0.5 * share * drive
        ds[3 + i] = (torque - re[i] * fx + my) / veh[V_IW]
        aux[8 + i] = fzi
        aux[12 + i] = s[7 + i]
        aux[16 + i] = s[11 + i]
        aux[20 + i] = fy
        aux[24 + i] = fx
    ax = (sum_x - veh[V_DRAG] * vx * abs(vx)) / m
    ay = sum_y / m
    ds[0] = ax + r * vy
    ds[1] = ay - r * vx
    ds[2] = sum_mz / iz
    psi = s[17]
    ds[15] = vx * math.cos(psi) - vy * math.sin(psi)
    ds[16] = vx * math.sin(psi) + vy * math.cos(psi)
    ds[17] = r
    ds[18] = (ay - s[18]) / LOAD_LAG
    ds[19] = (ax - s[19]) / LOAD_LAG
    ds[20] = e
    aux[0], aux[1], aux[2], aux[3], aux[4] = vx, vy, r, ax, ay
    aux[5] = math.atan2(vy, vx)
    aux[6] = phi
    aux[7] = delta_h
    aux[28], aux[29], aux[30] = s[15], s[16], s[17]


@njit(cache=True, parallel=True)
def _integrate(x0, delta_h, v_ref, dt, every, veh, geo, pm, re, sig_a, sig_k, pres, is52,
               signals, status):  # fmt: skip
    b_count = x0.shape[0]
    n_steps = delta_h.shape[0] - 1
    for b in prange(b_count):
        s = x0[b].copy()
        k1 = np.empty(N_STATE)
        k2 = np.empty(N_STATE)
        k3 = np.empty(N_STATE)
        k4 = np.empty(N_STATE)
        tmp = np.empty(N_STATE)
        aux = np.zeros(N_SIGNAL)
        junk = np.zeros(N_SIGNAL)
        out = np.empty(N_OUT)
        row0 = 4 * b
        rb, sab, skb, pb = re[b], sig_a[b], sig_k[b], pres[b]
        signals[b, :, :] = np.nan
        for k in range(n_steps + 1):
            dh = delta_h[k]
            _rhs(s, k1, aux, dh, v_ref, veh, geo, pm, row0, rb, sab, skb, pb, is52, out)
            if k % every == 0:
                signals[b, :, k // every] = aux
            if k == n_steps:
                break
            dm = 0.5 * (dh + delta_h[k + 1])
            for j in range(N_STATE):
                tmp[j] = s[j] + 0.5 * dt * k1[j]
            _rhs(tmp, k2, junk, dm, v_ref, veh, geo, pm, row0, rb, sab, skb, pb, is52, out)
            for j in range(N_STATE):
                tmp[j] = s[j] + 0.5 * dt * k2[j]
            _rhs(tmp, k3, junk, dm, v_ref, veh, geo, pm, row0, rb, sab, skb, pb, is52, out)
            for j in range(N_STATE):
                tmp[j] = s[j] + dt * k3[j]
            _rhs(tmp, k4, junk, delta_h[k + 1], v_ref, veh, geo, pm, row0, rb, sab, skb, pb,
                 is52, out)  # fmt: skip
            finite = True
            for j in range(N_STATE):
                s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
                if not math.isfinite(s[j]):
                    finite = False
            if not finite:
                status[b] = STATUS_NONFINITE
                break
            if abs(math.atan2(s[1], s[0])) > SPIN_BETA:
                status[b] = STATUS_SPIN
                break
            if s[0] < V_MIN:
                status[b] = STATUS_STOPPED
                break


@dataclass(frozen=True)
class SimulationResult:
    """Time signals of ``B`` individuals: ``signals[name]`` has shape ``(B, n_t)``.

    ``status`` (B,) is 0 for a completed run; otherwise the run was frozen at the
    first bad step (signals NaN afterwards) and ``reasons[b]`` says why.
    """

    t: np.ndarray
    signals: dict[str, np.ndarray]
    status: np.ndarray
    reasons: list[str]


def static_tire_quantities(tires: MFParameterBatch, vehicle: VehicleParameters, v0: float):
    """Rolling radius, relaxation lengths and pressure per wheel at static load, each (B, 4)."""
    f, r = vehicle.static_axle_loads
    fz = np.array([[f / 2, f / 2, r / 2, r / 2]])
    out = evaluate(tires, fz, 0.0, 0.0, 0.0, v0)
    pres = np.broadcast_to(tires["INFLPRES"][:, None], (tires.size, 4))
    return out.Re.copy(), out.sigmay.copy(), out.sigmax.copy(), np.ascontiguousarray(pres)


def simulate(
    tires: MFParameterBatch,
    vehicle: VehicleParameters,
    delta_h: np.ndarray,
    v0: float,
    dt: float = 1e-3,
    record_every: int = 10,
    hold_speed: bool = True,
) -> SimulationResult:
    """Integrate ``B`` vehicles (one tire set each, on all four wheels) through ``delta_h``.

    Parameters
    ----------
    tires:
        ``B`` tire parameter sets; tire ``b`` is mounted on all wheels of vehicle ``b``.
    vehicle:
        The vehicle (same for every individual).
    delta_h:
        Steering-wheel angle [rad] at ``t = k dt``, ``k = 0 .. n`` (shared by all B).
    v0:
        Initial (and, with ``hold_speed``, target) speed [m/s].
    """
    b = tires.size
    delta_h = np.ascontiguousarray(delta_h, dtype=float)
    re, sig_a, sig_k, pres = static_tire_quantities(tires, vehicle, v0)
    for name, arr in (("relaxation length sigma_y", sig_a), ("relaxation length sigma_x", sig_k)):
        if not np.all(arr > 0):
            raise ValueError(f"{name} must be positive for every tire (got {arr.min():g} m)")
    x0 = np.zeros((b, N_STATE))
    x0[:, 0] = v0
    x0[:, 3:7] = v0 / re
    pm = tires.repeat(4).matrix(mf_index.NAMES)
    n_rec = (delta_h.shape[0] - 1) // record_every + 1
    signals = np.empty((b, N_SIGNAL, n_rec))
    status = np.zeros(b, dtype=np.int64)
    _integrate(x0, delta_h, v0 if hold_speed else 0.0, dt, record_every, vehicle_vector(vehicle),
               np.ascontiguousarray(wheel_geometry(vehicle)), pm, re, sig_a, sig_k, pres,
               tires.version == "5.2", signals, status)  # fmt: skip
    t = np.arange(n_rec) * dt * record_every
    sig = {name: signals[:, i, :] for i, name in enumerate(SIGNAL_NAMES)}
    return SimulationResult(t, sig, status, [STATUS_REASONS[int(s)] for s in status])
