"""Compiled point kernel of the Magic Formula 5.2 / 6.1 / 6.2 model.

:func:`mf_point` evaluates one operating point of one tire; :func:`mf_batch`
loops over a flat array of points (any mix of tires) in compiled code. The
vehicle model's compiled time loop calls :func:`mf_point` directly, so the
equations exist once. :func:`sim.tire.magic_formula.evaluate` is the array
front end.

Equations (MFeval 4.0 choices, useMode 111): Pacejka 2012 eqs. 4.E1-4.E78 with
Besselink et al. 2010 A54-A60 and the draft eq. 49 for Mx; MF 5.2 variants for
``is52`` (FITTYP 5/6/21). ISO-W axes, SI units. Each function names the
equations it implements.
"""

from __future__ import annotations

import math

from numba import njit, prange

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


@njit(cache=True, inline="always")
def _sign(x: float) -> float:
    """MATLAB sign: -1, 0, +1."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, inline="always")
def _sign1(x: float) -> float:
    """sign with sign(0) = +1 (MFeval's singularity convention)."""
    return -1.0 if x < 0.0 else 1.0


@njit(cache=True, inline="always")
def _saturate(x: float, lo: float, hi: float, flag_lo: int, flag_hi: int) -> tuple[float, int]:
    """Clamp ``x`` to ``[lo, hi]`` (lower bound first, as MFeval); return the flag that acted."""
    if x < lo:
        return lo, flag_lo
    if x > hi:
        return hi, flag_hi
    return x, 0


@njit(cache=True, inline="always")
def _curve(B: float, C: float, D: float, E: float, x: float) -> float:
    """Magic Formula D sin(C atan(Bx - E(Bx - atan Bx))) [book eq. 4.49]."""
    bx = B * x
    return D * math.sin(C * math.atan(bx - E * (bx - math.atan(bx))))


@njit(cache=True, inline="always")
def _weight(B: float, C: float, E: float, x: float) -> float:
    """Combined-slip weighting cos(C atan(Bx - E(Bx - atan Bx))) [book 4.E52, 4.E60]."""
    bx = B * x
    return math.cos(C * math.atan(bx - E * (bx - math.atan(bx))))


@njit(cache=True)
def _fy0(p, Fz, alpha, gamma, dfz, dpi, fz0p, r_smooth, is52):
    """Pure lateral force [book 4.E19-4.E30; MF 5.2 SHy with PHY3].

    Returns (Fy0, muy, Kya, SHy, SVy, By, Cy, Ey_clamped).
    """
    Kya = (
        p[ix.PKY1] * fz0p * (1.0 + p[ix.PPY1] * dpi) * (1.0 - p[ix.PKY3] * abs(gamma))
        * math.sin(p[ix.PKY4] * math.atan((Fz / fz0p) / (
            (p[ix.PKY2] + p[ix.PKY5] * gamma * gamma) * (1.0 + p[ix.PPY2] * dpi))))
        * p[ix.LKY]
    )  # fmt: skip
    SVyg = Fz * (p[ix.PVY3] + p[ix.PVY4] * dfz) * gamma * p[ix.LKYC] * p[ix.LMUY]
    if is52:
        SHy = (p[ix.PHY1] + p[ix.PHY2] * dfz) * p[ix.LHY] + p[ix.PHY3] * gamma * p[ix.LKYC]
    else:
        Kyg0 = Fz * (p[ix.PKY6] + p[ix.PKY7] * dfz) * (1.0 + p[ix.PPY5] * dpi) * p[ix.LKYC]
        SHy = (p[ix.PHY1] + p[ix.PHY2] * dfz) * p[ix.LHY] + (Kyg0 * gamma - SVyg) / (
            Kya + EPS * _sign1(Kya)
        )
    SVy = (Fz * (p[ix.PVY1] + p[ix.PVY2] * dfz) * p[ix.LVY] * p[ix.LMUY] + SVyg) * r_smooth
    SHy = SHy * r_smooth
    ay = alpha + SHy
    Cy = p[ix.PCY1] * p[ix.LCY]
    muy = (
        (p[ix.PDY1] + p[ix.PDY2] * dfz) * (1.0 + p[ix.PPY3] * dpi + p[ix.PPY4] * dpi * dpi)
        * (1.0 - p[ix.PDY3] * gamma * gamma) * p[ix.LMUY]
    )  # fmt: skip
    Dy = muy * Fz
    Ey = (
        (p[ix.PEY1] + p[ix.PEY2] * dfz)
        * (1.0 + p[ix.PEY5] * gamma * gamma - (p[ix.PEY3] + p[ix.PEY4] * gamma) * _sign1(ay))
        * p[ix.LEY]
    )
    clamped = Ey > 1.0
    if clamped:
        Ey = 1.0
    By = Kya / (Cy * Dy + EPS * _sign1(Dy))
    Fy0 = _curve(By, Cy, Dy, Ey, ay) + SVy
    if Fz == 0.0:
        muy = 0.0
    return Fy0, muy, Kya, SHy, SVy, By, Cy, clamped


@njit(cache=True)
def _svyk(p, Fz, kappa, alpha, gamma, muy, dfz, r_smooth):
    """kappa-induced side force S_Vyk [book 4.E66-4.E67], low-speed reduced."""
    DVyk = muy * Fz * (p[ix.RVY1] + p[ix.RVY2] * dfz + p[ix.RVY3] * gamma)
    DVyk = DVyk / math.sqrt(1.0 + (p[ix.RVY4] * alpha) ** 2)  # cos(atan(RVY4 alpha))
    return DVyk * math.sin(p[ix.RVY5] * math.atan(p[ix.RVY6] * kappa)) * p[ix.LVYKA] * r_smooth


@njit(cache=True)
def mf_point(p, Fz_in, kappa_in, alpha_in, gamma_in, Vx, P_in, is52, limits, out):
    """Evaluate one point of one tire; write :data:`OUTPUT_COLUMNS` into ``out``.

    Parameters
    ----------
    p : float64[:]
        Coefficients in :data:`sim.tire.mf_index.NAMES` order.
    Fz_in, kappa_in, alpha_in, gamma_in, Vx, P_in : float
        Load [N], slip ratio [-], slip angle [rad], inclination [rad], speed
        [m/s], pressure [Pa].
    is52 : bool
        MF 5.2 equation branch (FITTYP 5/6/21).
    limits : bool
        Apply the .tir input ranges and the low-speed model.
    out : float64[:]
        Output row of length :data:`N_OUT`.

    Returns
    -------
    int
        Bit flags of the limits that acted (``F_*`` constants).
    """
    flags = 0
    Fz = Fz_in
    if Fz < 0.0:
        Fz = 0.0
        flags |= F_FZ_NEGATIVE
    uFz = Fz
    kappa, alpha, gamma, pr = kappa_in, alpha_in, gamma_in, P_in
    r_smooth = 1.0
    Fz_floor = Fz
    if limits:
        VXLOW = p[ix.VXLOW]
        absV = abs(Vx)
        if absV <= VXLOW:
            flags |= F_VXLOW
            r_smooth = 1.0 - 0.5 * (1.0 + math.cos(math.pi * Vx / VXLOW))
            kappa = kappa * (absV / VXLOW)
        speed_sum = absV + abs(math.tan(alpha) * Vx)
        if speed_sum < VXLOW:
            alpha = alpha * speed_sum / VXLOW
        alpha, f = _saturate(alpha, p[ix.ALPMIN], p[ix.ALPMAX], F_ALPMIN, F_ALPMAX)
        flags |= f
        gamma, f = _saturate(gamma, p[ix.CAMMIN], p[ix.CAMMAX], F_CAMMIN, F_CAMMAX)
        flags |= f
        if Fz > p[ix.FZMAX]:
            Fz = p[ix.FZMAX]
            flags |= F_FZMAX
        Fz_floor = Fz
        if Fz < p[ix.FZMIN]:
            Fz_floor = p[ix.FZMIN]
            if Fz > 0.0:
                flags |= F_FZMIN
        pr, f = _saturate(pr, p[ix.PRESMIN], p[ix.PRESMAX], F_PRESMIN, F_PRESMAX)
        flags |= f
        kappa, f = _saturate(kappa, p[ix.KPUMIN], p[ix.KPUMAX], F_KPUMIN, F_KPUMAX)
        flags |= f
    Fz_m = 0.0 if Fz <= 0.0 else Fz_floor  # load of the aligning-torque terms

    # basic quantities [book 4.E1, 4.E2, 4.E6]
    Fz0 = p[ix.FNOMIN]
    R0 = p[ix.UNLOADED_RADIUS]
    fz0p = p[ix.LFZO] * Fz0
    dfz = (Fz - fz0p) / fz0p
    dpi = (pr - p[ix.NOMPRES]) / p[ix.NOMPRES]
    Vsy = math.tan(alpha) * abs(Vx)
    cos_alpha_prime = Vx / (math.sqrt(Vx * Vx + Vsy * Vsy) + EPS)
    g = gamma

    # pure longitudinal force [book 4.E9-4.E18]
    Cx = p[ix.PCX1] * p[ix.LCX]
    mux = (
        (p[ix.PDX1] + p[ix.PDX2] * dfz) * (1.0 + p[ix.PPX3] * dpi + p[ix.PPX4] * dpi * dpi)
        * (1.0 - p[ix.PDX3] * g * g) * p[ix.LMUX]
    )  # fmt: skip
    if Fz == 0.0:
        mux = 0.0
    Dx = mux * Fz
    Kxk = (
        Fz * (p[ix.PKX1] + p[ix.PKX2] * dfz) * math.exp(p[ix.PKX3] * dfz)
        * (1.0 + p[ix.PPX1] * dpi + p[ix.PPX2] * dpi * dpi) * p[ix.LKX]
    )  # fmt: skip
    Bx = Kxk / (Cx * Dx + EPS * _sign1(Dx))
    SHx = (p[ix.PHX1] + p[ix.PHX2] * dfz) * p[ix.LHX] * r_smooth
    SVx = Fz * (p[ix.PVX1] + p[ix.PVX2] * dfz) * p[ix.LVX] * p[ix.LMUX] * r_smooth
    kx = kappa + SHx
    Ex = (
        (p[ix.PEX1] + p[ix.PEX2] * dfz + p[ix.PEX3] * dfz * dfz)
        * (1.0 - p[ix.PEX4] * _sign(kx))
        * p[ix.LEX]
    )
    if Ex > 1.0:
        Ex = 1.0
        flags |= F_EX
    Fx0 = _curve(Bx, Cx, Dx, Ex, kx) + SVx
    if Vx < 0.0:
        Fx0 = -Fx0

    # pure lateral force, with camber and at gamma = 0 (for Mz)
    Fy0, muy, Kya, SHy, SVy, By, Cy, ey_clamped = _fy0(
        p, Fz, alpha, g, dfz, dpi, fz0p, r_smooth, is52
    )
    if ey_clamped:
        flags |= F_EY
    if g == 0.0:  # every camber term vanishes: the gamma = 0 curve is the same
        Fy0_g0, muy_g0 = Fy0, muy
    else:
        Fy0_g0, muy_g0, _k, _sh, _sv, _b, _c, _e = _fy0(
            p, Fz, alpha, 0.0, dfz, dpi, fz0p, r_smooth, is52
        )

    # aligning-torque coefficients [book 4.E34-4.E47, Besselink A58/A60]
    SHt = p[ix.QHZ1] + p[ix.QHZ2] * dfz + (p[ix.QHZ3] + p[ix.QHZ4] * dfz) * g
    Kya_p = Kya + EPS * _sign1(Kya)
    alpha_r = alpha + SHy + SVy / Kya_p
    alpha_t = alpha + SHt
    Dt = (
        (p[ix.QDZ1] + p[ix.QDZ2] * dfz) * (1.0 - p[ix.PPZ1] * dpi)
        * (1.0 + p[ix.QDZ3] * g + p[ix.QDZ4] * g * g) * Fz_m * (R0 / fz0p) * p[ix.LTR]
    )  # fmt: skip
    Bt = (
        (p[ix.QBZ1] + p[ix.QBZ2] * dfz + p[ix.QBZ3] * dfz * dfz)
        * (1.0 + p[ix.QBZ4] * g + p[ix.QBZ5] * abs(g)) * p[ix.LKY] / p[ix.LMUY]
    )  # fmt: skip
    Ct = p[ix.QCZ1]
    Et = (p[ix.QEZ1] + p[ix.QEZ2] * dfz + p[ix.QEZ3] * dfz * dfz) * (
        1.0 + (p[ix.QEZ4] + p[ix.QEZ5] * g) * (2.0 / math.pi) * math.atan(Bt * Ct * alpha_t)
    )
    if Et > 1.0:
        Et = 1.0
        flags |= F_ET
    Dr_cam = (p[ix.QDZ8] + p[ix.QDZ9] * dfz) * (1.0 + p[ix.PPZ2] * dpi) + (
        p[ix.QDZ10] + p[ix.QDZ11] * dfz
    ) * abs(g)
    Dr = (
        Fz_m * R0 * ((p[ix.QDZ6] + p[ix.QDZ7] * dfz) * p[ix.LRES] + Dr_cam * g * p[ix.LKZC])
        * p[ix.LMUY] * _sign(Vx) * math.cos(alpha)
    )  # fmt: skip
    Br = p[ix.QBZ9] * p[ix.LKY] / p[ix.LMUY] + p[ix.QBZ10] * By * Cy

    # combined longitudinal force [book 4.E50-4.E57]
    Exa = p[ix.REX1] + p[ix.REX2] * dfz
    if Exa > 1.0:
        Exa = 1.0
        flags |= F_EXA
    Cxa = p[ix.RCX1]
    SHxa = p[ix.RHX1]
    Bxa = (
        (p[ix.RBX1] + p[ix.RBX3] * g * g) * p[ix.LXAL] / math.sqrt(1.0 + (p[ix.RBX2] * kappa) ** 2)
    )
    Gxa = _weight(Bxa, Cxa, Exa, alpha + SHxa) / _weight(Bxa, Cxa, Exa, SHxa)
    Fx = Gxa * Fx0

    # combined lateral force [book 4.E58-4.E67]
    SHyk = p[ix.RHY1] + p[ix.RHY2] * dfz
    Eyk = p[ix.REY1] + p[ix.REY2] * dfz
    if Eyk > 1.0:
        Eyk = 1.0
        flags |= F_EYK
    Cyk = p[ix.RCY1]
    Byk = (
        (p[ix.RBY1] + p[ix.RBY4] * g * g)
        * p[ix.LYKA]
        / math.sqrt(1.0 + (p[ix.RBY2] * (alpha - p[ix.RBY3])) ** 2)
    )
    Gyk = _weight(Byk, Cyk, Eyk, kappa + SHyk) / _weight(Byk, Cyk, Eyk, SHyk)
    Fy = Gyk * Fy0 + _svyk(p, Fz, kappa, alpha, g, muy, dfz, r_smooth)

    # overturning moment [Besselink 2010 draft eq. 49], low-load reduction
    Fz_mx = Fz
    if Fz < p[ix.FZMIN]:
        Fz_mx = Fz * (Fz / p[ix.FZMIN]) ** 2
    Mx = R0 * Fz_mx * p[ix.LMX] * (
        p[ix.QSX1] * p[ix.LVMX]
        - p[ix.QSX2] * g * (1.0 + p[ix.PPMX1] * dpi)
        - p[ix.QSX12] * g * abs(g)
        + p[ix.QSX3] * Fy / Fz0
        + p[ix.QSX4]
        * math.cos(p[ix.QSX5] * math.atan((p[ix.QSX6] * Fz_mx / Fz0) ** 2))
        * math.sin(p[ix.QSX7] * g + p[ix.QSX8] * math.atan(p[ix.QSX9] * Fy / Fz0))
        + p[ix.QSX10] * math.atan(p[ix.QSX11] * Fz_mx / Fz0) * g
    ) + R0 * Fy * p[ix.LMX] * (p[ix.QSX13] + p[ix.QSX14] * abs(g))

    # rolling resistance moment [Besselink A48; MF 5.2 manual], MFeval reductions
    My = 0.0
    if Vx != 0.0:
        Fz_my = uFz
        if uFz < p[ix.FZMIN]:
            Fz_my = uFz * (uFz / p[ix.FZMIN])
        vr = Vx / p[ix.LONGVL]
        base = p[ix.QSY1] + p[ix.QSY2] * (Fx / Fz0) + p[ix.QSY3] * abs(vr) + p[ix.QSY4] * vr**4
        if is52:
            My = -R0 * Fz_my * p[ix.LMY] * base
        else:
            cam = (p[ix.QSY5] + p[ix.QSY6] * (Fz_my / Fz0)) * g * g
            My = (
                -R0
                * Fz0
                * p[ix.LMY]
                * (base + cam)
                * ((Fz_my / Fz0) ** p[ix.QSY7] * (pr / p[ix.NOMPRES]) ** p[ix.QSY8])
            )
        if Vx < 0.0:
            My = -My
        high = p[ix.VXLOW] / abs(Vx) - 1.0
        low = -1.0 - p[ix.VXLOW] - high
        ku = kappa_in
        if low <= ku <= high:  # phase interpolated from (kappa=-1, 0) to (high, pi/2)
            My = My * math.sin((math.pi / 2.0) * (ku + 1.0) / (high + 1.0))
        if ku < low:
            My = -My

    # combined aligning torque [book 4.E71-4.E75, Besselink A54-A56]
    k2 = (Kxk / Kya_p) ** 2 * kappa * kappa
    alpha_r_eq = math.atan(math.sqrt(math.tan(alpha_r) ** 2 + k2)) * _sign(alpha_r)
    alpha_t_eq = math.atan(math.sqrt(math.tan(alpha_t) ** 2 + k2)) * _sign(alpha_t)
    s = R0 * (p[ix.SSZ1] + p[ix.SSZ2] * (Fy / Fz0) + (p[ix.SSZ3] + p[ix.SSZ4] * dfz) * g) * p[ix.LS]
    Mzr = Dr * math.cos(math.atan(Br * alpha_r_eq)) * r_smooth
    bt = Bt * alpha_t_eq
    t = Dt * math.cos(Ct * math.atan(bt - Et * (bt - math.atan(bt)))) * cos_alpha_prime
    t = t * p[ix.LFZO] * r_smooth
    if is52:
        Mz = -t * (Fy - _svyk(p, Fz, kappa, alpha, g, muy_g0, dfz, r_smooth)) + Mzr + s * Fx
    else:
        Mz = -t * (Gyk * Fy0_g0) + Mzr + s * Fx

    if limits:
        muy = abs(muy)
    out[0] = Fx
    out[1] = Fy
    out[2] = Mx
    out[3] = My
    out[4] = Mz
    out[5] = Kya
    out[6] = Kxk
    out[7] = mux
    out[8] = muy
    out[9] = t
    out[10] = Mzr
    out[11] = Fz
    out[12] = kappa
    out[13] = alpha
    out[14] = gamma
    out[15] = pr
    return flags


@njit(cache=True, parallel=True)
def mf_batch(pm, tire, Fz, kappa, alpha, gamma, Vx, P, is52, limits, out, flags):
    """Evaluate ``n`` points; point ``j`` uses parameter row ``pm[tire[j]]``.

    ``pm``: (B, n_params) C-contiguous; the inputs are flat float64 arrays of
    length ``n``; ``out`` is (n, N_OUT); ``flags`` is int64 (n,). Points are
    spread over numba's threads (``NUMBA_NUM_THREADS``; set it to 1 in worker
    processes that already use every core).
    """
    for j in prange(Fz.shape[0]):
        flags[j] = mf_point(
            pm[tire[j]], Fz[j], kappa[j], alpha[j], gamma[j], Vx[j], P[j], is52, limits, out[j]
        )
