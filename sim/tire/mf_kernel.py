"""Compiled point kernel of the Magic Formula 5.2 / 6.1 / 6.2 model.

:func:`mf_eval` evaluates one operating point of one tire; :func:`mf_batch`
loops over a flat array of points (any mix of tires) in compiled code. The
vehicle model's compiled time loop inlines :func:`mf_eval` into its loop over
the wheels of a batch of vehicles, so the equations exist once. Elementary
functions come from :mod:`sim.vmath`, so both loops vectorise (ADR 0022).
:func:`sim.tire.magic_formula.evaluate` is the array front end.

Equations (MFeval 4.0 choices, useMode 111): Pacejka 2012 eqs. 4.E1-4.E78 with
Besselink et al. 2010 A54-A60 and the draft eq. 49 for Mx; MF 5.2 variants for
``is52`` (FITTYP 5/6/21). ISO-W axes, SI units. Each function names the
equations it implements.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sim import jit_runtime  # noqa: F401  (before the first @njit: the cache folder)
from sim import vmath as vm
from sim.tire import mf_index as ix

#: Singularity guard epsilon of every eps term (book eq. 4.E6a; MFeval value).
EPS = 1e-6

# Bit flags of what the limit checks changed at a point (see LimitReport).
F_ALPMIN, F_ALPMAX, F_CAMMIN, F_CAMMAX = 1, 2, 4, 8
F_FZMAX, F_FZMIN, F_PRESMIN, F_PRESMAX = 16, 32, 64, 128
F_KPUMIN, F_KPUMAX, F_VXLOW, F_FZ_NEGATIVE = 256, 512, 1024, 2048
F_EX, F_EY, F_ET, F_EXA, F_EYK = 4096, 8192, 16384, 32768, 65536

INPUT_FLAGS = {
    "ALPMIN": F_ALPMIN, "ALPMAX": F_ALPMAX, "CAMMIN": F_CAMMIN, "CAMMAX": F_CAMMAX,
    "FZMAX": F_FZMAX, "FZMIN": F_FZMIN, "PRESMIN": F_PRESMIN, "PRESMAX": F_PRESMAX,
    "KPUMIN": F_KPUMIN, "KPUMAX": F_KPUMAX, "VXLOW": F_VXLOW, "FZ_NEGATIVE": F_FZ_NEGATIVE,
}  # fmt: skip
COEFFICIENT_FLAGS = {"Ex": F_EX, "Ey": F_EY, "Et": F_ET, "Exa": F_EXA, "Eyk": F_EYK}

#: Columns of the kernel output row, in order.
OUTPUT_COLUMNS = (
    "Fx", "Fy", "Mx", "My", "Mz", "Kya", "Kxk", "mux", "muy", "t", "Mzr",
    "Fz_used", "kappa_used", "alpha_used", "gamma_used", "P_used",
)  # fmt: skip
N_OUT = len(OUTPUT_COLUMNS)


def _column_function():
    """``column(p, c)``: the coefficients of tire ``c`` (column ``c`` of ``p``) as a tuple.

    The equations read their coefficients from this tuple, a plain value, rather than from
    the array: numba reference-counts an array that stays live across the branches of an
    inlined function, and those counting calls stop the loop from vectorising. Generated,
    because the tuple is written out element by element (one per name in
    :data:`sim.tire.mf_index.NAMES`).
    """
    items = ", ".join(f"p[{i}, c]" for i in range(len(ix.NAMES)))
    namespace: dict = {}
    exec(f"def column(p, c):\n    return ({items},)\n", namespace)
    return njit(inline="always")(namespace["column"])


column = _column_function()


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _sign(x: float) -> float:
    """MATLAB sign: -1, 0, +1."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _sign1(x: float) -> float:
    """sign with sign(0) = +1 (MFeval's singularity convention)."""
    return -1.0 if x < 0.0 else 1.0


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _saturate(x: float, lo: float, hi: float, flag_lo: int, flag_hi: int) -> tuple[float, int]:
    """Clamp ``x`` to ``[lo, hi]`` (lower bound first, as MFeval); return the flag that acted."""
    if x < lo:
        return lo, flag_lo
    if x > hi:
        return hi, flag_hi
    return x, 0


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _curve(B: float, C: float, D: float, E: float, x: float) -> float:
    """Magic Formula D sin(C atan(Bx - E(Bx - atan Bx))) [book eq. 4.49]."""
    bx = B * x
    return D * vm.sin(C * vm.atan(bx - E * (bx - vm.atan(bx))))


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _weight(B: float, C: float, E: float, x: float) -> float:
    """Combined-slip weighting cos(C atan(Bx - E(Bx - atan Bx))) [book 4.E52, 4.E60]."""
    bx = B * x
    return vm.cos(C * vm.atan(bx - E * (bx - vm.atan(bx))))


