"""Secondary outputs of the Magic Formula model (MFeval 4.0 ``doExtras``).

Effective rolling radius and spin estimate, vertical deflection and loaded
radius (MF 6.1 closed form; MF 6.2 vertical model solved for the loaded
radius), contact patch size, structural stiffnesses and relaxation lengths,
and the "instantaneous" cornering stiffness dFy/dalpha.

References: Besselink et al. (2010) eqs. 1, 4, 5, 7, 9, 10, 17-19; Pacejka
(2012) eq. A3.3; MF-Tyre/MF-Swift 6.2 equation manual (vertical force with
camber and lateral-force terms); MF-Tyre 5.2 manual (PTX/PTY relaxation, Q_A1/Q_A2
contact length). ISO-W axes, SI units.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from types import SimpleNamespace as _Params

    from sim.tire.magic_formula import MFOutputs, ModelInputs

#: Convergence tolerance of the rolling-radius fixed-point iteration [m] (MFeval: 1e-9).
RE_TOL = 1e-9
#: Bisection steps for the MF 6.2 loaded radius (bracket of R0 -> below 1e-15 m).
RL_BISECTION_STEPS = 56


def rolling_radius(P: _Params, uFz, kappa, Vx, dpi, omega=None):
    """Effective rolling radius ``Re`` [m] (Besselink 2010 eqs. 1, 5, 7).

    ``Re = R_omega - (Fz0/Cz) (DREFF atan(BREFF Fz/Fz0) + FREFF Fz/Fz0)`` with the
    centrifugal growth ``R_omega = R0 (Q_RE0 + Q_V1 (omega R0 / V0)^2)``. If
    ``omega`` is not given it is estimated by the fixed point
    ``omega = (1 + kappa) Vx / Re`` (book eq. 2.5), iterated until every point
    changes by less than ``RE_TOL``. Returns ``(Re, R_omega, omega)``.
    """
    R0, V0, Fz0 = P.UNLOADED_RADIUS, P.LONGVL, P.FNOMIN
    Cz = P.VERTICAL_STIFFNESS * (1 + P.PFZ1 * dpi)
    deflection = (Fz0 / Cz) * (P.DREFF * np.arctan(P.BREFF * (uFz / Fz0)) + P.FREFF * (uFz / Fz0))

    def r_omega(w):
        return R0 * (P.Q_RE0 + P.Q_V1 * ((w * R0) / V0) ** 2)

    if omega is not None:
        w = np.asarray(omega, dtype=float) + np.finfo(float).eps
        Rw = r_omega(w)
        return Rw - deflection, Rw, np.broadcast_to(w, np.shape(Rw))
    Re = np.broadcast_to(R0 * 0.965, np.broadcast_shapes(np.shape(uFz), np.shape(R0)))
    Re_old = np.broadcast_to(R0, Re.shape)
    w = Rw = None
    for _ in range(100):
        if not np.any(np.abs(Re_old - Re) > RE_TOL):
            break
        Re_old = Re
        w = (kappa * Vx + Vx) / Re
        Rw = r_omega(w)
        Re = Rw - deflection
    return Re, Rw, w


def _fz62(P: _Params, gamma, omega, Romega, dpi, Rl, Fx, Fy):
    """MF 6.2 vertical force for a loaded radius ``Rl`` (6.2 equation manual).

    Returns ``(Fz, rho_z)``.
    """
    R0, V0, Fz0 = P.UNLOADED_RADIUS, P.LONGVL, P.FNOMIN
    Q_FZ1 = np.sqrt((P.VERTICAL_STIFFNESS * R0 / Fz0) ** 2 - 4 * P.Q_FZ2)
    ratio = Rl / Romega
    Sfyg = (P.Q_FYS1 + P.Q_FYS2 * ratio + P.Q_FYS3 * ratio**2) * gamma
    rho_zfr = np.maximum(Romega - Rl, 0.0)
    rtw = (1.075 - 0.5 * P.ASPECT_RATIO) * P.WIDTH
    with np.errstate(divide="ignore", invalid="ignore"):
        num = ((P.Q_CAM1 * Rl + P.Q_CAM2 * Rl**2) * gamma) ** 2
        den = ((P.Q_CAM1 * Romega + P.Q_CAM2 * Romega**2) * gamma) ** 2
        rho_zg = num * (rtw / 8) * np.abs(np.tan(gamma)) / den - P.Q_CAM3 * rho_zfr * np.abs(gamma)
    rho_zg = np.where(np.isnan(rho_zg), 0.0, rho_zg)
    rho_z = np.maximum(rho_zfr + rho_zg, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        fy_term = ((rho_z / R0) ** P.Q_FCY2 * (P.Q_FCY * (Fy - Sfyg) / Fz0)) ** 2
    fcorr = 1 + P.Q_V2 * (R0 / V0) * np.abs(omega) - (P.Q_FCX * Fx / Fz0) ** 2 - fy_term
    fcorr = fcorr * (1 + P.PFZ1 * dpi)
    Fz = fcorr * (Q_FZ1 * (rho_z / R0) + P.Q_FZ2 * (rho_z / R0) ** 2) * Fz0
    return Fz, rho_z


def deflection_61(P: _Params, Fz_floor, Fx, Fy, dpi, omega, Romega):
    """MF 6.1 deflection, loaded radius and vertical stiffness (book eq. A3.3 solved for rho).

    ``Fz = (1 + Q_V2 (R0/V0)|omega| - (Q_FCX Fx/Fz0)^2 - (Q_FCY Fy/Fz0)^2)(1 + PFZ1 dpi)
    (Q_FZ1 rho/R0 + Q_FZ2 (rho/R0)^2) Fz0``, a quadratic in ``rho/R0``.
    Returns ``(rho, Rl, Cz)``, ``Cz = Fz/rho``.
    """
    R0, V0, Fz0 = P.UNLOADED_RADIUS, P.LONGVL, P.FNOMIN
    Q_FZ1 = np.sqrt((P.VERTICAL_STIFFNESS * R0 / Fz0) ** 2 - 4 * P.Q_FZ2)
    ext = (1 + P.Q_V2 * (R0 / V0) * np.abs(omega) - (P.Q_FCX * Fx / Fz0) ** 2
           - (P.Q_FCY * Fy / Fz0) ** 2) * (1 + P.PFZ1 * dpi) * Fz0  # fmt: skip
    c = -Fz_floor / ext
    # root of Q_FZ2 x^2 + Q_FZ1 x + c = 0 in the cancellation-free form (valid for Q_FZ2 = 0)
    x = -2 * c / (Q_FZ1 + np.sqrt(Q_FZ1**2 - 4 * P.Q_FZ2 * c))
    rho = np.maximum(x * R0, 0.0)
    Rl = np.maximum(Romega - rho, 0.0)
    rho = np.where(Fz_floor == 0, 1e-6, rho)
    return rho, Rl, Fz_floor / rho


def deflection_62(P: _Params, Fz, gamma, Fx, Fy, dpi, omega, Romega):
    """MF 6.2 loaded radius: root of ``Fz62(Rl) = Fz`` by vectorised bisection.

    MFeval 4.0 minimises ``(Fz62(Rl) - Fz)^2`` with ``fminsearch`` (TolX 1e-6);
    the exact root is used here. ``Fz62`` decreases with ``Rl`` on
    ``[Romega - R0, Romega]``, the bracket searched. Returns ``(rho, Rl, Cz)``.
    """
    R0 = P.UNLOADED_RADIUS
    lo = np.broadcast_to(Romega - R0, np.shape(Fz)).copy()
    hi = np.broadcast_to(Romega, np.shape(Fz)).copy()
    for _ in range(RL_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        f, _rho = _fz62(P, gamma, omega, Romega, dpi, mid, Fx, Fy)
        above = f > Fz  # too much force: the radius must grow
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    Rl = 0.5 * (lo + hi)
    _f, rho = _fz62(P, gamma, omega, Romega, dpi, Rl, Fx, Fy)
    rho = np.where(Fz == 0, 1e-6, rho)
    return rho, Rl, Fz / rho


def contact_patch(P: _Params, uFz, dpi, version: str):
    """Contact patch half length ``a`` and half width ``b`` [m].

    MF 6.x: Besselink 2010 eqs. 9-10; MF 5.2: ``a = R0 (Q_A2 Fz/Fz0 + Q_A1 sqrt(Fz/Fz0))``,
    ``b = w/2``, with MFeval's empirical Q_A1/Q_A2 when both are zero. The load is
    capped where the approximate loaded radius reaches the rim + BOTTOM_OFFST.
    """
    R0, w, Cz0, Fz0 = P.UNLOADED_RADIUS, P.WIDTH, P.VERTICAL_STIFFNESS, P.FNOMIN
    NCz = Cz0 * (1 + P.PFZ1 * dpi)
    limit = P.RIM_RADIUS + P.BOTTOM_OFFST
    bottoming = (R0 - uFz / NCz) - limit < 0
    Fz = np.where(bottoming, (R0 - limit) * NCz, uFz)
    if version == "5.2":
        QA1, QA2 = P.Q_A1, P.Q_A2
        y = np.log10(R0 * (Cz0 / Fz0))
        emp_a1 = -0.0388 * y**3 + 0.2509 * y**2 - 0.6283 * y + 0.6279
        unset = (QA1 == 0) & (QA2 == 0)
        QA1 = np.where(unset, emp_a1, QA1)
        QA2 = np.where(unset, 1.693 * emp_a1**2, QA2)
        a = R0 * (QA2 * (Fz / Fz0) + QA1 * np.sqrt(Fz / Fz0))
        b = np.broadcast_to(w / 2, np.shape(a))
    else:
        q = Fz / (NCz * R0)
        a = R0 * (P.Q_RA2 * q + P.Q_RA1 * np.sqrt(q))
        b = w * (P.Q_RB2 * q + P.Q_RB1 * np.cbrt(q))
    return a, b


def relaxation(P: _Params, Fz, gamma, dfz, dpi, Kxk, Kya, version: str):
    """Structural stiffnesses ``Cx``, ``Cy`` [N/m] and relaxation lengths [m].

    MF 6.x: ``Cx = c_x0 (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi)`` (likewise Cy),
    ``sigma_x = |Kxk/Cx|``, ``sigma_y = |Kya/Cy|`` (Besselink 2010 eqs. 17-19).
    MF 5.2: ``sigma_x = (PTX1 + PTX2 dfz) exp(-PTX3 dfz) LSGKP R0 Fz/Fz0`` and
    ``sigma_y = PTY1 sin(2 atan(Fz/(PTY2 Fz0'))) (1 - PKY3|gamma|) R0 LFZO LSGAL``.
    """
    Cx = P.LONGITUDINAL_STIFFNESS * (1 + P.PCFX1 * dfz + P.PCFX2 * dfz**2) * (1 + P.PCFX3 * dpi)
    Cy = P.LATERAL_STIFFNESS * (1 + P.PCFY1 * dfz + P.PCFY2 * dfz**2) * (1 + P.PCFY3 * dpi)
    if version == "5.2":
        R0, Fz0 = P.UNLOADED_RADIUS, P.FNOMIN
        sx = (P.PTX1 + P.PTX2 * dfz) * np.exp(-P.PTX3 * dfz) * P.LSGKP * R0 * Fz / Fz0
        sy = P.PTY1 * np.sin(2 * np.arctan(Fz / (P.PTY2 * P.LFZO * Fz0)))
        sy = sy * (1 - P.PKY3 * np.abs(gamma)) * R0 * P.LFZO * P.LSGAL
    else:
        sx = np.abs(Kxk / Cx)
        sy = np.abs(Kya / Cy)
    return Cx, Cy, sx, sy


def instantaneous_kya(Fy: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """dFy/dalpha [N/rad] along the last axis (forward difference, last value repeated)."""
    Fy, alpha = np.broadcast_arrays(Fy, alpha)
    if Fy.ndim == 0 or Fy.shape[-1] < 2:
        return np.zeros(Fy.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.diff(Fy, axis=-1) / np.diff(alpha, axis=-1)
    return np.concatenate([d, d[..., -1:]], axis=-1)


def compute_extras(P: _Params, version: str, x: ModelInputs, out: MFOutputs, omega, shape):
    """Fill the optional fields of ``out`` (see :class:`~sim.tire.magic_formula.MFOutputs`).

    ``P`` is the parameter view of the batch with ``len(shape)`` axes; ``x`` the
    inputs as the force model used them.
    """
    fz0p = P.LFZO * P.FNOMIN
    dfz = (x.Fz - fz0p) / fz0p
    dpi = (x.P - P.NOMPRES) / P.NOMPRES
    Re, Romega, w = rolling_radius(P, x.uFz, x.ukappa, x.Vx, dpi, omega)
    if version == "6.1":
        rho, Rl, Cz = deflection_61(P, x.Fz_floor, out.Fx, out.Fy, dpi, w, Romega)
    else:
        rho, Rl, Cz = deflection_62(P, x.Fz, x.gamma, out.Fx, out.Fy, dpi, w, Romega)
    a, b = contact_patch(P, x.uFz, dpi, version)
    Cx, Cy, sx, sy = relaxation(P, x.Fz, x.gamma, dfz, dpi, out.Kxk, out.Kya, version)

    def full(v):
        return np.broadcast_to(v, shape)

    out.Re, out.omega, out.rho, out.Rl = full(Re), full(w), full(rho), full(Rl)
    out.a, out.b, out.Cx, out.Cy, out.Cz = full(a), full(b), full(Cx), full(Cy), full(Cz)
    out.sigmax, out.sigmay = full(sx), full(sy)
    out.iKya = instantaneous_kya(out.Fy, x.alpha)
