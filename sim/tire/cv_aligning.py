"""Aligning-torque block of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the aligning torque Mz(alpha) at FNOMIN (trail, residual torque,
Fx lever arm), its characteristic values (trail, Mz extrema and sign changes,
trail maximum, residual torque ...) and their inversion, the trail-shape problem
(``Ct`` from its CV, ``Bt`` from the Mz-peak condition by a bracketed root in
log Bt, ``Dt``/``Et``/``SHt`` by an inner fixed point) plus the closed forms of
QBZ9, QDZ6, SSZ1, QDZ1/QDZ2.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import SimpleNamespace

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_common import (
    EPS,
    Feasibility,
    Ref,
    col,
    fmt,
    grid_root,
    safe_div,
    scaling_ok,
    sgn1,
    two_load_linear,
    write,
)
from sim.tire.cv_pure_slip import curve, lateral, longitudinal, mu_y_max
from sim.tire.shape import bracketed_root, phi

#: Central-difference step [rad] of the aligning-torque extremum condition dMz/dalpha = 0.
MZ_DIFF_STEP = 1e-6
#: Slip-angle grid [rad] on which the aligning-torque extrema and sign changes are bracketed.
MZ_GRID = np.linspace(0.0, math.radians(45.0), 721)[1:]

_F = np.ndarray


def _cos_alpha_prime(alpha: _F, V: _F) -> _F:
    """MFeval's cos(alpha') = Vcx / (|Vc| + eps) for pure slip at speed V."""
    Vsy = np.tan(alpha) * np.abs(V)
    return V / (np.sqrt(V**2 + Vsy**2) + EPS)


# ============================================================================ model
def _mz_context(
    p: Mapping[str, _F],
    ref: Ref,
    lat0: SimpleNamespace,
    lon0: SimpleNamespace,
    F: _F | None = None,
) -> SimpleNamespace:
    """Coefficients of Mz(alpha) at load ``F`` (default FNOMIN), kappa = gamma = 0 (eqs.
    4.E31-4.E49, A54-A60); ``lat0``, ``lon0`` are the pure-slip curves at that load.

    At kappa = 0 the combined model reduces to ``Mz = -t Fy0 + Mzr + s Gxa(alpha) Fx0(0)``
    (Gyk = 1, SVyk = 0, alpha_eq = alpha), for MF 5.2 and 6.x alike.
    """
    F = ref.F0 if F is None else F
    dfz = ref.dfz(F)
    Kya_p = lat0.K + EPS * sgn1(lat0.K)
    return SimpleNamespace(
        **_trail_coefficients(p, ref, F, dfz),
        lat=lat0,
        sigma=sgn1(lat0.K),
        Fx00=curve(lon0, np.zeros(np.shape(lon0.K))),
        Bxa=p["RBX1"] * p["LXAL"],
        Cxa=p["RCX1"],
        Exa=np.minimum(p["REX1"] + p["REX2"] * dfz, 1.0),
        SHxa=p["RHX1"],
        Ct=p["QCZ1"],
        LFZO=p["LFZO"],
        Dr0=F * ref.R0 * (p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"] * p["LMUY"] * np.sign(ref.V),
        Br=p["QBZ9"] * p["LKY"] / p["LMUY"] + p["QBZ10"] * lat0.B * lat0.C,
        SHf=lat0.SH + lat0.SV / Kya_p,
        R0=ref.R0,
        SSZ1=p["SSZ1"],
        SSZ2=p["SSZ2"],
        LS=p["LS"],
        FNOMIN=ref.F0,
        V=ref.V,
    )


def _trail_coefficients(p: Mapping[str, _F], ref: Ref, F: _F, dfz: _F) -> dict[str, _F]:
    """Load-dependent pneumatic-trail coefficients ``Dt, Bt, Pt, Qt, SHt`` at load ``F``.

    The trail curvature is ``Et = Pt + Qt (2/pi) atan(Bt Ct alpha_t)``.
    """
    Pt = p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2
    return {
        "Dt": (p["QDZ1"] + p["QDZ2"] * dfz) * F * (ref.R0 / ref.fz0p) * p["LTR"],
        "Bt": (p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2) * p["LKY"] / p["LMUY"],
        "Pt": Pt,
        "Qt": Pt * p["QEZ4"],
        "SHt": p["QHZ1"] + p["QHZ2"] * dfz,
    }


def _gxa(m: SimpleNamespace, alpha: _F) -> _F:
    """Gxa(alpha) at the context's Bxa (kappa given by the context), eqs. 4.E53-4.E57."""
    B, C, E, SH = (col(v) for v in (m.Bxa, m.Cxa, m.Exa, m.SHxa))
    g0 = np.cos(C * np.arctan(phi(B * SH, E)))
    return np.cos(C * np.arctan(phi(B * (alpha + SH), E))) / g0