@njit(cache=True, forceinline=True, fastmath=vm.FASTMATH, error_model="numpy")
def _cos_from_tan(x: float, tan_x: float) -> float:
    """cos x from tan x: 1/sqrt(1 + tan² x) for |x| < π/2 (where cos x > 0), else ``math.cos``."""
    if abs(x) < 0.5 * math.pi:
        return 1.0 / vm.sqrt(1.0 + tan_x * tan_x)
    return vm.cos(x)


@njit(cache=True, inline="always", fastmath=vm.FASTMATH, error_model="numpy")
def _mx(q, Fz, g, dpi, Fy, R0, Fz0):
    """Overturning moment [Besselink 2010 draft eq. 49], low-load reduction (MFeval)."""
    Fz_mx = Fz
    if Fz < q[ix.FZMIN]:
        Fz_mx = Fz * (Fz / q[ix.FZMIN]) ** 2
    return R0 * Fz_mx * q[ix.LMX] * (
        q[ix.QSX1] * q[ix.LVMX]
        - q[ix.QSX2] * g * (1.0 + q[ix.PPMX1] * dpi)
        - q[ix.QSX12] * g * abs(g)
        + q[ix.QSX3] * Fy / Fz0
        + q[ix.QSX4]
        * vm.cos(q[ix.QSX5] * vm.atan((q[ix.QSX6] * Fz_mx / Fz0) ** 2))
        * vm.sin(q[ix.QSX7] * g + q[ix.QSX8] * vm.atan(q[ix.QSX9] * Fy / Fz0))
        + q[ix.QSX10] * vm.atan(q[ix.QSX11] * Fz_mx / Fz0) * g
    ) + R0 * Fy * q[ix.LMX] * (q[ix.QSX13] + q[ix.QSX14] * abs(g))


@njit(cache=True, inline="always", fastmath=vm.FASTMATH, error_model="numpy")
def _fy0(q, Fz, alpha, gamma, dfz, dpi, fz0p, r_smooth, is52):
    """Pure lateral force [book 4.E19-4.E30; MF 5.2 SHy with PHY3].

    Returns (Fy0, muy, Kya, SHy, SVy, By, Cy, Ey_clamped).
    """
    Kya = (
        q[ix.PKY1] * fz0p * (1.0 + q[ix.PPY1] * dpi) * (1.0 - q[ix.PKY3] * abs(gamma))
        * vm.sin(q[ix.PKY4] * vm.atan((Fz / fz0p) / (
            (q[ix.PKY2] + q[ix.PKY5] * gamma * gamma) * (1.0 + q[ix.PPY2] * dpi))))
        * q[ix.LKY]
    )  # fmt: skip
    SVyg = Fz * (q[ix.PVY3] + q[ix.PVY4] * dfz) * gamma * q[ix.LKYC] * q[ix.LMUY]
    if is52:
        SHy = (q[ix.PHY1] + q[ix.PHY2] * dfz) * q[ix.LHY] + q[ix.PHY3] * gamma * q[ix.LKYC]
    else:
        Kyg0 = Fz * (q[ix.PKY6] + q[ix.PKY7] * dfz) * (1.0 + q[ix.PPY5] * dpi) * q[ix.LKYC]
        SHy = (q[ix.PHY1] + q[ix.PHY2] * dfz) * q[ix.LHY] + (Kyg0 * gamma - SVyg) / (
            Kya + EPS * _sign1(Kya)
        )
    SVy = (Fz * (q[ix.PVY1] + q[ix.PVY2] * dfz) * q[ix.LVY] * q[ix.LMUY] + SVyg) * r_smooth
    SHy = SHy * r_smooth
    ay = alpha + SHy
    Cy = q[ix.PCY1] * q[ix.LCY]
    muy = (
        (q[ix.PDY1] + q[ix.PDY2] * dfz) * (1.0 + q[ix.PPY3] * dpi + q[ix.PPY4] * dpi * dpi)
        * (1.0 - q[ix.PDY3] * gamma * gamma) * q[ix.LMUY]
    )  # fmt: skip
    Dy = muy * Fz
    Ey = (
        (q[ix.PEY1] + q[ix.PEY2] * dfz)
        * (1.0 + q[ix.PEY5] * gamma * gamma - (q[ix.PEY3] + q[ix.PEY4] * gamma) * _sign1(ay))
        * q[ix.LEY]
    )
    clamped = Ey > 1.0
    if clamped:
        Ey = 1.0
    By = Kya / (Cy * Dy + EPS * _sign1(Dy))
    Fy0 = _curve(By, Cy, Dy, Ey, ay) + SVy
    if Fz == 0.0:
        muy = 0.0
    return Fy0, muy, Kya, SHy, SVy, By, Cy, clamped


