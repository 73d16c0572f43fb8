"""Compiled right-hand side and time loop of the batched double-track model.

Axes ISO 8855 (x forward, y left, z up; yaw and roll by the right-hand rule);
tires in ISO-W through :func:`sim.tire.mf_kernel.mf_eval`; SI units. The public
front end, with the equations written out, is :mod:`sim.vehicle.double_track`.

Scheme: third-order exponential time differencing ETD3RK (Cox & Matthews 2002,
J. Comput. Phys. 176, 430–455, eqs. 26–28; see :func:`integrate`). The stiff,
cheap part of the right-hand side is split off as a block-diagonal linear
operator ``L`` (frozen at the start of each step, from the Jacobian entries): per wheel
the 2×2 block of wheel spin ω and transient slip ratio κ' (the tire–wheel
longitudinal mode, ω_n ≈ 100–250 rad/s, lightly damped, which limits explicit
schemes to a few ms), the relaxation rates of the transient slip angles α'
(τ = σ_α/v ≈ 10–15 ms) and the load-transfer lag filters. These blocks are
integrated with their matrix φ-functions (exact for the linear part); the rest
of the state gets Kutta's explicit third-order weights. Three tire evaluations
per wheel and step. ADR 0005 and ``docs/vehicle-convergence.md`` give the
measurements behind the choice (ROS2 and ETD2 were tried first) and the steps.

Layout (ADR 0022): the batch is cut into one chunk per thread, and a chunk's vehicles advance
together, stage by stage. Its data are structures of arrays (a row per quantity, a column, or
lane, per vehicle), and every part of a stage is one loop over the lanes that compiles to SIMD
code: the wheels' kinematics (:func:`_rhs_wheels`), the Magic Formula per wheel position
(:func:`_tires`), the forces and body motion (:func:`_rhs_forces`), the block matrix
functions (:func:`_block_functions`) and the stage updates (:func:`_stage`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sim import jit_runtime  # noqa: F401  (before the first @njit: the cache folder)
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

#: Rows of the per-wheel quantities the two halves of the right-hand side share (``kin``).
K_COS, K_SIN, K_VL, K_DEN, K_RA, K_RK, K_FZ = range(7)
N_KIN = 7
#: Rows of a wheel's Jacobian entries ``jac[wheel, entry, lane]``: ∂ω̇/∂ω, ∂ω̇/∂κ', ∂κ̇'/∂ω,
#: ∂κ̇'/∂κ' (the tire–wheel block) and ∂α̇'/∂α'.
J_WW, J_WK, J_KW, J_KK, J_AA = range(5)
N_JAC = 5
#: Rows of the tire inputs ``tin[wheel, row, lane]`` and outputs ``tout[wheel, row, lane]``.
TI_FZ, TI_KAPPA, TI_ALPHA, TI_GAMMA, TI_VL, TI_P = range(6)
TO_FX, TO_FY, TO_MY, TO_MZ, TO_KXK = range(5)

#: Lanes per SIMD vector that a chunk's loops are padded to (8 doubles: AVX-512; a multiple of
#: the 4 of AVX2).
LANE_PAD = 8

_JIT, _LOOP = vm.KERNEL, vm.LOOP  # loops over lanes get distinct arrays (noalias)


@njit(**_LOOP)
def _rhs_wheels(n, X, F, DH, veh, geo, toe_cs, sig_a, sig_k, pres, tin, kin):
    """First half of the derivative ``F = f(X)`` of lanes ``0 .. n-1``: the wheels' kinematics.

    Layout (ADR 0022): one column per lane (vehicle) — ``X``, ``F`` (N_STATE, nb); ``DH``
    (nb,) steering-wheel angle [rad]; ``sig_a``, ``sig_k`` relaxation lengths [m] and
    ``pres`` inflation pressure [Pa], (4, nb). Writes each wheel's tire inputs into
    ``tin[wheel]`` (rows F_z [N], κ' [-], α' [rad], γ [rad], v_l [m/s], p [Pa]; ISO-W), the
    relaxation derivatives ``F[7:15]`` and the quantities :func:`_rhs_forces` needs into
    ``kin`` (4, N_KIN, nb). ``toe_cs`` (2, 4): cos and sin of each wheel's static steer
    ``geo[2]``; a front wheel's steer angle δ + toe comes from the angle-addition theorem.
    """
    m, lf, lr, hcg, tf, tr = veh[V_M], veh[V_LF], veh[V_LR], veh[V_H], veh[V_TF], veh[V_TR]
    hrcf, hrcr, i_s = veh[V_HRCF], veh[V_HRCR], veh[V_IS]
    kf, kr, df, dr = veh[V_KF], veh[V_KR], veh[V_DF], veh[V_DR]
    for ln in range(n):  # wheel loads and the steer angle's cos and sin
        phi, dphi = X[18, ln], X[19, ln]
        fl, fr, rl, rr = wheel_loads_with_roll(
            m, lf, lr, hcg, tf, tr, hrcf, hrcr, X[20, ln], X[21, ln], kf * phi + df * dphi,
            kr * phi + dr * dphi,
        )  # fmt: skip
        kin[0, K_FZ, ln] = fl if fl > 0.0 else 0.0
        kin[1, K_FZ, ln] = fr if fr > 0.0 else 0.0
        kin[2, K_FZ, ln] = rl if rl > 0.0 else 0.0
        kin[3, K_FZ, ln] = rr if rr > 0.0 else 0.0
        sin_d, cos_d = vm.sincos(DH[ln] / i_s)
        for i in range(4):  # cos and sin of the wheel's steer angle: delta + toe at the front
            c, sn = toe_cs[0, i], toe_cs[1, i]
            kin[i, K_COS, ln] = cos_d * c - sin_d * sn if i < 2 else c
            kin[i, K_SIN, ln] = sin_d * c + cos_d * sn if i < 2 else sn
    for i in range(4):
        _wheel_kinematics(n, i, X, F[7 + i], geo[0, i], geo[1, i], geo[3, i], geo[4, i], sig_a[i],
                          sig_k[i], pres[i], tin[i], kin[i])  # fmt: skip


@njit(**_LOOP)
def _wheel_kinematics(n, i, X, dalpha, x_w, y_w, gamma0, dgamma, sig_a, sig_k, pres, tin, kin):
    """Wheel ``i``'s slip velocities, transient slip derivative ``dalpha`` and tire inputs.

    ``x_w``, ``y_w``: the wheel's position [m]; ``gamma0``, ``dgamma``: its static camber [rad]
    and camber per roll angle [-]; ``kin`` (N_KIN, nb) already holds its load and the cos and
    sin of its steer angle. No load is conditional (a loop with one does not vectorise).
    """
    for ln in range(n):
        vx, vy, r = X[0, ln], X[1, ln], X[2, ln]
        c, sn = kin[K_COS, ln], kin[K_SIN, ln]
        vxi = vx - y_w * r
        vyi = vy + x_w * r
        vl = vxi * c + vyi * sn
        vs = -vxi * sn + vyi * c
        avl = abs(vl)
        a_prev = X[7 + i, ln]
        alpha = vm.atan(vs / (avl if avl > 1e-9 else 1e-9))  # = atan2(vs, |v_l|)
        ra = avl / sig_a[ln]
        kin[K_VL, ln] = vl
        kin[K_DEN, ln] = avl if avl > V_MIN else V_MIN
        kin[K_RA, ln] = ra
        kin[K_RK, ln] = avl / sig_k[ln]
        dalpha[ln] = ra * (alpha - a_prev)
        tin[TI_FZ, ln] = kin[K_FZ, ln]
        tin[TI_KAPPA, ln] = X[11 + i, ln]
        tin[TI_ALPHA, ln] = a_prev
        tin[TI_GAMMA, ln] = gamma0 + dgamma * X[18, ln]
        tin[TI_VL, ln] = vl
        tin[TI_P, ln] = pres[ln]


@njit(**_LOOP)
def _tires(pt, is52, fz, kappa, alpha, gamma, vl, pres, fx, fy, my, mz, kxk):
    """The Magic Formula at ``fz.shape[0]`` wheels (one vectorised loop).

    ``pt`` (n_params, ≥ n): each wheel's coefficients as a column; the other arrays (n,), all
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