def _mz_parts(m: SimpleNamespace, alpha: _F) -> tuple[_F, _F, _F]:
    """``(Mz, t, Fy0)`` at slip angles ``alpha`` of shape (B, N)."""
    Fy = curve(m.lat, alpha)
    t = _trail(m, alpha)
    Mzr, s = _residual_and_lever(m, alpha, Fy)
    Fx = _gxa(m, alpha) * col(m.Fx00)
    return -t * Fy + Mzr + s * Fx, t, Fy


def _residual_and_lever(m: SimpleNamespace, alpha: _F, Fy: _F) -> tuple[_F, _F]:
    """Residual torque Mzr and Fx lever arm s at ``alpha`` (B, N), Fy0 = ``Fy`` there."""
    Mzr = col(m.Dr0) * np.cos(alpha) * np.cos(np.arctan(col(m.Br) * (alpha + col(m.SHf))))
    s = col(m.R0) * (col(m.SSZ1) + col(m.SSZ2) * Fy / col(m.FNOMIN)) * col(m.LS)
    return Mzr, s


def _trail(m: SimpleNamespace, alpha: _F) -> _F:
    """Pneumatic trail t(alpha) [m] (eq. 4.E33 with alpha_t,eq = alpha_t, times LFZO)."""
    Bt, Ct, SHt = col(m.Bt), col(m.Ct), col(m.SHt)
    at = alpha + SHt
    Et = np.minimum(col(m.Pt) + col(m.Qt) * (2 / np.pi) * np.arctan(Bt * Ct * at), 1.0)
    T = np.cos(Ct * np.arctan(phi(Bt * at, Et)))
    return col(m.Dt) * T * _cos_alpha_prime(alpha, col(m.V)) * col(m.LFZO)


def _mz_other(m: SimpleNamespace, alpha: _F) -> _F:
    """Mzr + s Fx (the part of Mz that does not depend on the trail)."""
    Mzr, s = _residual_and_lever(m, alpha, curve(m.lat, alpha))
    return Mzr + s * _gxa(m, alpha) * col(m.Fx00)


def _branch(m: SimpleNamespace, a: _F, side: int) -> _F:
    """Sign-free aligning torque on one branch: ``-side sigma Mz(side a)`` for ``a > 0``."""
    return -side * col(m.sigma) * _mz_parts(m, side * a)[0]


def _mz_extrema(m: SimpleNamespace, side: int) -> tuple[_F, _F, _F]:
    """Slip of the Mz extremum, its sign-free value and the next sign change on one branch.

    Bracketed on :data:`MZ_GRID`, refined to round-off: the extremum as the root
    of the central difference (step :data:`MZ_DIFF_STEP`), the sign change as
    the root of Mz. NaN where the branch has no interior extremum or no sign
    change beyond it.
    """
    b = np.shape(m.Bt)[0]
    grid = np.broadcast_to(MZ_GRID, (b, MZ_GRID.size))
    g = _branch(m, grid, side)
    n = MZ_GRID.size
    i = np.argmax(np.where(np.isfinite(g), g, -np.inf), axis=1)
    gi = g[np.arange(b), i]
    valid = (i > 0) & (i < n - 1) & (gi > 0)
    i = np.clip(i, 1, n - 2)
    a_pk, ok1 = bracketed_root(
        lambda a: _central_diff(lambda aa: _branch(m, aa, side), a), MZ_GRID[i - 1], MZ_GRID[i + 1]
    )
    after = (g <= 0) & (np.arange(n)[None, :] > i[:, None])
    has_zero = after.any(axis=1)
    j = np.clip(np.argmax(after, axis=1), 1, n - 1)
    a_z, ok2 = bracketed_root(
        lambda a: _branch(m, a[:, None], side)[:, 0], MZ_GRID[j - 1], MZ_GRID[j]
    )
    g_pk = _branch(m, np.where(np.isfinite(a_pk), a_pk, 0.0)[:, None], side)[:, 0]
    ok = valid & ok1
    return (
        np.where(ok, a_pk, np.nan),
        np.where(ok, g_pk, np.nan),
        np.where(ok & ok2 & has_zero, a_z, np.nan),
    )