@njit(cache=True, inline="always", fastmath=vm.FASTMATH, error_model="numpy")
def _svyk(q, Fz, kappa, alpha, gamma, muy, dfz, r_smooth):
    """kappa-induced side force S_Vyk [book 4.E66-4.E67], low-speed reduced."""
    DVyk = muy * Fz * (q[ix.RVY1] + q[ix.RVY2] * dfz + q[ix.RVY3] * gamma)
    DVyk = DVyk / vm.sqrt(1.0 + (q[ix.RVY4] * alpha) ** 2)  # cos(atan(RVY4 alpha))
    return DVyk * vm.sin(q[ix.RVY5] * vm.atan(q[ix.RVY6] * kappa)) * q[ix.LVYKA] * r_smooth


@njit(cache=True, inline="always", fastmath=vm.FASTMATH, error_model="numpy")
def mf_eval(p, c, Fz_in, kappa_in, alpha_in, gamma_in, Vx, P_in, is52, limits, mx):
    """Evaluate one point of one tire: :data:`OUTPUT_COLUMNS` and the limit flags.

    Inlined into the loops that call it (over points in :func:`mf_batch`, over the wheels of
    a batch of vehicles in :mod:`sim.vehicle.dt_kernel`) and written without library calls
    (:mod:`sim.vmath`), so those loops compile to SIMD code.

    Parameters
    ----------
    p : float64[:, :]
        Coefficients, one column per tire, rows in :data:`sim.tire.mf_index.NAMES` order.
    c : int
        The column (tire) of this point.
    Fz_in, kappa_in, alpha_in, gamma_in, Vx, P_in : float
        Load [N], slip ratio [-], slip angle [rad], inclination [rad], speed
        [m/s], pressure [Pa].
    is52 : bool
        MF 5.2 equation branch (FITTYP 5/6/21).
    limits : bool
        Apply the .tir input ranges and the low-speed model.
    mx : bool
        Compute the overturning moment; ``False`` gives NaN for ``Mx`` and saves its six
        transcendental functions (the vehicle model does not use it).

    Returns
    -------
    tuple
        The :data:`N_OUT` outputs in :data:`OUTPUT_COLUMNS` order, then the bit flags of
        the limits that acted (``F_*`` constants, int).
    """
    q = column(p, c)
    flags = 0
    Fz = Fz_in
    if Fz < 0.0:
        Fz = 0.0
        flags |= F_FZ_NEGATIVE
    uFz = Fz
    kappa, alpha, gamma, pr = kappa_in, alpha_in, gamma_in, P_in
    r_smooth = 1.0
    Fz_floor = Fz
    tan_alpha = vm.tan(alpha)
    if limits:
        VXLOW = q[ix.VXLOW]
        absV = abs(Vx)
        if absV <= VXLOW:
            flags |= F_VXLOW
            r_smooth = 1.0 - 0.5 * (1.0 + vm.cos(math.pi * Vx / VXLOW))
            kappa = kappa * (absV / VXLOW)
        speed_sum = absV + abs(tan_alpha * Vx)
        if speed_sum < VXLOW:
            alpha = alpha * speed_sum / VXLOW
        alpha, f = _saturate(alpha, q[ix.ALPMIN], q[ix.ALPMAX], F_ALPMIN, F_ALPMAX)
        flags |= f
        if alpha != alpha_in:
            tan_alpha = vm.tan(alpha)
        gamma, f = _saturate(gamma, q[ix.CAMMIN], q[ix.CAMMAX], F_CAMMIN, F_CAMMAX)
        flags |= f
        if Fz > q[ix.FZMAX]:
            Fz = q[ix.FZMAX]
            flags |= F_FZMAX
        Fz_floor = Fz
        if Fz < q[ix.FZMIN]:
            Fz_floor = q[ix.FZMIN]
            if Fz > 0.0:
                flags |= F_FZMIN
        pr, f = _saturate(pr, q[ix.PRESMIN], q[ix.PRESMAX], F_PRESMIN, F_PRESMAX)
        flags |= f
        kappa, f = _saturate(kappa, q[ix.KPUMIN], q[ix.KPUMAX], F_KPUMIN, F_KPUMAX)
        flags |= f
    Fz_m = 0.0 if Fz <= 0.0 else Fz_floor  # load of the aligning-torque terms

    # basic quantities [book 4.E1, 4.E2, 4.E6]
    Fz0 = q[ix.FNOMIN]
    R0 = q[ix.UNLOADED_RADIUS]
    fz0p = q[ix.LFZO] * Fz0
    dfz = (Fz - fz0p) / fz0p
    dpi = (pr - q[ix.NOMPRES]) / q[ix.NOMPRES]
    Vsy = tan_alpha * abs(Vx)
    cos_alpha_prime = Vx / (vm.sqrt(Vx * Vx + Vsy * Vsy) + EPS)
    g = gamma

    # pure longitudinal force [book 4.E9-4.E18]
    Cx = q[ix.PCX1] * q[ix.LCX]
    mux = (
        (q[ix.PDX1] + q[ix.PDX2] * dfz) * (1.0 + q[ix.PPX3] * dpi + q[ix.PPX4] * dpi * dpi)
        * (1.0 - q[ix.PDX3] * g * g) * q[ix.LMUX]
    )  # fmt: skip
    if Fz == 0.0:
        mux = 0.0
    Dx = mux * Fz
    Kxk = (
        Fz * (q[ix.PKX1] + q[ix.PKX2] * dfz) * vm.exp(q[ix.PKX3] * dfz)
        * (1.0 + q[ix.PPX1] * dpi + q[ix.PPX2] * dpi * dpi) * q[ix.LKX]
    )  # fmt: skip
    Bx = Kxk / (Cx * Dx + EPS * _sign1(Dx))
    SHx = (q[ix.PHX1] + q[ix.PHX2] * dfz) * q[ix.LHX] * r_smooth
    SVx = Fz * (q[ix.PVX1] + q[ix.PVX2] * dfz) * q[ix.LVX] * q[ix.LMUX] * r_smooth
    kx = kappa + SHx
    Ex = (
        (q[ix.PEX1] + q[ix.PEX2] * dfz + q[ix.PEX3] * dfz * dfz)
        * (1.0 - q[ix.PEX4] * _sign(kx))
        * q[ix.LEX]
    )
    if Ex > 1.0:
        Ex = 1.0
        flags |= F_EX
    Fx0 = _curve(Bx, Cx, Dx, Ex, kx) + SVx
    if Vx < 0.0:
        Fx0 = -Fx0

    # pure lateral force, with camber and at gamma = 0 (for Mz)
    Fy0, muy, Kya, SHy, SVy, By, Cy, ey_clamped = _fy0(
        q, Fz, alpha, g, dfz, dpi, fz0p, r_smooth, is52
    )
    if ey_clamped:
        flags |= F_EY
    # (computed unconditionally: a call inside a branch keeps the loop from vectorising)
    Fy0_g0, muy_g0, _k, _sh, _sv, _b, _c, _e = _fy0(
        q, Fz, alpha, 0.0, dfz, dpi, fz0p, r_smooth, is52
    )

    # aligning-torque coefficients [book 4.E34-4.E47, Besselink A58/A60]
    SHt = q[ix.QHZ1] + q[ix.QHZ2] * dfz + (q[ix.QHZ3] + q[ix.QHZ4] * dfz) * g
    Kya_p = Kya + EPS * _sign1(Kya)
    alpha_r = alpha + SHy + SVy / Kya_p
    alpha_t = alpha + SHt
    Dt = (
        (q[ix.QDZ1] + q[ix.QDZ2] * dfz) * (1.0 - q[ix.PPZ1] * dpi)
        * (1.0 + q[ix.QDZ3] * g + q[ix.QDZ4] * g * g) * Fz_m * (R0 / fz0p) * q[ix.LTR]
    )  # fmt: skip
    Bt = (
        (q[ix.QBZ1] + q[ix.QBZ2] * dfz + q[ix.QBZ3] * dfz * dfz)
        * (1.0 + q[ix.QBZ4] * g + q[ix.QBZ5] * abs(g)) * q[ix.LKY] / q[ix.LMUY]
    )  # fmt: skip
    Ct = q[ix.QCZ1]
    Et = (q[ix.QEZ1] + q[ix.QEZ2] * dfz + q[ix.QEZ3] * dfz * dfz) * (
        1.0 + (q[ix.QEZ4] + q[ix.QEZ5] * g) * (2.0 / math.pi) * vm.atan(Bt * Ct * alpha_t)
    )
    if Et > 1.0:
        Et = 1.0
        flags |= F_ET
    Dr_cam = (q[ix.QDZ8] + q[ix.QDZ9] * dfz) * (1.0 + q[ix.PPZ2] * dpi) + (
        q[ix.QDZ10] + q[ix.QDZ11] * dfz
    ) * abs(g)
    Dr = (
        Fz_m * R0 * ((q[ix.QDZ6] + q[ix.QDZ7] * dfz) * q[ix.LRES] + Dr_cam * g * q[ix.LKZC])
        * q[ix.LMUY] * _sign(Vx) * _cos_from_tan(alpha, tan_alpha)
    )  # fmt: skip
    Br = q[ix.QBZ9] * q[ix.LKY] / q[ix.LMUY] + q[ix.QBZ10] * By * Cy

    # combined longitudinal force [book 4.E50-4.E57]
    Exa = q[ix.REX1] + q[ix.REX2] * dfz
    if Exa > 1.0:
        Exa = 1.0
        flags |= F_EXA
    Cxa = q[ix.RCX1]
    SHxa = q[ix.RHX1]
    Bxa = (q[ix.RBX1] + q[ix.RBX3] * g * g) * q[ix.LXAL] / vm.sqrt(1.0 + (q[ix.RBX2] * kappa) ** 2)
    Gxa = _weight(Bxa, Cxa, Exa, alpha + SHxa) / _weight(Bxa, Cxa, Exa, SHxa)
    Fx = Gxa * Fx0

    # combined lateral force [book 4.E58-4.E67]
    SHyk = q[ix.RHY1] + q[ix.RHY2] * dfz
    Eyk = q[ix.REY1] + q[ix.REY2] * dfz
    if Eyk > 1.0:
        Eyk = 1.0
        flags |= F_EYK
    Cyk = q[ix.RCY1]
    Byk = (
        (q[ix.RBY1] + q[ix.RBY4] * g * g)
        * q[ix.LYKA]
        / vm.sqrt(1.0 + (q[ix.RBY2] * (alpha - q[ix.RBY3])) ** 2)
    )
    Gyk = _weight(Byk, Cyk, Eyk, kappa + SHyk) / _weight(Byk, Cyk, Eyk, SHyk)
    Fy = Gyk * Fy0 + _svyk(q, Fz, kappa, alpha, g, muy, dfz, r_smooth)

    Mx = _mx(q, Fz, g, dpi, Fy, R0, Fz0)
    if not mx:
        Mx = math.nan

    # rolling resistance moment [Besselink A48; MF 5.2 manual], MFeval reductions
    My = 0.0
    if Vx != 0.0:
        Fz_my = uFz
        if uFz < q[ix.FZMIN]:
            Fz_my = uFz * (uFz / q[ix.FZMIN])
        vr = Vx / q[ix.LONGVL]
        base = q[ix.QSY1] + q[ix.QSY2] * (Fx / Fz0) + q[ix.QSY3] * abs(vr) + q[ix.QSY4] * vr**4
        if is52:
            My = -R0 * Fz_my * q[ix.LMY] * base
        else:
            cam = (q[ix.QSY5] + q[ix.QSY6] * (Fz_my / Fz0)) * g * g
            My = (
                -R0
                * Fz0
                * q[ix.LMY]
                * (base + cam)
                * (vm.pow_pos(Fz_my / Fz0, q[ix.QSY7]) * vm.pow_pos(pr / q[ix.NOMPRES], q[ix.QSY8]))
            )
        if Vx < 0.0:
            My = -My
        high = q[ix.VXLOW] / abs(Vx) - 1.0
        low = -1.0 - q[ix.VXLOW] - high
        ku = kappa_in
        if low <= ku <= high:  # phase interpolated from (kappa=-1, 0) to (high, pi/2)
            My = My * vm.sin((math.pi / 2.0) * (ku + 1.0) / (high + 1.0))
        if ku < low:
            My = -My

    # combined aligning torque [book 4.E71-4.E75, Besselink A54-A56]
    k2 = (Kxk / Kya_p) ** 2 * kappa * kappa
    alpha_r_eq = vm.atan(vm.sqrt(vm.tan(alpha_r) ** 2 + k2)) * _sign(alpha_r)
    alpha_t_eq = vm.atan(vm.sqrt(vm.tan(alpha_t) ** 2 + k2)) * _sign(alpha_t)
    s = R0 * (q[ix.SSZ1] + q[ix.SSZ2] * (Fy / Fz0) + (q[ix.SSZ3] + q[ix.SSZ4] * dfz) * g) * q[ix.LS]
    Mzr = Dr / vm.sqrt(1.0 + (Br * alpha_r_eq) ** 2) * r_smooth  # cos(atan x) = 1/sqrt(1+x²)
    bt = Bt * alpha_t_eq
    t = Dt * vm.cos(Ct * vm.atan(bt - Et * (bt - vm.atan(bt)))) * cos_alpha_prime
    t = t * q[ix.LFZO] * r_smooth
    svyk_g0 = _svyk(q, Fz, kappa, alpha, g, muy_g0, dfz, r_smooth)
    Mz = -t * (Fy - svyk_g0) + Mzr + s * Fx if is52 else -t * (Gyk * Fy0_g0) + Mzr + s * Fx

    if limits:
        muy = abs(muy)
    return (Fx, Fy, Mx, My, Mz, Kya, Kxk, mux, muy, t, Mzr, Fz, kappa, alpha, gamma, pr,
            flags)  # fmt: skip