@njit(**_JIT)
def _rhs_forces(n, X, F, aux, jac, DH, vref, abrake, veh, geo, re, kabs, abs_on, tout, kin, sums):
    """Second half of the derivative of lanes ``0 .. n-1``: forces, wheel spin, body motion.

    Reads each wheel's tire outputs ``tout[wheel]`` (rows F_x, F_y, M_y, M_z [N, N m],
    K_xκ [N]; ISO-W) and ``kin`` from :func:`_rhs_wheels`; ``re`` (rolling radius [m]) and
    ``kabs`` (the slip controller's target slip ratio [-]) are (4, nb). Writes the rest of
    ``F``, the signals ``aux`` (N_SIGNAL, nb) and the Jacobian entries ``jac`` (4, N_JAC, nb);
    ``sums`` (3, nb) is scratch for the body forces. One loop over lanes per wheel, then one
    for the body (:func:`_wheel_forces`, :func:`_body_motion`).
    """
    for i in range(4):
        front = i < 2
        share_d = veh[V_DRIVE_F] if front else 1.0 - veh[V_DRIVE_F]
        share_b = veh[V_BRAKE_F] if front else 1.0 - veh[V_BRAKE_F]
        _wheel_forces(n, i, X, F, aux, jac[i], tout[i], kin[i], re[i], kabs[i], geo[0, i],
                      geo[1, i], share_d, share_b, vref, abrake, veh[V_M], veh[V_IW], abs_on,
                      sums)  # fmt: skip
    _body_motion(n, X, F, aux, sums, DH, vref, abrake, veh)