def _trail_at_zero(m: SimpleNamespace) -> _F:
    return _trail(m, np.zeros((np.shape(m.Bt)[0], 1)))[:, 0]


def _central_diff(f: Callable[[_F], _F], a: _F) -> _F:
    """Central difference of ``f`` (maps (B, 2) to (B, 2)) at ``a`` (B,), step MZ_DIFF_STEP."""
    h = MZ_DIFF_STEP
    v = f(np.stack([a + h, a - h], axis=1))
    return (v[:, 0] - v[:, 1]) / (2 * h)


def _trail_slope(m: SimpleNamespace, a: _F) -> _F:
    """dt/dalpha at ``a`` (B,) by :func:`_central_diff`."""
    return _central_diff(lambda aa: _trail(m, aa), a)


#: Slip-angle window [rad] in which the trail maximum is searched (+-10 deg).
_TRAIL_MAX_WINDOW = math.radians(10.0)


def _trail_max(m: SimpleNamespace) -> _F:
    """Slip angle of the maximum of t(alpha) near alpha = 0 (root of dt/dalpha)."""
    b = np.shape(m.Bt)[0]
    grid = np.linspace(-_TRAIL_MAX_WINDOW, _TRAIL_MAX_WINDOW, 161)
    tg = _trail(m, np.broadcast_to(grid, (b, grid.size)))
    i = np.clip(np.argmax(np.where(np.isfinite(tg), tg, -np.inf), axis=1), 1, grid.size - 2)
    a, ok = bracketed_root(lambda x: _trail_slope(m, x), grid[i - 1], grid[i + 1])
    return np.where(ok, a, np.nan)


# ============================================================================ forward: MF -> CV
def fw_aligning(p: Mapping[str, _F], ref: Ref, out: dict[str, _F]) -> None:
    lat0, lon0 = lateral(p, ref, ref.F0), longitudinal(p, ref, ref.F0)
    m = _mz_context(p, ref, lat0, lon0)
    t0 = _trail_at_zero(m)
    a_pk, _m_pk, a_z = _mz_extrema(m, +1)
    _a_pkn, _m_pkn, a_zn = _mz_extrema(m, -1)
    out["trail_nom"] = t0
    a_tm = _trail_max(m)
    z_mean = 0.5 * (a_z + a_zn)
    a_lin = safe_div(mu_y_max(p, ref) * ref.F0, np.abs(lat0.K))
    out["alpha_mz_zero_nom"] = safe_div(z_mean, a_lin)
    out["alpha_mz_zero_asym"] = safe_div((a_zn + a_tm) - (a_z - a_tm), 2 * z_mean)
    out["alpha_mz_peak_ratio"] = safe_div(a_pk, a_lin)
    out["alpha_trail_max_nom"] = a_tm
    ct = np.asarray(m.Ct, dtype=float)
    out["trail_reversal_nom"] = np.where((ct > 1) & (ct <= 2), np.cos(0.5 * np.pi * ct), np.nan)
    out["mz_residual_nom"] = m.Dr0 * np.cos(np.arctan(m.Br * m.SHf))
    a_r = cat.ALPHA_MZR_REF
    out["mzr_decay_nom"] = (
        np.cos(a_r) * np.cos(np.arctan(m.Br * (a_r + m.SHf))) / np.cos(np.arctan(m.Br * m.SHf))
    )
    fy_at0 = curve(lat0, np.zeros(np.shape(lat0.K)))
    out["mz_fx_lever_nom"] = ref.R0 * (p["SSZ1"] + p["SSZ2"] * fy_at0 / ref.F0) * p["LS"]
    # trail and the Mz peak at the second load
    m2 = _mz_context(p, ref, lateral(p, ref, ref.F2), longitudinal(p, ref, ref.F2), ref.F2)
    out["trail_load_ratio"] = safe_div(_trail_at_zero(m2), t0)
    out["alpha_mz_peak_load_ratio"] = safe_div(_mz_extrema(m2, +1)[0], a_pk)