#: Points per tire from which :func:`mf_batch` evaluates each tire's points as one loop with
#: that tire's coefficients held in registers; fewer, and blocks of points get their
#: coefficient columns copied next to each other (a loop of gathers does not vectorise).
UNIFORM_RUN = 16
#: Most points of one tire in one loop (a tire with more is split, so that threads share it).
RUN_PART = 1024
#: Points per block of the copying path (per thread; 164 × 64 coefficients = 84 kB).
BLOCK = 64


@njit(**vm.LOOP)
def _points_of_one_tire(pt, c, j0, j1, Fz, kappa, alpha, gamma, Vx, P, is52, limits, o0, o1, o2,
                        o3, o4, o5, o6, o7, o8, o9, o10, o11, o12, o13, o14, o15,
                        flags):  # fmt: skip
    """Points ``j0 .. j1 - 1``, all of tire ``c`` (column of ``pt``): one vectorised loop.

    ``o0 .. o15``: the output rows (:data:`OUTPUT_COLUMNS`), separate arrays — rows of one 2-D
    array written in the same loop keep LLVM from vectorising it.
    """
    for j in range(j0, j1):
        r = mf_eval(pt, c, Fz[j], kappa[j], alpha[j], gamma[j], Vx[j], P[j], is52, limits, True)
        o0[j], o1[j], o2[j], o3[j], o4[j], o5[j], o6[j], o7[j] = r[:8]
        o8[j], o9[j], o10[j], o11[j], o12[j], o13[j], o14[j], o15[j] = r[8:16]
        flags[j] = r[16]