@njit(**_LOOP)
def _wheel_forces(n, i, X, F, aux, jac, tout, kin, re, kabs, x_w, y_w, share_d, share_b, vref,
                  abrake, m, iw, abs_on, sums):  # fmt: skip
    """Wheel ``i``: its forces in body axes (added to ``sums``: F_x, F_y, M_z; wheel 0 starts
    them), wheel-spin and slip derivatives, Jacobian entries ``jac`` (N_JAC, nb), signals.

    Drive torque from the PI speed controller (``vref`` [m/s], NaN: off), shared by
    ``share_d``; brake torque from the deceleration demand ``abrake`` [m/s²], shared by
    ``share_b``, and with ``abs_on`` limited by the slip controller.
    """
    speed_ctrl = not math.isnan(vref)
    f_brake = m * abrake
    for ln in range(n):
        vx, e_int = X[0, ln], X[22, ln]
        e = vref - vx if speed_ctrl else 0.0
        f_drive = m * (KP_SPEED * e + KI_SPEED * e_int) if speed_ctrl else 0.0
        c, sn, vl, den = kin[K_COS, ln], kin[K_SIN, ln], kin[K_VL, ln], kin[K_DEN, ln]
        fx, fy = tout[TO_FX, ln], tout[TO_FY, ln]
        my, mz = tout[TO_MY, ln], tout[TO_MZ, ln]
        kxk = tout[TO_KXK, ln]
        kxk = kxk if kxk > 0.0 else 0.0
        fxb = fx * c - fy * sn
        fyb = fx * sn + fy * c
        mzb = x_w * fyb - y_w * fxb + mz
        s0, s1, s2 = sums[0, ln], sums[1, ln], sums[2, ln]
        sums[0, ln] = fxb if i == 0 else s0 + fxb
        sums[1, ln] = fyb if i == 0 else s1 + fyb
        sums[2, ln] = mzb if i == 0 else s2 + mzb
        w = X[3 + i, ln]
        kap = X[11 + i, ln]
        ax_lag = X[20, ln]
        rei = re[ln]
        t_drive = 0.5 * share_d * f_drive * rei
        t_dem = 0.5 * share_b * f_brake * rei
        # slip controller: the torque that makes the wheel speed follow
        # ω_ref = v_l (1 + κ*) / R_e with bandwidth K_ABS (ideal ABS)
        k_t = kabs[ln]
        w_ref = vl * (1.0 + k_t) / rei
        wdot_des = ax_lag * (1.0 + k_t) / rei + K_ABS * (w_ref - w)
        t_abs = t_drive - rei * fx + my - iw * wdot_des
        controlled = abs_on and t_dem > 0.0 and t_abs < t_dem
        t_abs_pos = t_abs if t_abs > 0.0 else 0.0
        t_brake = t_abs_pos if controlled else t_dem
        wdot = (t_drive - t_brake - rei * fx + my) / iw
        F[3 + i, ln] = 0.0 if (w <= 0.0 and wdot < 0.0) else wdot  # a locked wheel stays
        rk = kin[K_RK, ln]
        kappa = (w * rei - vl) / den
        F[11 + i, ln] = rk * (kappa - kap)
        jac[J_WW, ln] = -K_ABS if controlled else 0.0
        jac[J_WK, ln] = 0.0 if controlled else -rei * kxk / iw
        jac[J_KW, ln] = rk * rei / den
        jac[J_KK, ln] = -rk
        jac[J_AA, ln] = -kin[K_RA, ln]
        aux[_FZ + i, ln] = kin[K_FZ, ln]
        aux[_ALPHA + i, ln] = X[7 + i, ln]
        aux[_KAPPA + i, ln] = kap
        aux[_FX + i, ln] = fx
        aux[_FY + i, ln] = fy
        aux[_MZ + i, ln] = mz
        aux[_OMEGA + i, ln] = w
        aux[_TB + i, ln] = t_brake


@njit(**_LOOP)
def _body_motion(n, X, F, aux, sums, DH, vref, abrake, veh):
    """The body's derivatives (ISO 8855) from the summed tire forces ``sums``, and its signals."""
    m, drag, izz = veh[V_M], veh[V_DRAG], veh[V_IZ]
    hp, ixx = veh[V_HP], veh[V_IXX]
    k_roll, d_roll = veh[V_KF] + veh[V_KR], veh[V_DF] + veh[V_DR]
    speed_ctrl = not math.isnan(vref)
    for ln in range(n):
        vx, vy, r = X[0, ln], X[1, ln], X[2, ln]
        phi, dphi = X[18, ln], X[19, ln]
        ax = (sums[0, ln] - drag * vx * abs(vx)) / m
        ay = sums[1, ln] / m
        F[0, ln] = ax + r * vy
        F[1, ln] = ay - r * vx
        F[2, ln] = sums[2, ln] / izz
        sin_psi, cos_psi = vm.sincos(X[17, ln])
        F[15, ln] = vx * cos_psi - vy * sin_psi
        F[16, ln] = vx * sin_psi + vy * cos_psi
        F[17, ln] = r
        F[18, ln] = dphi
        F[19, ln] = (m * hp * (ay + G * phi) - k_roll * phi - d_roll * dphi) / ixx
        F[20, ln] = (ax - X[20, ln]) / LOAD_LAG
        F[21, ln] = (ay - X[21, ln]) / LOAD_LAG
        F[22, ln] = vref - vx if speed_ctrl else 0.0
        F[23, ln] = vm.sqrt(vx * vx + vy * vy)
        aux[0, ln], aux[1, ln], aux[2, ln], aux[3, ln], aux[4, ln] = vx, vy, r, ax, ay
        aux[5, ln] = vm.atan2(vy, vx)
        aux[6, ln], aux[7, ln], aux[8, ln] = phi, dphi, DH[ln]
        aux[9, ln], aux[10, ln], aux[11, ln] = X[15, ln], X[16, ln], X[17, ln]
        aux[12, ln], aux[13, ln] = X[23, ln], abrake


#: The matrix functions of one block, in order: φ1(hL/2), e^{hL}, φ1(hL), φ2(hL), φ3(hL).
N_FUN = 5
_SERIES_RADIUS = 0.02  #: |z| below which the φ-functions come from their Taylor series


@njit(forceinline=True, **_JIT)
def _phis_real(z):
    """``φ1(z/2), e^z, φ1(z), φ2(z), φ3(z)`` of a real ``z``.

    ``φ1(z) = (e^z - 1)/z``, ``φ2(z) = (e^z - 1 - z)/z²``, ``φ3(z) = (e^z - 1 - z - z²/2)/z³``
    (Hochbruck & Ostermann 2010, Acta Numerica 19, eq. 2.10); their Taylor series for
    |z| < 0.02, where the closed forms lose digits. Both are computed and one is selected, so
    that a loop over lanes has no branch.
    """
    eh = vm.exp(0.5 * z)
    ez = eh * eh
    inv = 1.0 / z
    p1 = (ez - 1.0) * inv
    p2 = (p1 - 1.0) * inv
    c0 = 2.0 * (eh - 1.0) * inv
    c4 = (p2 - 0.5) * inv
    s0 = 1.0 + z * (1.0 / 4.0 + z * (1.0 / 24.0 + z * (1.0 / 192.0)))
    s2 = 1.0 + z * (1.0 / 2.0 + z * (1.0 / 6.0 + z * (1.0 / 24.0)))
    s3 = 0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (1.0 / 120.0)))
    s4 = 1.0 / 6.0 + z * (1.0 / 24.0 + z * (1.0 / 120.0 + z * (1.0 / 720.0)))
    small = abs(z) < _SERIES_RADIUS
    if small:
        return s0, ez, s2, s3, s4
    return c0, ez, p1, p2, c4