# ============================================================================ inverse: CV -> MF
def _take(m: SimpleNamespace, idx: np.ndarray) -> SimpleNamespace:
    """Rows ``idx`` of a context of (B,) arrays (nested namespaces included)."""
    out = {}
    for k, v in vars(m).items():
        if isinstance(v, SimpleNamespace):
            out[k] = _take(v, idx)
        elif np.ndim(v) >= 1:
            out[k] = np.asarray(v)[idx]
        else:
            out[k] = v
    return SimpleNamespace(**out)


#: Iteration cap of the (Dt, Et, SHt) fixed point in :meth:`_TrailProblem.closed`.
_FIXED_POINT_MAXITER = 6
#: Bracket width [rad] to which the SHt root is refined. Its residual is a central difference
#: whose round-off moves the root by about 1e-11 rad, so a narrower bracket only costs
#: iterations; 1e-13 stays far below the read-back tolerance of alpha_trail_max_nom
#: (VERIFY_RTOL x 0.1 x its range, about 7e-10 rad).
_SHT_XTOL = 1e-13
#: Bracket width of the root in log(Bt) (relative in Bt). The Mz-peak condition is a central
#: difference too (round-off about 1e-10 of its scale); 1e-12 is below what it resolves.
_LOG_BT_XTOL = 1e-12
#: The fixed point has settled when no SHt moved by more than this [rad] in one pass (its
#: coupling is third order in Bt SHt: after two passes the change is at the noise level).
_SHT_SETTLED = 1e-10


