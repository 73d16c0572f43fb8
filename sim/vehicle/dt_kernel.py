"""Compiled right-hand side and time loop of the batched double-track model.

Axes ISO 8855 (x forward, y left, z up; yaw and roll by the right-hand rule);
tires in ISO-W through :func:`sim.tire.mf_kernel.mf_eval`; SI units. The public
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

Layout (ADR 0022): the batch is cut into one chunk per thread, and a chunk's vehicles advance
together, stage by stage: the wheels' kinematics per vehicle (:func:`_rhs_wheels`), the Magic
Formula at all of the chunk's wheels in one loop that compiles to SIMD code (:func:`_tires`),
then forces and derivatives per vehicle (:func:`_rhs_forces`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sim import vmath as vm
from sim.tire.mf_kernel import mf_eval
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


#: Per-wheel quantities the two halves of the right-hand side share (columns of ``kin``).
K_COS, K_SIN, K_VL, K_DEN, K_RA, K_RK, K_FZ = range(7)
N_KIN = 7


@njit(cache=True, fastmath=vm.FASTMATH, error_model="numpy")
def _rhs_wheels(s, ds, dh, veh, geo, toe_cs, sig_a, sig_k, pres, tire_in, col0, kin):
    """First half of the derivative of one individual's state ``s``: the wheels' kinematics.

    Writes the tire inputs of its four wheels into columns ``col0 .. col0 + 3`` of
    ``tire_in`` (rows: F_z [N], κ' [-], α' [rad], γ [rad], v_l [m/s], p [Pa]; ISO-W), the
    relaxation derivatives ``ds[7:15]`` and the quantities :func:`_rhs_forces` needs into
    ``kin`` (4, :data:`N_KIN`). ``toe_cs`` (2, 4): cos and sin of each wheel's static steer
    ``geo[2]``; a front wheel's steer angle δ + toe comes from the angle-addition theorem.
    """
    vx, vy, r = s[0], s[1], s[2]
    phi, dphi = s[18], s[19]
    fz = wheel_loads_with_roll(
        veh[V_M], veh[V_LF], veh[V_LR], veh[V_H], veh[V_TF], veh[V_TR], veh[V_HRCF],
        veh[V_HRCR], s[20], s[21], veh[V_KF] * phi + veh[V_DF] * dphi,
        veh[V_KR] * phi + veh[V_DR] * dphi,
    )  # fmt: skip
    delta = dh / veh[V_IS]
    sin_d, cos_d = vm.sincos(delta)
    for i in range(4):
        c, sn = toe_cs[0, i], toe_cs[1, i]
        if i < 2:  # front: cos and sin of delta + toe
            c, sn = cos_d * c - sin_d * sn, sin_d * c + cos_d * sn
        vxi = vx - geo[1, i] * r
        vyi = vy + geo[0, i] * r
        vl = vxi * c + vyi * sn
        vs = -vxi * sn + vyi * c
        avl = abs(vl)
        den = max(avl, V_MIN)
        alpha = vm.atan(vs / max(avl, 1e-9))  # = atan2(vs, |v_l|), the denominator is > 0
        ra = avl / sig_a[i]
        rk = avl / sig_k[i]
        kin[i, K_COS], kin[i, K_SIN], kin[i, K_VL], kin[i, K_DEN] = c, sn, vl, den
        kin[i, K_RA], kin[i, K_RK] = ra, rk
        fzi = fz[i] if fz[i] > 0.0 else 0.0
        kin[i, K_FZ] = fzi
        ds[7 + i] = ra * (alpha - s[7 + i])
        j = col0 + i
        tire_in[0, j] = fzi
        tire_in[1, j] = s[11 + i]
        tire_in[2, j] = s[7 + i]
        tire_in[3, j] = geo[3, i] + geo[4, i] * phi
        tire_in[4, j] = vl
        tire_in[5, j] = pres[i]


@njit(cache=True, fastmath=vm.FASTMATH, error_model="numpy", pipeline_class=vm.NoAliasCompiler)
def _tires(pt, is52, fz, kappa, alpha, gamma, vl, pres, fx, fy, my, mz, kxk):
    """The Magic Formula at every wheel of a chunk of vehicles (one vectorised loop).

    ``pt`` (n_params, n): each wheel's coefficients as a column; the other arrays (n,), all
    distinct (compiled with :class:`sim.vmath.NoAliasCompiler`). The loop compiles to SIMD
    code (:func:`sim.tire.mf_kernel.mf_eval`, ADR 0022).
    """
    for j in range(fz.shape[0]):
        r = mf_eval(pt, j, fz[j], kappa[j], alpha[j], gamma[j], vl[j], pres[j], is52[j], True,
                    False)  # fmt: skip
        fx[j] = r[0]
        fy[j] = r[1]
        my[j] = r[3]
        mz[j] = r[4]
        kxk[j] = r[6]


@njit(cache=True, fastmath=vm.FASTMATH, error_model="numpy")
def _rhs_forces(s, ds, aux, jac, dh, vref, abrake, veh, geo, re, kabs, abs_on, tire_out, col0,
                kin):  # fmt: skip
    """Second half of the derivative of one individual: forces, wheel spin and body motion.

    Reads its wheels' tire outputs from columns ``col0 .. col0 + 3`` of ``tire_out`` (rows:
    F_x, F_y, M_y, M_z [N, N m], K_xκ [N]; ISO-W) and ``kin`` from :func:`_rhs_wheels`;
    writes the rest of ``ds``, the signals ``aux`` and the J blocks ``jac``
    (``jac[i]`` = (∂ω̇/∂ω, ∂ω̇/∂κ', ∂κ̇'/∂ω, ∂κ̇'/∂κ', ∂α̇'/∂α') of wheel ``i``).
    """
    vx, vy, r = s[0], s[1], s[2]
    phi, dphi = s[18], s[19]
    m = veh[V_M]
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
        j = col0 + i
        c, sn, vl, den = kin[i, K_COS], kin[i, K_SIN], kin[i, K_VL], kin[i, K_DEN]
        ra, rk = kin[i, K_RA], kin[i, K_RK]
        fx, fy, my, mz = tire_out[0, j], tire_out[1, j], tire_out[2, j], tire_out[3, j]
        kxk = tire_out[4, j] if tire_out[4, j] > 0.0 else 0.0
        fxb = fx * c - fy * sn
        fyb = fx * sn + fy * c
        sum_x += fxb
        sum_y += fyb
        sum_mz += geo[0, i] * fyb - geo[1, i] * fxb + mz
        w = s[3 + i]
        rei = re[i]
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
        kappa = (w * rei - vl) / den
        ds[11 + i] = rk * (kappa - s[11 + i])
        jac[i, 0] = -K_ABS if controlled else 0.0
        jac[i, 1] = 0.0 if controlled else -rei * kxk / iw
        jac[i, 2] = rk * rei / den
        jac[i, 3] = -rk
        jac[i, 4] = -ra
        aux[_FZ + i] = kin[i, K_FZ]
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
    sin_psi, cos_psi = vm.sincos(psi)
    ds[15] = vx * cos_psi - vy * sin_psi
    ds[16] = vx * sin_psi + vy * cos_psi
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


@njit(cache=True, parallel=True, fastmath=vm.FASTMATH, error_model="numpy")
def integrate(x0, delta_h, v_ref, a_brake, hs, every, veh, geo, pm, re, sig_a, sig_k, pres, is52,
              kabs, abs_on, stop_speed, end_ay_above, end_ay_drop, record, signals, status,
              end_step, n_chunks):  # fmt: skip
    """Exponential RK time loop (ETD3RK) over ``B`` independent individuals.

    The batch is cut into one chunk per thread (``prange`` over chunks); each chunk runs
    :func:`_integrate_chunk`, which advances all its individuals together, step by step, so
    that the tire evaluations of every stage are one vectorised loop (:func:`_tires`).

    Cox & Matthews 2002 (J. Comput. Phys. 176, eq. 26–28) third-order exponential
    time differencing, for ``x' = L x + N(x, t)`` with ``L`` the block-diagonal
    stiff part of :func:`_rhs` (per wheel the (ω, κ') 2×2 block and the α'
    diagonal, frozen at the step start; the load-transfer lag filters exactly)::

        a = x + h/2 φ1(hL/2) f(x)                      (t + h/2)
        b = x + h φ1(hL) (2 f(a) - f(x)) - 2 (e^{hL} - I)(a - x)   (t + h)
        x+ = x + h [c_x f(x) + c_a f(a) + c_b f(b)] - h L [c_a (a - x) + c_b (b - x)]

    with ``c_x = φ1 - 3φ2 + 4φ3``, ``c_a = 4φ2 - 8φ3``, ``c_b = 4φ3 - φ2`` of ``hL``;
    for ``L = 0`` this is Kutta's third-order method (1/6, 2/3, 1/6).

    Step sizes ``hs`` ``(n,)`` [s] (uniform or a schedule: fine steps where the inputs and the
    response change fast, longer ones where they do not; see
    :meth:`sim.maneuvers.catalogue.ManeuverSettings.schedule`). Inputs at the step starts,
    middles and ends ``t_0, t_0 + h_0/2, t_1, …`` (``t_k`` = Σ_{i<k} h_i): ``delta_h``
    ``(1 or B, 2n+1)`` [rad]; ``v_ref`` ``(2n+1,)`` [m/s] (NaN: speed control off);
    ``a_brake`` ``(2n+1,)`` demanded deceleration [m/s²]. Every ``every`` steps the
    signals ``record`` (indices into :data:`SIGNAL_NAMES`) are written to
    ``signals[b, k // every, :]``. A failed individual gets its ``status`` and is
    frozen (its remaining signals stay NaN); one that reaches ``stop_speed`` ends
    normally (``STATUS_STOPPED``), and so does one whose lagged |a_y| exceeds
    ``end_ay_above`` (if > 0) or, after exceeding 2 m/s², falls by the fraction
    ``end_ay_drop`` (if > 0) below its running maximum. ``end_step[b]`` is the
    last integrated step. ``n_chunks``: how many chunks (threads) to cut the batch into.
    """
    b_count = x0.shape[0]
    n_chunks = max(1, min(b_count, n_chunks))
    toe_cs = np.empty((2, 4))
    for i in range(4):
        toe_cs[0, i], toe_cs[1, i] = math.cos(geo[2, i]), math.sin(geo[2, i])
    for ch in prange(n_chunks):
        b0 = ch * b_count // n_chunks
        b1 = (ch + 1) * b_count // n_chunks
        _integrate_chunk(b0, b1, x0, delta_h, v_ref, a_brake, hs, every, veh, geo, toe_cs, pm, re,
                         sig_a, sig_k, pres, is52, kabs, abs_on, stop_speed, end_ay_above,
                         end_ay_drop, record, signals, status, end_step)  # fmt: skip


@njit(cache=True, fastmath=vm.FASTMATH, error_model="numpy")
def _integrate_chunk(b0, b1, x0, delta_h, v_ref, a_brake, hs, every, veh, geo, toe_cs, pm, re,
                     sig_a, sig_k, pres, is52, kabs, abs_on, stop_speed, end_ay_above, end_ay_drop,
                     record, signals, status, end_step):  # fmt: skip
    """Individuals ``b0 .. b1 - 1`` of :func:`integrate`, advanced together.

    States are rows (individual, state); the tire inputs and outputs of a stage are columns
    (one per wheel, ``4 (b - b0) + i``), so :func:`_tires` runs over all of them at once.
    A frozen individual (failed or ended) keeps its state and is skipped.
    """
    nb = b1 - b0
    nw = 4 * nb
    n_steps = (v_ref.shape[0] - 1) // 2
    n_rec_sig = record.shape[0]
    pt = np.ascontiguousarray(pm[4 * b0 : 4 * b1].T)
    is52w = np.empty(nw, dtype=np.bool_)
    for j in range(nw):
        is52w[j] = is52[b0 + j // 4, j % 4]
    tin = np.empty((6, nw))
    tout = np.empty((5, nw))
    kin = np.empty((nb, 4, N_KIN))
    S = np.empty((nb, N_STATE))
    FU = np.empty((nb, N_STATE))
    FA = np.empty((nb, N_STATE))
    FB = np.empty((nb, N_STATE))
    DA = np.empty((nb, N_STATE))
    DB = np.empty((nb, N_STATE))
    XA = np.empty((nb, N_STATE))
    JAC = np.zeros((nb, 4, 5))
    JAC2 = np.zeros((nb, 4, 5))
    M = np.empty((nb, N_BLOCKS, N_FUN, 4))
    LM = np.empty((nb, N_BLOCKS, 4))
    ca = np.empty(N_FUN, dtype=np.complex128)
    ra = np.empty(N_FUN)
    rd = np.empty(N_FUN)
    AUX = np.zeros((nb, N_SIGNAL))
    junk = np.zeros(N_SIGNAL)
    active = np.ones(nb, dtype=np.bool_)
    ay_peak = np.zeros(nb)
    h_filter = -1.0  # the step the filter block's functions were computed for
    for lb in range(nb):
        b = b0 + lb
        S[lb] = x0[b]
        signals[b, :, :] = np.nan
        end_step[b] = n_steps
    n_active = nb
    for k in range(n_steps + 1):
        j0 = 2 * k
        # f(x) at the step start
        _stage_rhs(S, FU, AUX, JAC, True, j0, b0, delta_h, v_ref, a_brake, veh, geo, toe_cs, pt,
                   is52w, re, sig_a, sig_k, pres, kabs, abs_on, tin, tout, kin, active,
                   junk)  # fmt: skip
        if k % every == 0:
            row = k // every
            for lb in range(nb):
                if active[lb]:
                    for j in range(n_rec_sig):
                        signals[b0 + lb, row, j] = AUX[lb, record[j]]
        if k == n_steps:
            break
        h = hs[k]
        if h != h_filter:  # the filter block is constant for a given step
            z = -h / LOAD_LAG
            for lb in range(nb):
                _block_functions(z, 0.0, 0.0, z, ca, ra, rd, M[lb, FILTER_BLOCK])
            h_filter = h
        # stage a at t + h/2
        for lb in range(nb):
            if not active[lb]:
                continue
            s, fu, da, xa, m, lm = S[lb], FU[lb], DA[lb], XA[lb], M[lb], LM[lb]
            _block_matrices(JAC[lb], lm)
            for blk in range(N_BLOCKS - 1):  # the filter block is constant
                _block_functions(h * lm[blk, 0], h * lm[blk, 1], h * lm[blk, 2], h * lm[blk, 3],
                                 ca, ra, rd, m[blk])  # fmt: skip
            for j in range(N_STATE):
                da[j] = 0.5 * h * fu[j]
            _stage(0, s, fu, FA[lb], FB[lb], da, DB[lb], da, m, lm, h)
            for j in range(N_STATE):
                xa[j] = s[j] + da[j]
        _stage_rhs(XA, FA, AUX, JAC2, False, j0 + 1, b0, delta_h, v_ref, a_brake, veh, geo,
                   toe_cs, pt, is52w, re, sig_a, sig_k, pres, kabs, abs_on, tin, tout, kin, active,
                   junk)  # fmt: skip
        # stage b at t + h
        for lb in range(nb):
            if not active[lb]:
                continue
            s, fu, fa, db, xa = S[lb], FU[lb], FA[lb], DB[lb], XA[lb]
            for j in range(N_STATE):
                db[j] = h * (2.0 * fa[j] - fu[j])
            _stage(1, s, fu, fa, FB[lb], DA[lb], db, db, M[lb], LM[lb], h)
            for j in range(N_STATE):
                xa[j] = s[j] + db[j]
        _stage_rhs(XA, FB, AUX, JAC2, False, j0 + 2, b0, delta_h, v_ref, a_brake, veh, geo,
                   toe_cs, pt, is52w, re, sig_a, sig_k, pres, kabs, abs_on, tin, tout, kin, active,
                   junk)  # fmt: skip
        # x_{n+1}: Kutta's weights for the plain states, the exponential form for the blocks
        for lb in range(nb):
            if not active[lb]:
                continue
            b = b0 + lb
            s, fu, fa, fb, xa = S[lb], FU[lb], FA[lb], FB[lb], XA[lb]
            for j in range(N_STATE):
                xa[j] = s[j] + h * (fu[j] + 4.0 * fa[j] + fb[j]) / 6.0
            _stage(2, s, fu, fa, fb, DA[lb], DB[lb], xa, M[lb], LM[lb], h)
            finite = True
            for j in range(N_STATE):
                s[j] = xa[j]
                if not math.isfinite(s[j]):
                    finite = False
            for i in range(4):
                if s[3 + i] < 0.0:
                    s[3 + i] = 0.0
            rb = re[b]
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
                ay_peak[lb] = max(ay_peak[lb], abs(s[21]))
                if ay_peak[lb] > 2.0 and abs(s[21]) < (1.0 - end_ay_drop) * ay_peak[lb]:
                    code = STATUS_STOPPED
            if code != STATUS_OK:
                status[b] = code
                end_step[b] = k
                active[lb] = False
                n_active -= 1
        if n_active == 0:
            break


@njit(cache=True, fastmath=vm.FASTMATH, error_model="numpy")
def _stage_rhs(X, F, AUX, JAC, keep_aux, j_in, b0, delta_h, v_ref, a_brake, veh, geo, toe_cs, pt,
               is52w, re, sig_a, sig_k, pres, kabs, abs_on, tin, tout, kin, active,
               junk):  # fmt: skip
    """``F[lb] = f(X[lb])`` for every active individual of a chunk at input sample ``j_in``:
    the wheels' kinematics per individual, the tires all at once, then the forces."""
    nb = X.shape[0]
    single_dh = delta_h.shape[0] == 1
    for lb in range(nb):
        if active[lb]:
            b = b0 + lb
            dh = delta_h[0, j_in] if single_dh else delta_h[b, j_in]
            _rhs_wheels(X[lb], F[lb], dh, veh, geo, toe_cs, sig_a[b], sig_k[b], pres[b], tin,
                        4 * lb, kin[lb])  # fmt: skip
    _tires(pt, is52w, tin[0], tin[1], tin[2], tin[3], tin[4], tin[5], tout[0], tout[1], tout[2],
           tout[3], tout[4])  # fmt: skip
    for lb in range(nb):
        if active[lb]:
            b = b0 + lb
            dh = delta_h[0, j_in] if single_dh else delta_h[b, j_in]
            _rhs_forces(X[lb], F[lb], AUX[lb] if keep_aux else junk, JAC[lb], dh, v_ref[j_in],
                        a_brake[j_in], veh, geo, re[b], kabs[b], abs_on, tout, 4 * lb,
                        kin[lb])  # fmt: skip