@njit(forceinline=True, **_JIT)
def _cmul(ar, ai, br, bi):
    """(ar + i ai)(br + i bi) as (re, im)."""
    return ar * br - ai * bi, ar * bi + ai * br


@njit(forceinline=True, **_JIT)
def _cseries(x, y, c0, c1, c2, c3):
    """c0 + c1 z + c2 z² + c3 z³ for z = x + i y (Horner), as (re, im)."""
    r, i = _cmul(c3, 0.0, x, y)
    r, i = _cmul(r + c2, i, x, y)
    r, i = _cmul(r + c1, i, x, y)
    return r + c0, i


@njit(forceinline=True, **_JIT)
def _phis_complex(x, y):
    """The five functions of :func:`_phis_real` at z = x + i y, as (re, im) pairs (10 values)."""
    s, c = vm.sincos(0.5 * y)
    e = vm.exp(0.5 * x)
    hr, hi = e * c, e * s  # e^{z/2}
    zr, zi = _cmul(hr, hi, hr, hi)  # e^z
    d = 1.0 / (x * x + y * y)
    ir, ii = x * d, -y * d  # 1/z
    p1r, p1i = _cmul(zr - 1.0, zi, ir, ii)
    p2r, p2i = _cmul(p1r - 1.0, p1i, ir, ii)
    p3r, p3i = _cmul(p2r - 0.5, p2i, ir, ii)
    q0r, q0i = _cmul(2.0 * (hr - 1.0), 2.0 * hi, ir, ii)
    s0r, s0i = _cseries(x, y, 1.0, 1.0 / 4.0, 1.0 / 24.0, 1.0 / 192.0)
    s2r, s2i = _cseries(x, y, 1.0, 1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0)
    s3r, s3i = _cseries(x, y, 0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0)
    s4r, s4i = _cseries(x, y, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 720.0)
    if x * x + y * y < _SERIES_RADIUS * _SERIES_RADIUS:
        return s0r, s0i, zr, zi, s2r, s2i, s3r, s3i, s4r, s4i
    return q0r, q0i, zr, zi, p1r, p1i, p2r, p2i, p3r, p3i


@njit(forceinline=True, **_JIT)
def _pair_functions(a, b, c, d):
    """The :data:`N_FUN` functions of the real 2×2 matrix M = [[a, b], [c, d]].

    Returns 20 values, function by function, each row-major. From the eigenvalues
    λ = μ ± ω (Sylvester's formula in real form): ``f(M) = A I + B (M - μ I)`` with, for a
    complex pair μ ± iν (the lightly damped tire–wheel mode), ``A + iνB = f(μ + iν)`` and, for
    real λ1,2 = μ ± r, ``A = (f(λ1) + f(λ2))/2``, ``B = (f(λ1) - f(λ2))/(2r)``; nearly equal
    real eigenvalues are split by a relative 1e-5 (divided differences accurate to ~1e-10).
    Both forms are computed and one is selected (no branch in a loop over lanes).
    """
    mu = 0.5 * (a + d)
    disc = 0.25 * (a - d) * (a - d) + b * c
    nu = vm.sqrt(abs(disc))
    gap = 1e-5 * (1.0 + abs(mu))
    root = nu if nu > gap else gap
    q = _phis_complex(mu, nu)
    p = _phis_real(mu + root)
    s = _phis_real(mu - root)
    cplx = disc < 0.0
    inv_nu = 1.0 / nu
    inv_2r = 0.5 / root
    am, dm = a - mu, d - mu
    a0 = q[0] if cplx else 0.5 * (p[0] + s[0])
    b0 = q[1] * inv_nu if cplx else (p[0] - s[0]) * inv_2r
    a1 = q[2] if cplx else 0.5 * (p[1] + s[1])
    b1 = q[3] * inv_nu if cplx else (p[1] - s[1]) * inv_2r
    a2 = q[4] if cplx else 0.5 * (p[2] + s[2])
    b2 = q[5] * inv_nu if cplx else (p[2] - s[2]) * inv_2r
    a3 = q[6] if cplx else 0.5 * (p[3] + s[3])
    b3 = q[7] * inv_nu if cplx else (p[3] - s[3]) * inv_2r
    a4 = q[8] if cplx else 0.5 * (p[4] + s[4])
    b4 = q[9] * inv_nu if cplx else (p[4] - s[4]) * inv_2r
    return (a0 + b0 * am, b0 * b, b0 * c, a0 + b0 * dm,
            a1 + b1 * am, b1 * b, b1 * c, a1 + b1 * dm,
            a2 + b2 * am, b2 * b, b2 * c, a2 + b2 * dm,
            a3 + b3 * am, b3 * b, b3 * c, a3 + b3 * dm,
            a4 + b4 * am, b4 * b, b4 * c, a4 + b4 * dm)  # fmt: skip