class _TrailProblem:
    """Targets and the trail-independent part of Mz for the trail-shape solve.

    ``Ct`` is set by its CV. For a trial ``Bt`` the rest is closed form or a
    1-D root: ``Et`` at the two Mz sign changes from
    ``cos(Ct atan(phi)) = T`` (-> ``QEZ1``, ``QEZ4``), ``Dt`` from ``t(0) = t0``,
    ``SHt`` from ``dt/dalpha = 0`` at the trail-maximum CV; the three are
    iterated to a fixed point (their coupling is third order in ``Bt SHt``).
    ``Bt`` is then the root of ``dMz/dalpha = 0`` at the Mz-peak CV (bracketed on
    a log grid, refined by Illinois).
    """

    def __init__(self, m: SimpleNamespace, t0: _F, z_pos: _F, z_neg: _F, m_pos: _F,
                 a_tmax: _F) -> None:  # fmt: skip
        self.m, self.t0, self.a_tmax = m, t0, a_tmax
        self.z_pos, self.z_neg, self.m_pos = z_pos, z_neg, m_pos
        zz = np.stack([z_pos, -z_neg], axis=1)
        N = _mz_other(m, zz)
        Fy = curve(m.lat, zz)
        ca = _cos_alpha_prime(zz, col(m.V))
        self.tau_num = N / (Fy * ca * col(m.LFZO))  # T(alpha_z) * Dt at the sign changes
        self.ca0 = _cos_alpha_prime(np.zeros_like(t0), m.V)
        self.scale = t0 * np.abs(m.lat.K)

    def take(self, idx: np.ndarray) -> _TrailProblem:
        return _TrailProblem(_take(self.m, idx), self.t0[idx], self.z_pos[idx], self.z_neg[idx],
                             self.m_pos[idx], self.a_tmax[idx])  # fmt: skip

    def _curvature(self, Bt: _F, Ct: _F, SHt: _F, Dt: _F) -> tuple[_F, _F, _F]:
        at = np.stack([self.z_pos + SHt, -self.z_neg + SHt], axis=1)
        u = col(Bt) * at
        w = (2 / np.pi) * np.arctan(col(Bt * Ct) * at)
        T = self.tau_num / col(Dt)
        with np.errstate(invalid="ignore"):
            ang = np.arccos(T) / col(Ct)
        ok = np.all((np.abs(T) < 1) & (ang < 0.5 * np.pi), axis=1)
        E = (u - np.tan(ang) * np.sign(at)) / (u - np.arctan(u))
        ok &= np.all(E <= 1.0, axis=1) & (at[:, 0] > 0) & (at[:, 1] < 0)
        Q = (E[:, 0] - E[:, 1]) / (w[:, 0] - w[:, 1])
        return E[:, 0] - Q * w[:, 0], Q, ok

    def closed(self, Bt: _F, Ct: _F) -> tuple[_F, _F, _F, _F, _F]:
        """``(Dt, P, Q, SHt, ok)`` for given ``(Bt, Ct)``; ``Et = P + Q (2/pi) atan(Bt Ct at)``."""
        m = SimpleNamespace(**vars(self.m))
        m.Bt, m.Ct, m.LFZO = Bt, Ct, self.m.LFZO
        SHt = -self.a_tmax
        Dt = self.t0 / (self.ca0 * m.LFZO)
        P = Q = np.zeros_like(Dt)
        ok = np.ones(Dt.shape, dtype=bool)
        win = np.clip(0.3 / np.maximum(Bt, 1e-12), 1e-4, 0.05)
        # each value keeps its (SHt, Dt) from the iteration it settled in, so a row's result
        # does not depend on which other rows share the batch
        done = np.zeros(np.shape(SHt), dtype=bool)
        for it in range(_FIXED_POINT_MAXITER):
            P, Q, ok = self._curvature(Bt, Ct, SHt, Dt)
            m.Pt, m.Qt, m.Dt = P, Q, Dt

            def slope_of(sh: _F, m=m) -> _F:
                m.SHt = sh
                return _trail_slope(m, self.a_tmax)

            prev = SHt
            sh_new, ok_s = bracketed_root(slope_of, SHt - win, SHt + win, xtol=_SHT_XTOL)
            ok &= ok_s
            sh_new = np.where(ok_s, sh_new, -self.a_tmax)
            settled_now = (it > 0) & (~ok_s | (np.abs(sh_new - prev) <= _SHT_SETTLED))
            SHt = np.where(done, prev, sh_new)
            m.SHt = SHt
            win = np.minimum(win, 1e-3)
            E0 = np.minimum(P + Q * (2 / np.pi) * np.arctan(Bt * Ct * SHt), 1.0)
            T0 = np.cos(Ct * np.arctan(phi(Bt * SHt, E0)))
            Dt = np.where(done, Dt, self.t0 / (T0 * self.ca0 * m.LFZO))
            done = done | settled_now
            if np.all(done):
                break
        P, Q, ok2 = self._curvature(Bt, Ct, SHt, Dt)
        ok &= ok2 & np.isfinite(Dt) & np.isfinite(P) & np.isfinite(Q)
        return Dt, P, Q, SHt, ok

    def slope(self, log_bt: _F, Ct: _F) -> _F:
        """Normalised dMz/dalpha at the Mz-peak CV for trial ``log Bt`` ((B,) or (B, N))."""
        shape = np.shape(log_bt)
        n = shape[1] if len(shape) == 2 else 1
        flat = np.asarray(log_bt).reshape(-1)
        if n > 1:
            idx = np.repeat(np.arange(shape[0]), n)
            sub, ct = self.take(idx), np.asarray(Ct)[idx]
        else:
            sub, ct = self, np.asarray(Ct)
        Bt = np.exp(flat)
        Dt, P, Q, SHt, ok = sub.closed(Bt, ct)
        m = SimpleNamespace(**vars(sub.m))
        m.Dt, m.Bt, m.Ct, m.Pt, m.Qt, m.SHt = Dt, Bt, ct, P, Q, SHt
        r = _central_diff(lambda a: _mz_parts(m, a)[0] * (-col(m.sigma)), sub.m_pos) / sub.scale
        return np.where(ok, r, np.nan).reshape(shape)


#: Grid of log(Bt) on which the Mz-peak condition is bracketed (Bt from 0.5 to 500).
_LOG_BT_GRID = np.log(np.geomspace(0.5, 500.0, 61))


