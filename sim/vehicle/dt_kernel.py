"""Compiled right-hand side and time loop of the batched double-track model.

Axes ISO 8855 (x forward, y left, z up; yaw and roll by the right-hand rule);
tires in ISO-W through :func:`sim.tire.mf_kernel.mf_point`; SI units. The public
front end, with the equations written out, is :mod:`sim.vehicle.double_track`.

Scheme: third-order exponential time differencing ETD3RK (Cox & Matthews 2002,
J. Comput. Phys. 176, 430–455, eqs. 26–28; see :func:`integrate`). The stiff,
cheap part of the right-hand side is split off as a block-diagonal linear
operator ``L`` (frozen at the start of each step, from :func:`_rhs`): per wheel
the 2×2 block of wheel spin ω and transient slip ratio κ' (the tire–wheel
longitudinal mode, ω_n ≈ 100–250 rad/s, lightly damped, which limits explicit
schemes to a few ms), the relaxation rates of the transient slip angles α'
(τ = σ_α/v ≈ 10–15 ms) and the load-transfer lag filters. These blocks are
integrated with their matrix φ-functions (exact for the linear part); the rest
of the state gets Kutta's explicit third-order weights. Three tire evaluations
per wheel and step. ADR 0005 and ``docs/vehicle-convergence.md`` give the
measurements behind the choice (ROS2 and ETD2 were tried first) and the steps.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sim.tire.mf_kernel import N_OUT, mf_point
from sim.vehicle.load_transfer import wheel_loads_with_roll
from sim.vehicle.parameters import G

#: State vector of one individual.
STATE_NAMES = (
    "vx", "vy", "r", "w_fl", "w_fr", "w_rl", "w_rr",
    "a_fl", "a_fr", "a_rl", "a_rr", "k_fl", "k_fr", "k_rl", "k_rr",
    "X", "Y", "psi", "roll", "roll_rate", "ax_f", "ay_f", "e_int", "s",
)  # fmt: skip
N_STATE = len(STATE_NAMES)

#: Recorded signals (SI; wheel order FL, FR, RL, RR; tire quantities in ISO-W wheel axes).
SIGNAL_NAMES = (
    "vx", "vy", "r", "ax", "ay", "beta", "roll", "roll_rate", "delta_h",
    "X", "Y", "psi", "s", "brake_demand",
    "Fz_fl", "Fz_fr", "Fz_rl", "Fz_rr", "alpha_fl", "alpha_fr", "alpha_rl", "alpha_rr",
    "kappa_fl", "kappa_fr", "kappa_rl", "kappa_rr", "Fx_fl", "Fx_fr", "Fx_rl", "Fx_rr",
    "Fy_fl", "Fy_fr", "Fy_rl", "Fy_rr", "Mz_fl", "Mz_fr", "Mz_rl", "Mz_rr",
    "omega_fl", "omega_fr", "omega_rl", "omega_rr", "Tb_fl", "Tb_fr", "Tb_rl", "Tb_rr",
)  # fmt: skip
N_SIGNAL = len(SIGNAL_NAMES)
#: The body-level signals (enough for every OMC; per-wheel signals are for plots).
CORE_SIGNALS = SIGNAL_NAMES[:14]
_FZ, _ALPHA, _KAPPA, _FX, _FY, _MZ, _OMEGA, _TB = 14, 18, 22, 26, 30, 34, 38, 42

LOAD_LAG = 0.02  #: time constant of the accelerations that drive load transfer [s]
V_MIN = 1.0  #: slip-ratio denominator floor [m/s]
SPIN_BETA = 0.5  #: side-slip angle treated as a spin-out [rad]
KP_SPEED, KI_SPEED = 4.0, 1.0  #: PI speed controller gains [1/s], [1/s^2]
K_ABS = 50.0  #: bandwidth of the slip controller's wheel-speed loop [1/s]
LOCK_FRACTION = 0.02  #: ω R_e below this fraction of v_l counts as a locked wheel [-]
LOCK_SPEED = 5.0  #: lock-up is only flagged above this speed [m/s]

STATUS_OK, STATUS_NONFINITE, STATUS_SPIN, STATUS_STALLED, STATUS_LOCKUP, STATUS_STOPPED = range(6)
STATUS_REASONS = {
    STATUS_OK: "",
    STATUS_NONFINITE: "state became non-finite",
    STATUS_SPIN: f"spin-out (|beta| > {SPIN_BETA} rad)",
    STATUS_STALLED: f"vehicle stalled (vx < {V_MIN} m/s)",
    STATUS_LOCKUP: "unintended wheel lock-up",
    STATUS_STOPPED: "",  # reached the requested stop speed: a normal end
}

# vehicle vector layout
(V_M, V_IZ, V_LF, V_LR, V_H, V_TF, V_TR, V_IS, V_HRCF, V_HRCR, V_IW, V_DRAG, V_DRIVE_F,
 V_BRAKE_F, V_IXX, V_KF, V_KR, V_DF, V_DR, V_HP) = range(20)  # fmt: skip
N_VEH = 20


@njit(cache=True)
def _rhs(s, ds, aux, jac, dh, vref, abrake, veh, geo, pm, row0, re, sig_a, sig_k, pres, is52,
         kabs, abs_on, out):  # fmt: skip
    """Derivative ``ds`` of one individual's state ``s``; signals to ``aux``, J blocks to ``jac``.

    ``jac[i]`` = (∂ω̇/∂ω, ∂ω̇/∂κ', ∂κ̇'/∂ω, ∂κ̇'/∂κ', ∂α̇'/∂α') of wheel ``i``.
    """
    vx, vy, r = s[0], s[1], s[2]
    phi, dphi = s[18], s[19]
    m = veh[V_M]
    fz = wheel_loads_with_roll(
        m, veh[V_LF], veh[V_LR], veh[V_H], veh[V_TF], veh[V_TR], veh[V_HRCF], veh[V_HRCR],
        s[20], s[21], veh[V_KF] * phi + veh[V_DF] * dphi, veh[V_KR] * phi + veh[V_DR] * dphi,
    )  # fmt: skip
    delta = dh / veh[V_IS]
    speed_ctrl = not math.isnan(vref)
    e = vref - vx if speed_ctrl else 0.0
    f_drive = m * (KP_SPEED * e + KI_SPEED * s[22]) if speed_ctrl else 0.0
    f_brake = m * abrake
    iw = veh[V_IW]
    sum_x = 0.0
    sum_y = 0.0
    sum_mz = 0.0
    for i in range(4):
        front = i < 2
        d_i = geo[2, i] + (delta if front else 0.0)
        c, sn = math.cos(d_i), math.sin(d_i)
        vxi = vx - geo[1, i] * r
        vyi = vy + geo[0, i] * r
        vl = vxi * c + vyi * sn
        vs = -vxi * sn + vyi * c
        avl = abs(vl)
        den = max(avl, V_MIN)
        alpha = math.atan2(vs, max(avl, 1e-9))
        w = s[3 + i]
        rei = re[i]
        kappa = (w * rei - vl) / den
        ra = avl / sig_a[i]
        rk = avl / sig_k[i]
        ds[7 + i] = ra * (alpha - s[7 + i])
        ds[11 + i] = rk * (kappa - s[11 + i])
        gamma = geo[3, i] + geo[4, i] * phi
        fzi = fz[i] if fz[i] > 0.0 else 0.0
        mf_point(pm[row0 + i], fzi, s[11 + i], s[7 + i], gamma, vl, pres[i], is52[i], True, out)
        fx, fy, my, mz = out[0], out[1], out[3], out[4]
        kxk = out[6] if out[6] > 0.0 else 0.0
        fxb = fx * c - fy * sn
        fyb = fx * sn + fy * c
        sum_x += fxb
        sum_y += fyb
        sum_mz += geo[0, i] * fyb - geo[1, i] * fxb + mz
        share_d = veh[V_DRIVE_F] if front else 1.0 - veh[V_DRIVE_F]
        share_b = veh[V_BRAKE_F] if front else 1.0 - veh[V_BRAKE_F]
        t_drive = 0.5 * share_d * f_drive * rei
        t_dem = 0.5 * share_b * f_brake * rei
        t_brake = t_dem
        controlled = False
        if abs_on and t_dem > 0.0:
            # slip controller: the torque that makes the wheel speed follow
            # ω_ref = v_l (1 + κ*) / R_e with bandwidth K_ABS (ideal ABS)
            k_t = kabs[i]
            w_ref = vl * (1.0 + k_t) / rei
            wdot_des = s[20] * (1.0 + k_t) / rei + K_ABS * (w_ref - w)
            t_abs = t_drive - rei * fx + my - iw * wdot_des
            if t_abs < t_dem:
                t_brake = t_abs if t_abs > 0.0 else 0.0
                controlled = True
        wdot = (t_drive - t_brake - rei * fx + my) / iw
        if w <= 0.0 and wdot < 0.0:
            wdot = 0.0  # a locked wheel does not spin backwards
        ds[3 + i] = wdot
        jac[i, 0] = -K_ABS if controlled else 0.0
        jac[i, 1] = 0.0 if controlled else -rei * kxk / iw
        jac[i, 2] = rk * rei / den
        jac[i, 3] = -rk
        jac[i, 4] = -ra
        aux[_FZ + i] = fzi
        aux[_ALPHA + i] = s[7 + i]
        aux[_KAPPA + i] = s[11 + i]
        aux[_FX + i] = fx
        aux[_FY + i] = fy
        aux[_MZ + i] = mz
        aux[_OMEGA + i] = w
        aux[_TB + i] = t_brake
    ax = (sum_x - veh[V_DRAG] * vx * abs(vx)) / m
    ay = sum_y / m
    ds[0] = ax + r * vy
    ds[1] = ay - r * vx
    ds[2] = sum_mz / veh[V_IZ]
    psi = s[17]
    ds[15] = vx * math.cos(psi) - vy * math.sin(psi)
    ds[16] = vx * math.sin(psi) + vy * math.cos(psi)
    ds[17] = r
    hp = veh[V_HP]
    ds[18] = dphi
    ds[19] = (m * hp * (ay + G * phi) - (veh[V_KF] + veh[V_KR]) * phi
              - (veh[V_DF] + veh[V_DR]) * dphi) / veh[V_IXX]  # fmt: skip
    ds[20] = (ax - s[20]) / LOAD_LAG
    ds[21] = (ay - s[21]) / LOAD_LAG
    ds[22] = e
    ds[23] = math.sqrt(vx * vx + vy * vy)
    aux[0], aux[1], aux[2], aux[3], aux[4] = vx, vy, r, ax, ay
    aux[5] = math.atan2(vy, vx)
    aux[6], aux[7], aux[8] = phi, dphi, dh
    aux[9], aux[10], aux[11], aux[12], aux[13] = s[15], s[16], s[17], s[23], abrake


#: Indices of the matrix functions of one block: φ1(hL/2), e^{hL}, φ1(hL), φ2(hL), φ3(hL).
N_FUN = 5


@njit(cache=True)
def _functions(z, out):
    """``out[:] = φ1(z/2), e^z, φ1(z), φ2(z), φ3(z)`` for a (complex) scalar ``z``.

    ``φ1(z) = (e^z - 1)/z``, ``φ2(z) = (e^z - 1 - z)/z²``,
    ``φ3(z) = (e^z - 1 - z - z²/2)/z³`` (Taylor series for |z| < 0.02, where the
    closed forms lose digits).
    """
    if abs(z) < 0.02:
        h = 0.5 * z
        out[0] = 1.0 + h / 2.0 + h * h / 6.0 + h * h * h / 24.0
        out[1] = np.exp(z)
        out[2] = 1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0
        out[3] = 0.5 + z / 6.0 + z * z / 24.0 + z * z * z / 120.0
        out[4] = 1.0 / 6.0 + z / 24.0 + z * z / 120.0 + z * z * z / 720.0
        return
    inv = 1.0 / z
    eh = np.exp(0.5 * z)
    ez = eh * eh
    p1 = (ez - 1.0) * inv
    p2 = (p1 - 1.0) * inv
    out[0] = 2.0 * (eh - 1.0) * inv
    out[1] = ez
    out[2] = p1
    out[3] = p2
    out[4] = (p2 - 0.5) * inv


@njit(cache=True)
def _block_functions(a, b, c, d, fc, ra, rd, out):
    """The :data:`N_FUN` functions of the real 2×2 matrix M = [[a, b], [c, d]], row-major.

    From the eigenvalues λ = μ ± iν (Sylvester's formula in real form): a complex
    pair (the lightly damped tire–wheel mode) gives ``f(M) = A I + B (M - μ I)/ν``
    with ``f(μ + iν) = A + iB``; real λ1 ≠ λ2 give
    ``f(M) = [f(λ1)(M - λ2 I) - f(λ2)(M - λ1 I)] / (λ1 - λ2)``; nearly equal
    eigenvalues are split by a relative 1e-5 (divided differences accurate to
    ~1e-10); a diagonal M is two scalars. ``fc`` (complex) and ``ra``, ``rd``
    (real) are scratch arrays of length :data:`N_FUN`.
    """
    if b == 0.0 and c == 0.0:  # diagonal (the α' pairs): two real scalars
        _functions(a, ra)
        _functions(d, rd)
        for f in range(N_FUN):
            out[f, 0], out[f, 1], out[f, 2], out[f, 3] = ra[f], 0.0, 0.0, rd[f]
        return
    mu = 0.5 * (a + d)
    disc = 0.25 * (a - d) * (a - d) + b * c
    if disc < 0.0:
        nu = math.sqrt(-disc)
        _functions(complex(mu, nu), fc)
        for f in range(N_FUN):
            re_f, im_f = fc[f].real, fc[f].imag / nu
            out[f, 0] = re_f + im_f * (a - mu)
            out[f, 1] = im_f * b
            out[f, 2] = im_f * c
            out[f, 3] = re_f + im_f * (d - mu)
        return
    root = math.sqrt(disc)
    gap = 1e-5 * (1.0 + abs(mu))
    if root < gap:
        root = gap
    l1 = mu + root
    l2 = mu - root
    _functions(l1, ra)
    _functions(l2, rd)
    inv = 1.0 / (l1 - l2)
    for f in range(N_FUN):
        p, q = ra[f], rd[f]
        out[f, 0] = (p * (a - l2) - q * (a - l1)) * inv
        out[f, 1] = (p - q) * b * inv
        out[f, 2] = (p - q) * c * inv
        out[f, 3] = (p * (d - l2) - q * (d - l1)) * inv


#: The stiff 2-state blocks (state indices): four wheels (ω_i, κ'_i), the α' pairs, the filters.
BLOCKS = np.array([[3, 11], [4, 12], [5, 13], [6, 14], [7, 8], [9, 10], [20, 21]], dtype=np.int64)
N_BLOCKS = BLOCKS.shape[0]
FILTER_BLOCK = 6


@njit(cache=True)
def _block_matrices(jac, lm):
    """The matrices L of the blocks of :data:`BLOCKS` (row-major) from the J entries of ``_rhs``."""
    for i in range(4):
        lm[i, 0], lm[i, 1], lm[i, 2], lm[i, 3] = jac[i, 0], jac[i, 1], jac[i, 2], jac[i, 3]
    lm[4, 0], lm[4, 1], lm[4, 2], lm[4, 3] = jac[0, 4], 0.0, 0.0, jac[1, 4]
    lm[5, 0], lm[5, 1], lm[5, 2], lm[5, 3] = jac[2, 4], 0.0, 0.0, jac[3, 4]
    lm[6, 0], lm[6, 1], lm[6, 2], lm[6, 3] = -1.0 / LOAD_LAG, 0.0, 0.0, -1.0 / LOAD_LAG


@njit(cache=True)
def _mv(m, f, x0, x1):
    """``M_f @ (x0, x1)`` for the 2×2 function ``f`` in ``m`` (row-major)."""
    return m[f, 0] * x0 + m[f, 1] * x1, m[f, 2] * x0 + m[f, 3] * x1


@njit(cache=True)
def _stage(stage, s, fu, fa, fb, da, db, res, m, lm, h):
    """ETD3RK stage on every block of :data:`BLOCKS` (see :func:`integrate`).

    ``stage`` 0 writes Δa, 1 writes Δb, 2 writes x_{n+1} into ``res`` at the block
    states; ``m[blk]`` holds the block's :data:`N_FUN` functions, ``lm[blk]`` its L.
    """
    for blk in range(N_BLOCKS):
        i0, i1 = BLOCKS[blk, 0], BLOCKS[blk, 1]
        mb = m[blk]
        if stage == 0:
            x0, x1 = _mv(mb, 0, fu[i0], fu[i1])
            res[i0], res[i1] = 0.5 * h * x0, 0.5 * h * x1
        elif stage == 1:
            y0, y1 = _mv(mb, 2, 2.0 * fa[i0] - fu[i0], 2.0 * fa[i1] - fu[i1])
            e0, e1 = _mv(mb, 1, da[i0], da[i1])
            res[i0] = h * y0 - 2.0 * (e0 - da[i0])
            res[i1] = h * y1 - 2.0 * (e1 - da[i1])
        else:
            # c_x = φ1 - 3 φ2 + 4 φ3, c_a = 4 φ2 - 8 φ3, c_b = 4 φ3 - φ2
            g0 = fu[i0]
            g1 = fu[i1]
            r0, r1 = _mv(mb, 2, g0, g1)
            x0 = -3.0 * fu[i0] + 4.0 * fa[i0] - fb[i0]
            x1 = -3.0 * fu[i1] + 4.0 * fa[i1] - fb[i1]
            z0 = 4.0 * da[i0] - db[i0]
            z1 = 4.0 * da[i1] - db[i1]
            y0, y1 = _mv(mb, 3, x0, x1)
            w0, w1 = _mv(mb, 3, z0, z1)
            r0 += y0 - (lm[blk, 0] * w0 + lm[blk, 1] * w1)
            r1 += y1 - (lm[blk, 2] * w0 + lm[blk, 3] * w1)
            x0 = 4.0 * fu[i0] - 8.0 * fa[i0] + 4.0 * fb[i0]
            x1 = 4.0 * fu[i1] - 8.0 * fa[i1] + 4.0 * fb[i1]
            z0 = -8.0 * da[i0] + 4.0 * db[i0]
            z1 = -8.0 * da[i1] + 4.0 * db[i1]
            y0, y1 = _mv(mb, 4, x0, x1)
            w0, w1 = _mv(mb, 4, z0, z1)
            r0 += y0 - (lm[blk, 0] * w0 + lm[blk, 1] * w1)
            r1 += y1 - (lm[blk, 2] * w0 + lm[blk, 3] * w1)
            res[i0] = s[i0] + h * r0
            res[i1] = s[i1] + h * r1


@njit(cache=True, parallel=True)
def integrate(x0, delta_h, v_ref, a_brake, dt, every, veh, geo, pm, re, sig_a, sig_k, pres, is52,
              kabs, abs_on, stop_speed, end_ay_above, end_ay_drop, record, signals, status,
              end_step):  # fmt: skip
    """Exponential RK time loop (ETD3RK) over ``B`` independent individuals (``prange`` over B).

    Cox & Matthews 2002 (J. Comput. Phys. 176, eq. 26–28) third-order exponential
    time differencing, for ``x' = L x + N(x, t)`` with ``L`` the block-diagonal
    stiff part of :func:`_rhs` (per wheel the (ω, κ') 2×2 block and the α'
    diagonal, frozen at the step start; the load-transfer lag filters exactly)::

        a = x + h/2 φ1(hL/2) f(x)                      (t + h/2)
        b = x + h φ1(hL) (2 f(a) - f(x)) - 2 (e^{hL} - I)(a - x)   (t + h)
        x+ = x + h [c_x f(x) + c_a f(a) + c_b f(b)] - h L [c_a (a - x) + c_b (b - x)]

    with ``c_x = φ1 - 3φ2 + 4φ3``, ``c_a = 4φ2 - 8φ3``, ``c_b = 4φ3 - φ2`` of ``hL``;
    for ``L = 0`` this is Kutta's third-order method (1/6, 2/3, 1/6).

    Inputs on the half-step grid ``t = j dt/2``, ``j = 0 .. 2n``: ``delta_h``
    ``(1 or B, 2n+1)`` [rad]; ``v_ref`` ``(2n+1,)`` [m/s] (NaN: speed control off);
    ``a_brake`` ``(2n+1,)`` demanded deceleration [m/s²]. Every ``every`` steps the
    signals ``record`` (indices into :data:`SIGNAL_NAMES`) are written to
    ``signals[b, k // every, :]``. A failed individual gets its ``status`` and is
    frozen (its remaining signals stay NaN); one that reaches ``stop_speed`` ends
    normally (``STATUS_STOPPED``), and so does one whose lagged |a_y| exceeds
    ``end_ay_above`` (if > 0) or, after exceeding 2 m/s², falls by the fraction
    ``end_ay_drop`` (if > 0) below its running maximum. ``end_step[b]`` is the
    last integrated step.
    """
    b_count = x0.shape[0]
    n_steps = (v_ref.shape[0] - 1) // 2
    n_rec_sig = record.shape[0]
    h = dt
    filt = np.empty((N_FUN, 4))
    fa_c = np.empty(N_FUN, dtype=np.complex128)
    z = -h / LOAD_LAG
    _block_functions(z, 0.0, 0.0, z, fa_c, np.empty(N_FUN), np.empty(N_FUN), filt)
    for b in prange(b_count):
        s = x0[b].copy()
        fu = np.empty(N_STATE)
        fa = np.empty(N_STATE)
        fb = np.empty(N_STATE)
        da = np.empty(N_STATE)
        db = np.empty(N_STATE)
        xa = np.empty(N_STATE)
        jac = np.zeros((4, 5))
        jac2 = np.zeros((4, 5))
        m = np.empty((N_BLOCKS, N_FUN, 4))
        m[FILTER_BLOCK] = filt
        lm = np.empty((N_BLOCKS, 4))
        ca = np.empty(N_FUN, dtype=np.complex128)
        ra = np.empty(N_FUN)
        rd = np.empty(N_FUN)
        aux = np.zeros(N_SIGNAL)
        junk = np.zeros(N_SIGNAL)
        out = np.empty(N_OUT)
        row0 = 4 * b
        dh_row = delta_h[b] if delta_h.shape[0] > 1 else delta_h[0]
        rb, sab, skb, pb, ib, kb = re[b], sig_a[b], sig_k[b], pres[b], is52[b], kabs[b]
        signals[b, :, :] = np.nan
        end_step[b] = n_steps
        ay_peak = 0.0
        for k in range(n_steps + 1):
            j0 = 2 * k
            _rhs(s, fu, aux, jac, dh_row[j0], v_ref[j0], a_brake[j0], veh, geo, pm, row0, rb, sab,
                 skb, pb, ib, kb, abs_on, out)  # fmt: skip
            if k % every == 0:
                row = k // every
                for j in range(n_rec_sig):
                    signals[b, row, j] = aux[record[j]]
            if k == n_steps:
                break
            _block_matrices(jac, lm)
            for blk in range(N_BLOCKS - 1):  # the filter block is constant
                _block_functions(h * lm[blk, 0], h * lm[blk, 1], h * lm[blk, 2], h * lm[blk, 3],
                                 ca, ra, rd, m[blk])  # fmt: skip
            # stage a at t + h/2
            for j in range(N_STATE):
                da[j] = 0.5 * h * fu[j]
            _stage(0, s, fu, fa, fb, da, db, da, m, lm, h)
            for j in range(N_STATE):
                xa[j] = s[j] + da[j]
            _rhs(xa, fa, junk, jac2, dh_row[j0 + 1], v_ref[j0 + 1], a_brake[j0 + 1], veh, geo, pm,
                 row0, rb, sab, skb, pb, ib, kb, abs_on, out)  # fmt: skip
            # stage b at t + h
            for j in range(N_STATE):
                db[j] = h * (2.0 * fa[j] - fu[j])
            _stage(1, s, fu, fa, fb, da, db, db, m, lm, h)
            for j in range(N_STATE):
                xa[j] = s[j] + db[j]
            _rhs(xa, fb, junk, jac2, dh_row[j0 + 2], v_ref[j0 + 2], a_brake[j0 + 2], veh, geo, pm,
                 row0, rb, sab, skb, pb, ib, kb, abs_on, out)  # fmt: skip
            # x_{n+1}: Kutta's weights for the plain states, the exponential form for the blocks
            for j in range(N_STATE):
                xa[j] = s[j] + h * (fu[j] + 4.0 * fa[j] + fb[j]) / 6.0
            _stage(2, s, fu, fa, fb, da, db, xa, m, lm, h)
            finite = True
            for j in range(N_STATE):
                s[j] = xa[j]
                if not math.isfinite(s[j]):
                    finite = False
            for i in range(4):
                if s[3 + i] < 0.0:
                    s[3 + i] = 0.0
            code = STATUS_OK
            if not finite:
                code = STATUS_NONFINITE
            elif abs(math.atan2(s[1], s[0])) > SPIN_BETA:
                code = STATUS_SPIN
            elif stop_speed > 0.0 and s[0] < stop_speed:
                code = STATUS_STOPPED
            elif s[0] < V_MIN:
                code = STATUS_STALLED
            elif end_ay_above > 0.0 and abs(s[21]) >= end_ay_above:
                code = STATUS_STOPPED
            elif not abs_on and s[0] > LOCK_SPEED:
                for i in range(4):
                    if s[3 + i] * rb[i] < LOCK_FRACTION * s[0]:
                        code = STATUS_LOCKUP
            if code == STATUS_OK and end_ay_drop > 0.0:
                ay_peak = max(ay_peak, abs(s[21]))
                if ay_peak > 2.0 and abs(s[21]) < (1.0 - end_ay_drop) * ay_peak:
                    code = STATUS_STOPPED
            if code != STATUS_OK:
                status[b] = code
                end_step[b] = k
                break