@njit(**_JIT)
def block_functions(a, b, c, d, out):
    """``out[f]`` (N_FUN, 4) = function ``f`` of [[a, b], [c, d]] row-major (scalar entry point
    of :func:`_pair_functions`, for tests and tools)."""
    v = _pair_functions(a, b, c, d)
    for f in range(N_FUN):
        for e in range(4):
            out[f, e] = v[4 * f + e]


@njit(**_JIT)
def _block_functions(n, jac, wm, am, h):
    """The matrix functions of every lane's stiff blocks for step ``h`` [s].

    ``wm`` (4, N_FUN, 4, nb): wheel, function, row-major entry, lane of the (ω, κ') blocks
    hL = h [[J_WW, J_WK], [J_KW, J_KK]] (``jac`` (4, N_JAC, nb)); ``am`` (4, N_FUN, nb): the
    scalar functions of the α' relaxation rates h J_AA.
    """
    for i in range(4):
        _wheel_block_functions(n, jac[i], wm[i], am[i], h)


@njit(**_LOOP)
def _wheel_block_functions(n, jac, wm, am, h):
    """:func:`_block_functions` of one wheel (``jac`` (N_JAC, nb), ``wm`` (N_FUN, 4, nb),
    ``am`` (N_FUN, nb)), one loop over lanes."""
    for ln in range(n):
        v = _pair_functions(h * jac[J_WW, ln], h * jac[J_WK, ln], h * jac[J_KW, ln],
                            h * jac[J_KK, ln])  # fmt: skip
        for f in range(N_FUN):
            for e in range(4):
                wm[f, e, ln] = v[4 * f + e]
        u = _phis_real(h * jac[J_AA, ln])
        for f in range(N_FUN):
            am[f, ln] = u[f]


@njit(forceinline=True, **_JIT)
def _phi_terms(wm, i, f, ln, x0, x1, z0, z1, l00, l01, l10, l11):
    """``M x - L (M z)`` for function ``f`` (``M``) of wheel ``i``'s block at lane ``ln``, with
    that block's L = [[l00, l01], [l10, l11]], for 2-vectors ``x``, ``z`` (stage 2 of
    :func:`_stage`)."""
    m0, m1, m2, m3 = wm[i, f, 0, ln], wm[i, f, 1, ln], wm[i, f, 2, ln], wm[i, f, 3, ln]
    w0 = m0 * z0 + m1 * z1
    w1 = m2 * z0 + m3 * z1
    return m0 * x0 + m1 * x1 - (l00 * w0 + l01 * w1), m2 * x0 + m3 * x1 - (l10 * w0 + l11 * w1)


@njit(**_LOOP)
def _stage(stage, n, s, fu, fa, fb, da, db, res, wm, am, fm, jac, h):
    """ETD3RK stage on the stiff blocks of lanes ``0 .. n-1`` (see :func:`integrate`).

    ``stage`` 0 writes Δa (reads ``fu``), 1 writes Δb (reads ``fu``, ``fa``, ``da``), 2 writes
    x_{n+1} (reads everything) into ``res`` at the block states; ``res`` must not be any input
    (compiled noalias):
    the (ω_i, κ'_i) pairs with their functions ``wm`` and L from ``jac``, the α'_i with ``am``
    and L = J_AA, the two load-transfer filters with ``fm`` and L = -1/LOAD_LAG. In stage 2,
    ``c_x = φ1 - 3 φ2 + 4 φ3``, ``c_a = 4 φ2 - 8 φ3``, ``c_b = 4 φ3 - φ2``.
    """
    for i in range(4):
        i0, i1 = 3 + i, 11 + i
        for ln in range(n):
            u0, u1 = fu[i0, ln], fu[i1, ln]
            if stage == 0:
                x0 = wm[i, 0, 0, ln] * u0 + wm[i, 0, 1, ln] * u1
                x1 = wm[i, 0, 2, ln] * u0 + wm[i, 0, 3, ln] * u1
                res[i0, ln], res[i1, ln] = 0.5 * h * x0, 0.5 * h * x1
            elif stage == 1:
                g0 = 2.0 * fa[i0, ln] - u0
                g1 = 2.0 * fa[i1, ln] - u1
                d0, d1 = da[i0, ln], da[i1, ln]
                y0 = wm[i, 2, 0, ln] * g0 + wm[i, 2, 1, ln] * g1
                y1 = wm[i, 2, 2, ln] * g0 + wm[i, 2, 3, ln] * g1
                e0 = wm[i, 1, 0, ln] * d0 + wm[i, 1, 1, ln] * d1
                e1 = wm[i, 1, 2, ln] * d0 + wm[i, 1, 3, ln] * d1
                res[i0, ln] = h * y0 - 2.0 * (e0 - d0)
                res[i1, ln] = h * y1 - 2.0 * (e1 - d1)
            else:
                l00, l01 = jac[i, J_WW, ln], jac[i, J_WK, ln]
                l10, l11 = jac[i, J_KW, ln], jac[i, J_KK, ln]
                a0, a1, b0, b1 = fa[i0, ln], fa[i1, ln], fb[i0, ln], fb[i1, ln]
                d0, d1, e0, e1 = da[i0, ln], da[i1, ln], db[i0, ln], db[i1, ln]
                r0 = wm[i, 2, 0, ln] * u0 + wm[i, 2, 1, ln] * u1
                r1 = wm[i, 2, 2, ln] * u0 + wm[i, 2, 3, ln] * u1
                t0, t1 = _phi_terms(wm, i, 3, ln, -3.0 * u0 + 4.0 * a0 - b0,
                                    -3.0 * u1 + 4.0 * a1 - b1, 4.0 * d0 - e0, 4.0 * d1 - e1,
                                    l00, l01, l10, l11)  # fmt: skip
                r0 += t0
                r1 += t1
                t0, t1 = _phi_terms(wm, i, 4, ln, 4.0 * u0 - 8.0 * a0 + 4.0 * b0,
                                    4.0 * u1 - 8.0 * a1 + 4.0 * b1, -8.0 * d0 + 4.0 * e0,
                                    -8.0 * d1 + 4.0 * e1, l00, l01, l10, l11)  # fmt: skip
                r0 += t0
                r1 += t1
                res[i0, ln] = s[i0, ln] + h * r0
                res[i1, ln] = s[i1, ln] + h * r1
    for k in range(4):  # the α'_k: functions am, L = J_AA
        _scalar_stage(stage, n, 7 + k, s, fu, fa, fb, da, db, res, am[k, 0], am[k, 1], am[k, 2],
                      am[k, 3], am[k, 4], jac[k, J_AA], h)  # fmt: skip
    for j in (20, 21):  # the load-transfer filters: functions fm, L = -1/LOAD_LAG
        _filter_stage(stage, n, j, s, fu, fa, fb, da, db, res, fm, h)