def inv_aligning(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    scaling_ok(feas, active, p, ("LTR", "LKY", "LMUY", "LRES", "LS", "LFZO"), "aligning")
    lat0, lon0 = lateral(p, ref, ref.F0), longitudinal(p, ref, ref.F0)
    m = _mz_context(p, ref, lat0, lon0)
    dfz0 = ref.dfz0
    # lever arm s -> SSZ1 (closed form)
    fy_at0 = curve(lat0, np.zeros(np.shape(lat0.K)))
    SSZ1 = t["mz_fx_lever_nom"] / (ref.R0 * p["LS"]) - p["SSZ2"] * fy_at0 / ref.F0
    # residual torque shape Br -> QBZ9, peak Dr -> QDZ6 (closed form)
    q = t["mzr_decay_nom"] / np.cos(cat.ALPHA_MZR_REF)
    x_r, x0 = cat.ALPHA_MZR_REF + m.SHf, m.SHf
    Br2 = safe_div(1 - q**2, q**2 * x_r**2 - x0**2)
    okb = (Br2 >= 0) & np.isfinite(Br2)
    feas.fail(active & ~okb, lambda i: (
        f"mzr_decay_nom={fmt(t['mzr_decay_nom'][i])} exceeds cos(3 deg): the residual torque "
        "cannot grow with slip angle"))  # fmt: skip
    Br = np.where(m.Br < 0, -1.0, 1.0) * np.sqrt(np.where(okb, Br2, 0.0))
    QBZ9 = (Br - p["QBZ10"] * lat0.B * lat0.C) * p["LMUY"] / p["LKY"]
    Dr0 = t["mz_residual_nom"] / np.cos(np.arctan(Br * m.SHf))
    QDZ6 = Dr0 / (ref.F0 * ref.R0 * p["LRES"] * p["LMUY"] * np.sign(ref.V)) - p["QDZ7"] * dfz0
    m.SSZ1, m.Br, m.Dr0 = SSZ1, Br, Dr0
    # trail shape: Ct from its CV, Bt from the Mz-peak condition (1-D root); Dt, Et0, QEZ4,
    # SHt in closed form / inner 1-D roots
    a_lin = mu_y_max(p, ref) * ref.F0 / np.abs(lat0.K)
    z_mean = t["alpha_mz_zero_nom"] * a_lin
    az, a_tm = t["alpha_mz_zero_asym"], t["alpha_trail_max_nom"]
    z_pos = z_mean * (1 - az) + a_tm
    z_neg = z_mean * (1 + az) - a_tm
    m_pos = t["alpha_mz_peak_ratio"] * a_lin
    rev = t["trail_reversal_nom"]
    okr = (rev > -1) & (rev < 0)
    feas.fail(
        active & ~okr,
        lambda i: f"trail_reversal_nom={fmt(rev[i])} is outside (-1, 0) (Ct outside (1, 2))",
    )
    Ct = np.where(okr, (2 / np.pi) * np.arccos(np.clip(rev, -1, 0)), 1.5)
    prob = _TrailProblem(m, t["trail_nom"], z_pos, z_neg, m_pos, a_tm)
    b = np.shape(z_pos)[0]
    grid = np.broadcast_to(_LOG_BT_GRID, (b, _LOG_BT_GRID.size))
    log_bt, okb = grid_root(lambda x: prob.slope(x, Ct), grid, xtol=_LOG_BT_XTOL)
    feas.fail(active & ~okb, lambda i: (
        "aligning-torque shape not realisable with Bt > 0, Et <= 1: trail_nom="
        f"{fmt(t['trail_nom'][i])}, alpha_mz_zero_nom={fmt(t['alpha_mz_zero_nom'][i])}, "
        f"alpha_mz_peak_ratio={fmt(t['alpha_mz_peak_ratio'][i])}, trail_reversal_nom="
        f"{fmt(rev[i])}"))  # fmt: skip
    base_bt = np.where(m.Bt > 0, m.Bt, 10.0)
    Bt = np.where(okb, np.exp(np.where(okb, log_bt, 0.0)), base_bt)
    Dt, P, Q, SHt, okc = prob.closed(Bt, Ct)
    feas.fail(active & ~okc, lambda i: "aligning-torque closed-form step failed")
    feas.fail(active & ~(np.abs(P) > 1e-300) & (np.abs(Q) > 0), lambda i: (
        "alpha_mz_zero_asym needs QEZ4 -> inf (mean trail curvature 0)"))  # fmt: skip
    QEZ4 = np.where(np.abs(P) > 1e-300, safe_div(Q, P), 0.0)
    # trail at the second load -> QDZ1, QDZ2
    dfz2 = ref.dfz2
    QBZ1 = Bt * p["LMUY"] / p["LKY"] - p["QBZ2"] * dfz0 - p["QBZ3"] * dfz0**2
    QEZ1 = P - p["QEZ2"] * dfz0 - p["QEZ3"] * dfz0**2
    QHZ1 = SHt - p["QHZ2"] * dfz0
    new = {"SSZ1": SSZ1, "QBZ9": QBZ9, "QDZ6": QDZ6, "QBZ1": QBZ1, "QCZ1": Ct, "QEZ1": QEZ1,
           "QEZ4": QEZ4, "QHZ1": QHZ1}  # fmt: skip
    t2 = t["trail_nom"] * t["trail_load_ratio"]
    second = _SecondLoad({**p, **new}, ref, t2)
    peak_ratio = t.get("alpha_mz_peak_load_ratio")  # None: QBZ2 kept (COEFFICIENT_KEPT)
    if peak_ratio is None:
        Bt2 = (QBZ1 + p["QBZ2"] * dfz2 + p["QBZ3"] * dfz2**2) * p["LKY"] / p["LMUY"]
    else:  # Bt at the second load from its Mz peak -> QBZ1, QBZ2
        Bt2 = second.bt_from_peak(m_pos * peak_ratio, feas, active, peak_ratio)
        c = p["LMUY"] / p["LKY"]
        new["QBZ1"], new["QBZ2"] = two_load_linear(
            Bt * c - p["QBZ3"] * dfz0**2, Bt2 * c - p["QBZ3"] * dfz2**2, dfz0, dfz2
        )
    Dt2 = second.dt(Bt2)
    k = ref.R0 / ref.fz0p * p["LTR"]
    new["QDZ1"], new["QDZ2"] = two_load_linear(Dt / (ref.F0 * k), Dt2 / (ref.F2 * k), dfz0, dfz2)
    write(p, new, feas, active)


class _SecondLoad:
    """The aligning torque at the second load 0.5 FNOMIN for a trial trail factor ``Bt2``.

    ``p`` holds the FNOMIN solution (QCZ1, QEZ1, QEZ4, QHZ1, QBZ9, QDZ6, SSZ1) and the kept
    load coefficients (QEZ2/3, QHZ2, QDZ7); ``Dt2`` follows from the trail at alpha = 0,
    ``t2`` (``trail_load_ratio``), in closed form for each ``Bt2``.
    """

    def __init__(self, p: Mapping[str, _F], ref: Ref, t2: _F) -> None:
        lat2, lon2 = lateral(p, ref, ref.F2), longitudinal(p, ref, ref.F2)
        self.m = _mz_context(p, ref, lat2, lon2, ref.F2)
        self.m.QEZ4 = p["QEZ4"]  # Et in the form the FNOMIN solve has always used
        self.t2 = t2

    def dt(self, Bt2: _F, m: SimpleNamespace | None = None, t2: _F | None = None) -> _F:
        """Dt at the second load giving the trail ``t2`` at alpha = 0 for ``Bt2``."""
        m = self.m if m is None else m
        t2 = self.t2 if t2 is None else t2
        Et = np.minimum(m.Pt * (1 + m.QEZ4 * (2 / np.pi) * np.arctan(Bt2 * m.Ct * m.SHt)), 1.0)
        T = np.cos(m.Ct * np.arctan(phi(Bt2 * m.SHt, Et)))
        return t2 / (T * _cos_alpha_prime(np.zeros_like(t2), m.V) * m.LFZO)

    def bt_from_peak(self, a_pk2: _F, feas: Feasibility, active: _F, ratio: _F) -> _F:
        """``Bt2`` whose Mz(alpha > 0) peak lies at ``a_pk2`` (first root of dMz/dalpha on
        :data:`_LOG_BT_GRID`, refined by Illinois); the base's Bt2 where there is none."""
        b = np.shape(a_pk2)[0]

        def slope(log_bt: _F) -> _F:
            shape = np.shape(log_bt)
            idx = np.repeat(np.arange(b), shape[1] if len(shape) == 2 else 1)
            m, t2 = _take(self.m, idx), self.t2[idx]
            m.Bt = np.exp(np.ravel(log_bt))
            m.Dt = self.dt(m.Bt, m, t2)
            r = _central_diff(lambda aa: _mz_parts(m, aa)[0] * (-col(m.sigma)), a_pk2[idx])
            return (r / (t2 * np.abs(m.lat.K))).reshape(shape)

        grid = np.broadcast_to(_LOG_BT_GRID, (b, _LOG_BT_GRID.size))
        log_bt, ok = grid_root(slope, grid, xtol=_LOG_BT_XTOL)
        feas.fail(active & ~ok, lambda i: (
            f"alpha_mz_peak_load_ratio={fmt(ratio[i])} is not reachable: no trail stiffness "
            "factor Bt > 0 puts the Mz peak there at 0.5 FNOMIN"))  # fmt: skip
        return np.where(
            ok, np.exp(np.where(ok, log_bt, 0.0)), np.where(self.m.Bt > 0, self.m.Bt, 10.0)
        )