@njit(**vm.LOOP)
def _points_of_columns(cols, j0, j1, Fz, kappa, alpha, gamma, Vx, P, is52, limits, o0, o1, o2,
                       o3, o4, o5, o6, o7, o8, o9, o10, o11, o12, o13, o14, o15,
                       flags):  # fmt: skip
    """Points ``j0 .. j1 - 1``; point ``j`` uses column ``j - j0`` of ``cols``: one vectorised
    loop (outputs as in :func:`_points_of_one_tire`)."""
    for j in range(j0, j1):
        r = mf_eval(cols, j - j0, Fz[j], kappa[j], alpha[j], gamma[j], Vx[j], P[j], is52, limits,
                    True)  # fmt: skip
        o0[j], o1[j], o2[j], o3[j], o4[j], o5[j], o6[j], o7[j] = r[:8]
        o8[j], o9[j], o10[j], o11[j], o12[j], o13[j], o14[j], o15[j] = r[8:16]
        flags[j] = r[16]


@njit(cache=True, parallel=True, fastmath=vm.FASTMATH, error_model="numpy")
def mf_batch(pm, per_tire, Fz, kappa, alpha, gamma, Vx, P, is52, limits, out, flags):
    """Evaluate ``n`` points; point ``j`` uses parameter row ``pm[j // per_tire]``.

    ``pm``: (B, n_params); the inputs are flat float64 arrays of length ``n = B per_tire``
    (each tire's points one after the other); ``out`` is (N_OUT, n), one row per output;
    ``flags`` is int64 (n,). Work is spread over numba's threads (``NUMBA_NUM_THREADS``; set
    it to 1 in worker processes that already use every core), and each thread's loop is
    vectorised: per tire (in parts of at most :data:`RUN_PART` points) when it has at least
    :data:`UNIFORM_RUN` points, else per block of :data:`BLOCK` points with their coefficient
    columns copied side by side.
    """
    pt = np.ascontiguousarray(pm.T)
    n = Fz.shape[0]
    if per_tire >= UNIFORM_RUN:
        parts = (per_tire + RUN_PART - 1) // RUN_PART  # so that one tire's points fill threads
        for item in prange(n // per_tire * parts):
            c = item // parts
            j0 = c * per_tire + (item % parts) * RUN_PART
            j1 = min(j0 + RUN_PART, (c + 1) * per_tire)
            _points_of_one_tire(pt, c, j0, j1, Fz, kappa, alpha, gamma,
                                Vx, P, is52, limits, out[0], out[1], out[2], out[3], out[4],
                                out[5], out[6], out[7], out[8], out[9], out[10], out[11],
                                out[12], out[13], out[14], out[15], flags)  # fmt: skip
        return
    n_par = pt.shape[0]
    for blk in prange((n + BLOCK - 1) // BLOCK):
        j0 = blk * BLOCK
        j1 = min(n, j0 + BLOCK)
        cols = np.empty((n_par, j1 - j0))
        for j in range(j0, j1):
            c = j // per_tire
            for k in range(n_par):
                cols[k, j - j0] = pt[k, c]
        _points_of_columns(cols, j0, j1, Fz, kappa, alpha, gamma, Vx, P, is52, limits, out[0],
                           out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8],
                           out[9], out[10], out[11], out[12], out[13], out[14], out[15],
                           flags)  # fmt: skip