@njit(forceinline=True, **_JIT)
def _scalar_update(stage, f0, f1, f2, f3, f4, lam, s, u, a, b, d, e, h):
    """One stiff scalar state's stage of :func:`_stage` (``a``, ``b``: f at stages a, b;
    ``d``, ``e``: Δa, Δb)."""
    if stage == 0:
        return 0.5 * h * f0 * u
    if stage == 1:
        return h * f2 * (2.0 * a - u) - 2.0 * (f1 * d - d)
    r = f2 * u + f3 * (-3.0 * u + 4.0 * a - b) - lam * f3 * (4.0 * d - e)
    r += f4 * (4.0 * u - 8.0 * a + 4.0 * b) - lam * f4 * (-8.0 * d + 4.0 * e)
    return s + h * r


@njit(**_LOOP)
def _scalar_stage(stage, n, j, s, fu, fa, fb, da, db, res, f0, f1, f2, f3, f4, lam, h):
    """:func:`_stage` at the stiff scalar state ``j`` with per-lane functions and rate."""
    for ln in range(n):
        res[j, ln] = _scalar_update(stage, f0[ln], f1[ln], f2[ln], f3[ln], f4[ln], lam[ln],
                                    s[j, ln], fu[j, ln], fa[j, ln], fb[j, ln], da[j, ln],
                                    db[j, ln], h)  # fmt: skip


@njit(**_LOOP)
def _filter_stage(stage, n, j, s, fu, fa, fb, da, db, res, fm, h):
    """:func:`_stage` at a load-transfer filter state ``j`` (the same functions in every lane)."""
    f0, f1, f2, f3, f4 = fm[0], fm[1], fm[2], fm[3], fm[4]
    for ln in range(n):
        res[j, ln] = _scalar_update(stage, f0, f1, f2, f3, f4, -1.0 / LOAD_LAG, s[j, ln],
                                    fu[j, ln], fa[j, ln], fb[j, ln], da[j, ln], db[j, ln],
                                    h)  # fmt: skip


@njit(cache=True, parallel=True, fastmath=vm.FASTMATH, error_model="numpy")
def integrate(x0, delta_h, v_ref, a_brake, hs, every, veh, geo, pm, re, sig_a, sig_k, pres, is52,
              kabs, abs_on, stop_speed, end_ay_above, end_ay_drop, record, signals, status,
              end_step, n_chunks):  # fmt: skip
    """Exponential RK time loop (ETD3RK) over ``B`` independent individuals.

    The batch is cut into one chunk per thread (``prange`` over chunks; chunk boundaries at
    whole SIMD vectors, :func:`_chunk_start`); each chunk runs
    :func:`_integrate_chunk`, which advances all its individuals together, step by step, each
    part of a stage one loop over the chunk's vehicles (lanes) that compiles to SIMD code.

    Cox & Matthews 2002 (J. Comput. Phys. 176, eq. 26–28) third-order exponential
    time differencing, for ``x' = L x + N(x, t)`` with ``L`` the block-diagonal
    stiff part of the right-hand side (per wheel the (ω, κ') 2×2 block and the α'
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
    n_chunks = max(1, min((b_count + LANE_PAD - 1) // LANE_PAD, n_chunks))
    toe_cs = np.empty((2, 4))
    for i in range(4):
        toe_cs[0, i], toe_cs[1, i] = math.cos(geo[2, i]), math.sin(geo[2, i])
    for ch in prange(n_chunks):
        b0 = _chunk_start(ch, b_count, n_chunks)
        b1 = _chunk_start(ch + 1, b_count, n_chunks)
        if b1 <= b0:
            continue
        _integrate_chunk(b0, b1, x0, delta_h, v_ref, a_brake, hs, every, veh, geo, toe_cs, pm, re,
                         sig_a, sig_k, pres, is52, kabs, abs_on, stop_speed, end_ay_above,
                         end_ay_drop, record, signals, status, end_step)  # fmt: skip


@njit(**_JIT)
def _chunk_start(ch, b_count, n_chunks):
    """First individual of chunk ``ch``: the even split rounded to whole SIMD vectors
    (:data:`LANE_PAD`), so that no chunk but the last computes padding lanes; ``b_count`` for
    ``ch = n_chunks``."""
    if ch >= n_chunks:
        return b_count
    even = ch * b_count // n_chunks
    return min(b_count, (even + LANE_PAD // 2) // LANE_PAD * LANE_PAD)


@njit(**_JIT)
def _swap_lanes(p, q, lanes, S, PT, IS52, SA, SK, PR, RE, KA, ay_peak):
    """Exchange lanes ``p`` and ``q`` of a chunk: its state and every per-lane constant."""
    lanes[p], lanes[q] = lanes[q], lanes[p]
    ay_peak[p], ay_peak[q] = ay_peak[q], ay_peak[p]
    for j in range(S.shape[0]):
        S[j, p], S[j, q] = S[j, q], S[j, p]
    for i in range(4):
        for j in range(PT.shape[1]):
            PT[i, j, p], PT[i, j, q] = PT[i, j, q], PT[i, j, p]
        IS52[i, p], IS52[i, q] = IS52[i, q], IS52[i, p]
        SA[i, p], SA[i, q] = SA[i, q], SA[i, p]
        SK[i, p], SK[i, q] = SK[i, q], SK[i, p]
        PR[i, p], PR[i, q] = PR[i, q], PR[i, p]
        RE[i, p], RE[i, q] = RE[i, q], RE[i, p]
        KA[i, p], KA[i, q] = KA[i, q], KA[i, p]


@njit(**_LOOP)
def _scale(n, res, c, u):
    """``res = c u`` over the states of lanes ``0 .. n-1``."""
    for j in range(res.shape[0]):
        for ln in range(n):
            res[j, ln] = c * u[j, ln]


@njit(**_LOOP)
def _add(n, res, s, d):
    """``res = s + d`` over the states of lanes ``0 .. n-1``."""
    for j in range(res.shape[0]):
        for ln in range(n):
            res[j, ln] = s[j, ln] + d[j, ln]


@njit(**_LOOP)
def _twice_less(n, res, h, a, u):
    """``res = h (2 a - u)`` over the states of lanes ``0 .. n-1``."""
    for j in range(res.shape[0]):
        for ln in range(n):
            res[j, ln] = h * (2.0 * a[j, ln] - u[j, ln])


@njit(**_LOOP)
def _kutta(n, res, s, h, u, a, b):
    """``res = s + h (u + 4 a + b) / 6`` (Kutta's third-order weights) over lanes ``0 .. n-1``."""
    for j in range(res.shape[0]):
        for ln in range(n):
            res[j, ln] = s[j, ln] + h * (u[j, ln] + 4.0 * a[j, ln] + b[j, ln]) / 6.0


@njit(**_JIT)
def _integrate_chunk(b0, b1, x0, delta_h, v_ref, a_brake, hs, every, veh, geo, toe_cs, pm, re,
                     sig_a, sig_k, pres, is52, kabs, abs_on, stop_speed, end_ay_above, end_ay_drop,
                     record, signals, status, end_step):  # fmt: skip
    """Individuals ``b0 .. b1 - 1`` of :func:`integrate`, advanced together.

    Structure of arrays: every state, derivative, tire input and per-vehicle constant is a
    row over the chunk's lanes, so each part of a stage is one loop over lanes. Lane ``l``
    holds individual ``lanes[l]``; the active ones are lanes ``0 .. n - 1``. When an
    individual fails or ends, its lane is exchanged with the last active one and ``n`` drops,
    so ended individuals cost (almost) nothing; results do not depend on a lane's position.
    The loops run over whole SIMD vectors, ``m`` = n rounded up to :data:`LANE_PAD` lanes: the
    lanes past ``n`` (ended individuals, or copies of the first one that pad the chunk) are
    computed and ignored, because a loop's scalar remainder costs ~8× a vector lane.
    """
    nb = ((b1 - b0 + LANE_PAD - 1) // LANE_PAD) * LANE_PAD
    n_steps = (v_ref.shape[0] - 1) // 2
    n_rec_sig = record.shape[0]
    n_par = pm.shape[1]
    single_dh = delta_h.shape[0] == 1
    PT = np.empty((4, n_par, nb))
    IS52 = np.empty((4, nb), dtype=np.bool_)
    SA, SK, PR, RE, KA = (np.empty((4, nb)), np.empty((4, nb)), np.empty((4, nb)),
                          np.empty((4, nb)), np.empty((4, nb)))  # fmt: skip
    S = np.empty((N_STATE, nb))
    lanes = np.empty(nb, dtype=np.int64)
    for ln in range(nb):
        b = b0 + ln if b0 + ln < b1 else b0
        lanes[ln] = b
        for i in range(4):
            for j in range(n_par):
                PT[i, j, ln] = pm[4 * b + i, j]
            IS52[i, ln] = is52[b, i]
            SA[i, ln], SK[i, ln], PR[i, ln] = sig_a[b, i], sig_k[b, i], pres[b, i]
            RE[i, ln], KA[i, ln] = re[b, i], kabs[b, i]
        for j in range(N_STATE):
            S[j, ln] = x0[b, j]
    for b in range(b0, b1):
        signals[b, :, :] = np.nan
        end_step[b] = n_steps
    FU, FA, FB = np.empty((N_STATE, nb)), np.empty((N_STATE, nb)), np.empty((N_STATE, nb))
    DA, DB, XA = np.empty((N_STATE, nb)), np.empty((N_STATE, nb)), np.empty((N_STATE, nb))
    JAC, JAC2 = np.zeros((4, N_JAC, nb)), np.zeros((4, N_JAC, nb))
    SUMS = np.empty((3, nb))
    WM = np.empty((4, N_FUN, 4, nb))
    AM = np.empty((4, N_FUN, nb))
    FM = np.empty(N_FUN)
    AUX = np.zeros((N_SIGNAL, nb))
    DH = np.empty(nb)
    TIN = np.empty((4, 6, nb))
    TOUT = np.empty((4, 5, nb))
    KIN = np.empty((4, N_KIN, nb))
    ay_peak = np.zeros(nb)
    h_filter = -1.0  # the step the filter block's functions were computed for
    n = b1 - b0
    for k in range(n_steps + 1):
        j0 = 2 * k
        m = min(nb, ((n + LANE_PAD - 1) // LANE_PAD) * LANE_PAD)
        # f(x) at the step start
        _stage_rhs(m, S, FU, AUX, JAC, j0, lanes, single_dh, delta_h, v_ref, a_brake, veh, geo,
                   toe_cs, PT, IS52, RE, SA, SK, PR, KA, abs_on, TIN, TOUT, KIN, DH,
                   SUMS)  # fmt: skip
        if k % every == 0:
            row = k // every
            for ln in range(n):
                for j in range(n_rec_sig):
                    signals[lanes[ln], row, j] = AUX[record[j], ln]
        if k == n_steps:
            break
        h = hs[k]
        if h != h_filter:  # the filter block is the same for every lane and a given step
            u = _phis_real(-h / LOAD_LAG)
            for f in range(N_FUN):
                FM[f] = u[f]
            h_filter = h
        _block_functions(m, JAC, WM, AM, h)
        # stage a at t + h/2
        _scale(m, DA, 0.5 * h, FU)
        # (the stage's unused inputs get other arrays than its output: it is compiled noalias)
        _stage(0, m, S, FU, FA, FB, DB, DB, DA, WM, AM, FM, JAC, h)
        _add(m, XA, S, DA)
        _stage_rhs(m, XA, FA, AUX, JAC2, j0 + 1, lanes, single_dh, delta_h, v_ref, a_brake, veh,
                   geo, toe_cs, PT, IS52, RE, SA, SK, PR, KA, abs_on, TIN, TOUT, KIN,
                   DH, SUMS)  # fmt: skip
        # stage b at t + h
        _twice_less(m, DB, h, FA, FU)
        _stage(1, m, S, FU, FA, FB, DA, DA, DB, WM, AM, FM, JAC, h)
        _add(m, XA, S, DB)
        _stage_rhs(m, XA, FB, AUX, JAC2, j0 + 2, lanes, single_dh, delta_h, v_ref, a_brake, veh,
                   geo, toe_cs, PT, IS52, RE, SA, SK, PR, KA, abs_on, TIN, TOUT, KIN,
                   DH, SUMS)  # fmt: skip
        # x_{n+1}: Kutta's weights for the plain states, the exponential form for the blocks
        _kutta(m, XA, S, h, FU, FA, FB)
        _stage(2, m, S, FU, FA, FB, DA, DB, XA, WM, AM, FM, JAC, h)
        S, XA = XA, S
        for i in range(4):
            for ln in range(m):
                if S[3 + i, ln] < 0.0:
                    S[3 + i, ln] = 0.0
        # checks, last lane first, so that an ended lane can take the last active one's place
        for ln in range(n - 1, -1, -1):
            finite = True
            for j in range(N_STATE):
                if not math.isfinite(S[j, ln]):
                    finite = False
            vx = S[0, ln]
            code = STATUS_OK
            if not finite:
                code = STATUS_NONFINITE
            elif abs(math.atan2(S[1, ln], vx)) > SPIN_BETA:
                code = STATUS_SPIN
            elif stop_speed > 0.0 and vx < stop_speed:
                code = STATUS_STOPPED
            elif vx < V_MIN:
                code = STATUS_STALLED
            elif end_ay_above > 0.0 and abs(S[21, ln]) >= end_ay_above:
                code = STATUS_STOPPED
            elif not abs_on and vx > LOCK_SPEED:
                for i in range(4):
                    if S[3 + i, ln] * RE[i, ln] < LOCK_FRACTION * vx:
                        code = STATUS_LOCKUP
            if code == STATUS_OK and end_ay_drop > 0.0:
                ay_peak[ln] = max(ay_peak[ln], abs(S[21, ln]))
                if ay_peak[ln] > 2.0 and abs(S[21, ln]) < (1.0 - end_ay_drop) * ay_peak[ln]:
                    code = STATUS_STOPPED
            if code != STATUS_OK:
                b = lanes[ln]
                status[b] = code
                end_step[b] = k
                _swap_lanes(ln, n - 1, lanes, S, PT, IS52, SA, SK, PR, RE, KA, ay_peak)
                n -= 1
        if n == 0:
            break


@njit(**_JIT)
def _stage_rhs(n, X, F, AUX, JAC, j_in, lanes, single_dh, delta_h, v_ref, a_brake, veh, geo,
               toe_cs, PT, IS52, RE, SA, SK, PR, KA, abs_on, TIN, TOUT, KIN, DH, SUMS):  # fmt: skip
    """``F = f(X)`` for lanes ``0 .. n - 1`` of a chunk at input sample ``j_in``: the wheels'
    kinematics, the Magic Formula at every wheel (one loop per wheel position), the forces."""
    for ln in range(n):
        DH[ln] = delta_h[0, j_in] if single_dh else delta_h[lanes[ln], j_in]
    _rhs_wheels(n, X, F, DH, veh, geo, toe_cs, SA, SK, PR, TIN, KIN)
    for i in range(4):
        ti, to = TIN[i], TOUT[i]
        _tires(PT[i], IS52[i], ti[0, :n], ti[1, :n], ti[2, :n], ti[3, :n], ti[4, :n], ti[5, :n],
               to[0, :n], to[1, :n], to[2, :n], to[3, :n], to[4, :n])  # fmt: skip
    _rhs_forces(n, X, F, AUX, JAC, DH, v_ref[j_in], a_brake[j_in], veh, geo, RE, KA, abs_on,
                TOUT, KIN, SUMS)  # fmt: skip
