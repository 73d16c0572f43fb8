"""Translation between characteristic values (CVs) and Magic Formula parameters.

:func:`cv_to_mf` turns a batch of CV vectors (the GA individuals, catalogue in
:mod:`sim.tire.cv_catalogue`) into MF 5.2/6.1/6.2 parameter sets on top of a
base tire; :func:`mf_to_cv` reads the same CVs off any parameter set. Both are
vectorised over the batch (leading) axis; no Python loop runs over tires.

Semantics
---------
* **Inheritance.** CVs not in ``names`` keep the *values* the base tire has
  (``mf_to_cv(base)``); MF coefficients that no CV drives keep the base's
  values (scaling factors, camber/pressure terms not covered, quadratic load
  terms ...). A translation block (lateral, longitudinal, combined, aligning,
  camber, vertical, pressure, relaxation, rolling) whose CVs are all inherited
  and whose inputs did not change is not recomputed at all; a recomputed
  coefficient that differs from the base's only by round-off keeps the base
  value bit for bit. If a base CV is undefined (NaN, e.g. a relaxation ratio
  of a file without relaxation data) and not selected, its block keeps the
  base coefficients.
* **Exactness.** Every CV is an exact characteristic relation of the MF
  equations as :func:`sim.tire.magic_formula.evaluate` computes them (shifts,
  scaling factors, the ``eps`` guards and the clamping of curvature factors
  included): e.g. ``ky_nom == |Kya|``, ``mu_y_nom * FNOMIN == max|Fy(alpha)|``.
  Peak positions are exact roots (``C atan(phi) = pi/2``, notes §1.2), the
  aligning-torque extrema are roots of a central difference (step
  :data:`MZ_DIFF_STEP`) refined to round-off, so
  ``mf_to_cv(cv_to_mf(x)) == x`` to ~1e-10.
* **Feasibility.** A CV combination no MF parameter set can realise (a
  curvature factor above 1, a shape factor outside its range, a peak slip the
  stiffness/peak pair makes impossible, a non-positive stiffness ...) is
  reported per individual in ``feasible``/``reasons``; that individual's
  parameters are the base's (always finite). Every feasible result is checked
  by reading its CVs back (``mf_to_cv``) against the targets.

Closed forms (notes §1.2, §1.12; Pacejka 2012 eqs. 4.E9-4.E78)
---------------------------------------------------------------
``K = BCD`` -> PKY1/PKX1, two loads -> PKY2 (``Fz/Kya = a + b Fz^2`` for PKY4 = 2,
a 1-D root for other PKY4), PKX2; peaks ``D = mu Fz - |SV|`` -> PDY1/2, PDX1/2;
vertical shift from the peak asymmetry -> PVY1/PVX1; ``E`` from the peak
position (both branches -> PEY1/PEY3, PEX1/PEX4; second load -> PEY2/PEX2);
``C`` from the limit-slip force by a vectorised bracketed root
(:func:`sim.tire.shape.shape_from_limit`); ``SH`` from the zero-slip force by
inverting the rising branch; trail/residual torque/lever arm -> QDZ1/2, QDZ6,
QBZ9, SSZ1 closed form; trail shape: QCZ1 from the trail reversal, QHZ1 from
the trail maximum (1-D root), QEZ1/QEZ4 from the two Mz sign changes in closed
form (``cos(Ct atan(phi)) = T`` solved for E), QBZ1 from the Mz-peak condition
``dMz/dalpha = 0`` by a vectorised bracketed root in log Bt (the three are
iterated to a fixed point inside each trial);
combined-slip weights (RBY1/RCY1, RBX1/RCX1) by nested bracketed roots;
relaxation lengths -> LATERAL/LONGITUDINAL_STIFFNESS, PCFY1, PCFX1 (6.x) or
PTY1/PTY2, PTX1/PTX2 (5.2); vertical tangent stiffness -> VERTICAL_STIFFNESS,
Q_FZ2 (notes §1.9); rolling resistance -> QSY1, QSY3, QSY7.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.shape import (
    bracketed_root,
    curvature_from_peak,
    inverse_rising_branch,
    magic_formula,
    peak_position,
    phi,
    shape_from_limit,
)

#: Singularity guard of the MF eps terms (book eq. 4.E6a; MFeval's value, as in the model).
EPS = 1e-6
#: Central-difference step [rad] of the aligning-torque extremum condition dMz/dalpha = 0.
MZ_DIFF_STEP = 1e-6
#: Slip-angle grid [rad] on which the aligning-torque extrema and sign changes are bracketed.
MZ_GRID = np.linspace(0.0, math.radians(45.0), 721)[1:]
#: Relative tolerance of the read-back check of every feasible translation.
VERIFY_RTOL = 1e-7

_F = np.ndarray


# ============================================================================ results
@dataclass(frozen=True)
class TranslationResult:
    """Outcome of :func:`cv_to_mf` for ``B`` individuals.

    Attributes
    ----------
    params:
        ``B`` MF parameter sets (the base's values for infeasible individuals).
    feasible:
        Boolean array ``(B,)``.
    reasons:
        One string per individual: ``''`` when feasible, else why not (the CVs
        and the MF quantity that could not be realised).
    names:
        The CV names the columns of the input referred to.
    """

    params: MFParameterBatch
    feasible: np.ndarray
    reasons: list[str]
    names: tuple[str, ...]


class _Feasibility:
    """Per-individual feasibility flags with human-readable reasons."""

    def __init__(self, b: int) -> None:
        self.ok = np.ones(b, dtype=bool)
        self.msgs: list[list[str]] = [[] for _ in range(b)]

    def fail(self, mask: np.ndarray, message: Callable[[int], str]) -> None:
        """Mark ``mask`` infeasible; ``message(i)`` formats the reason of individual ``i``."""
        mask = np.asarray(mask, dtype=bool) & self.ok
        for i in np.flatnonzero(mask):  # only the failing individuals, for the text
            self.msgs[i].append(message(int(i)))
        self.ok &= ~mask

    def reasons(self) -> list[str]:
        return ["; ".join(m) for m in self.msgs]


# ============================================================================ helpers
def _sgn1(x: _F) -> _F:
    """sign with sign(0) = +1 (MFeval)."""
    return np.where(np.asarray(x) < 0, -1.0, 1.0)


def _safe_div(a: _F, b: _F) -> _F:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(a, dtype=float) / np.asarray(b, dtype=float)


def _col(x: _F) -> _F:
    """(B,) -> (B, 1) for broadcasting against a slip axis."""
    return np.asarray(x, dtype=float)[:, None]


def _fmt(v: float) -> str:
    return f"{v:.6g}"


class _Ref:
    """Reference conditions of each tire (arrays of shape ``(B,)``)."""

    def __init__(self, p: Mapping[str, _F]) -> None:
        self.F0 = p["FNOMIN"]
        self.F2 = cat.SECOND_LOAD_FACTOR * p["FNOMIN"]
        self.fz0p = p["LFZO"] * p["FNOMIN"]
        self.dfz0 = (self.F0 - self.fz0p) / self.fz0p
        self.dfz2 = (self.F2 - self.fz0p) / self.fz0p
        self.V = p["LONGVL"]
        self.R0 = p["UNLOADED_RADIUS"]
        self.p0 = p["NOMPRES"]

    def dfz(self, F: _F) -> _F:
        return (F - self.fz0p) / self.fz0p


def _cos_alpha_prime(alpha: _F, V: _F) -> _F:
    """MFeval's cos(alpha') = Vcx / (|Vc| + eps) for pure slip at speed V."""
    Vsy = np.tan(alpha) * np.abs(V)
    return V / (np.sqrt(V**2 + Vsy**2) + EPS)


# ======================================================================= pure-slip coefficients
def _kya(p: Mapping[str, _F], ref: _Ref, F: _F, dpi: float = 0.0, gamma: float = 0.0) -> _F:
    """Cornering stiffness Kya [N/rad] (eq. 4.E25 with pressure, Besselink 2010)."""
    fz0p = ref.fz0p
    k = p["PKY1"] * fz0p * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * abs(gamma))
    arg = (F / fz0p) / ((p["PKY2"] + p["PKY5"] * gamma**2) * (1 + p["PPY2"] * dpi))
    return k * np.sin(p["PKY4"] * np.arctan(arg)) * p["LKY"]


def _lateral(p: Mapping[str, _F], ref: _Ref, F: _F, dpi: float = 0.0) -> SimpleNamespace:
    """Pure-slip Fy0 coefficients at load ``F``, gamma = 0 (eqs. 4.E19-4.E30)."""
    dfz = ref.dfz(F)
    K = _kya(p, ref, F, dpi)
    mu = (p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi**2) * p["LMUY"]
    D = mu * F
    C = p["PCY1"] * p["LCY"]
    B = K / (C * D + EPS * _sgn1(D))
    E0 = p["PEY1"] + p["PEY2"] * dfz
    Ep = np.minimum(E0 * (1 - p["PEY3"]) * p["LEY"], 1.0)
    En = np.minimum(E0 * (1 + p["PEY3"]) * p["LEY"], 1.0)
    SH = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"]
    SV = F * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * p["LMUY"]
    return SimpleNamespace(K=K, B=B, C=C, D=D, Ep=Ep, En=En, SH=SH, SV=SV, mu=mu, F=F)


def _longitudinal(p: Mapping[str, _F], ref: _Ref, F: _F, dpi: float = 0.0) -> SimpleNamespace:
    """Pure-slip Fx0 coefficients at load ``F``, gamma = 0 (eqs. 4.E9-4.E18)."""
    dfz = ref.dfz(F)
    K = F * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz)
    K = K * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2) * p["LKX"]
    mu = (p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2) * p["LMUX"]
    D = mu * F
    C = p["PCX1"] * p["LCX"]
    B = K / (C * D + EPS * _sgn1(D))
    E0 = p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2
    Ep = np.minimum(E0 * (1 - p["PEX4"]) * p["LEX"], 1.0)
    En = np.minimum(E0 * (1 + p["PEX4"]) * p["LEX"], 1.0)
    SH = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]
    SV = F * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * p["LMUX"]
    return SimpleNamespace(K=K, B=B, C=C, D=D, Ep=Ep, En=En, SH=SH, SV=SV, mu=mu, F=F)


def _curve(c: SimpleNamespace, x: _F) -> _F:
    """Pure-slip force ``D sin(C atan(phi(B(x+SH), E))) + SV`` at slip ``x`` ((B,) or (B, N))."""
    nd = np.ndim(x)

    def f(v: _F) -> _F:
        v = np.asarray(v, dtype=float)
        return v.reshape(v.shape + (1,) * (nd - 1)) if nd > 1 else v

    xs = x + f(c.SH)
    E = np.where(xs < 0, f(c.En), f(c.Ep))
    return magic_formula(xs, f(c.B), f(c.C), f(c.D), E) + f(c.SV)


def _pure_characteristics(c: SimpleNamespace, x_lim: float | None, lim_side: int) -> dict[str, _F]:
    """Peak, peak slips, asymmetries, limit ratio and offset of a pure-slip curve.

    ``lim_side`` = +1: the limit ratio refers to the positive-slip extremum, -1
    to the negative one; ``x_lim = None`` puts the limit slip at
    ``ALPHA_LIMIT_FACTOR`` times the positive-slip peak slip. Sign-free:
    ``sigma = sign(K)``; the positive-slip
    extremum is ``sigma |D| + SV``.
    """
    sig = _sgn1(c.K)
    b, d = np.abs(c.B), np.abs(c.D)
    xp = peak_position(b, c.C, c.Ep)
    xn = peak_position(b, c.C, c.En)
    a_pos = xp - c.SH
    a_neg = xn + c.SH
    f_pos = np.abs(sig * d + c.SV)
    f_neg = np.abs(-sig * d + c.SV)
    peak_f = np.where(np.isfinite(xp) & np.isfinite(xn), np.maximum(f_pos, f_neg), np.nan)
    xl = cat.ALPHA_LIMIT_FACTOR * a_pos if x_lim is None else np.broadcast_to(x_lim, np.shape(c.K))
    f_lim = _curve(c, np.where(np.isfinite(xl), xl, 0.0))
    f_ref = sig * d + c.SV if lim_side > 0 else -sig * d + c.SV
    return {
        "k": np.abs(c.K),
        "mu": peak_f / c.F,
        "peak": 0.5 * (a_pos + a_neg),
        "asym": _safe_div(a_neg - a_pos, a_neg + a_pos),
        "pasym": _safe_div(f_pos - f_neg, f_pos + f_neg),
        "limit": _safe_div(f_lim, f_ref),
        "offset": _curve(c, np.zeros(np.shape(c.K))),
        "a_pos": a_pos,
        "a_neg": a_neg,
    }


# ============================================================================ aligning torque model
def _mz_context(
    p: Mapping[str, _F], ref: _Ref, lat0: SimpleNamespace, lon0: SimpleNamespace
) -> SimpleNamespace:
    """Coefficients of Mz(alpha) at FNOMIN, kappa = gamma = 0 (eqs. 4.E31-4.E49, A54-A60).

    At kappa = 0 the combined model reduces to ``Mz = -t Fy0 + Mzr + s Gxa(alpha) Fx0(0)``
    (Gyk = 1, SVyk = 0, alpha_eq = alpha), for MF 5.2 and 6.x alike.
    """
    dfz = ref.dfz0
    Kya_p = lat0.K + EPS * _sgn1(lat0.K)
    Pt = p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2
    return SimpleNamespace(
        lat=lat0,
        sigma=_sgn1(lat0.K),
        Fx00=_curve(lon0, np.zeros(np.shape(lon0.K))),
        Bxa=p["RBX1"] * p["LXAL"],
        Cxa=p["RCX1"],
        Exa=np.minimum(p["REX1"] + p["REX2"] * dfz, 1.0),
        SHxa=p["RHX1"],
        Dt=(p["QDZ1"] + p["QDZ2"] * dfz) * ref.F0 * (ref.R0 / ref.fz0p) * p["LTR"],
        Bt=(p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2) * p["LKY"] / p["LMUY"],
        Ct=p["QCZ1"],
        Pt=Pt,
        Qt=Pt * p["QEZ4"],
        SHt=p["QHZ1"] + p["QHZ2"] * dfz,
        LFZO=p["LFZO"],
        Dr0=ref.F0
        * ref.R0
        * (p["QDZ6"] + p["QDZ7"] * dfz)
        * p["LRES"]
        * p["LMUY"]
        * np.sign(ref.V),
        Br=p["QBZ9"] * p["LKY"] / p["LMUY"] + p["QBZ10"] * lat0.B * lat0.C,
        SHf=lat0.SH + lat0.SV / Kya_p,
        R0=ref.R0,
        SSZ1=p["SSZ1"],
        SSZ2=p["SSZ2"],
        LS=p["LS"],
        FNOMIN=ref.F0,
        V=ref.V,
    )


def _gxa(m: SimpleNamespace, alpha: _F) -> _F:
    """Gxa(alpha) at the context's Bxa (kappa given by the context), eqs. 4.E53-4.E57."""
    B, C, E, SH = (_col(v) for v in (m.Bxa, m.Cxa, m.Exa, m.SHxa))
    g0 = np.cos(C * np.arctan(phi(B * SH, E)))
    return np.cos(C * np.arctan(phi(B * (alpha + SH), E))) / g0


def _mz_parts(m: SimpleNamespace, alpha: _F) -> tuple[_F, _F, _F]:
    """``(Mz, t, Fy0)`` at slip angles ``alpha`` of shape (B, N)."""
    Fy = _curve(m.lat, alpha)
    t = _trail(m, alpha)
    Mzr = _col(m.Dr0) * np.cos(alpha) * np.cos(np.arctan(_col(m.Br) * (alpha + _col(m.SHf))))
    s = _col(m.R0) * (_col(m.SSZ1) + _col(m.SSZ2) * Fy / _col(m.FNOMIN)) * _col(m.LS)
    Fx = _gxa(m, alpha) * _col(m.Fx00)
    return -t * Fy + Mzr + s * Fx, t, Fy


def _trail(m: SimpleNamespace, alpha: _F) -> _F:
    """Pneumatic trail t(alpha) [m] (eq. 4.E33 with alpha_t,eq = alpha_t, times LFZO)."""
    Bt, Ct, SHt = _col(m.Bt), _col(m.Ct), _col(m.SHt)
    at = alpha + SHt
    Et = np.minimum(_col(m.Pt) + _col(m.Qt) * (2 / np.pi) * np.arctan(Bt * Ct * at), 1.0)
    T = np.cos(Ct * np.arctan(phi(Bt * at, Et)))
    return _col(m.Dt) * T * _cos_alpha_prime(alpha, _col(m.V)) * _col(m.LFZO)


def _mz_other(m: SimpleNamespace, alpha: _F) -> _F:
    """Mzr + s Fx (the part of Mz that does not depend on the trail)."""
    Fy = _curve(m.lat, alpha)
    Mzr = _col(m.Dr0) * np.cos(alpha) * np.cos(np.arctan(_col(m.Br) * (alpha + _col(m.SHf))))
    s = _col(m.R0) * (_col(m.SSZ1) + _col(m.SSZ2) * Fy / _col(m.FNOMIN)) * _col(m.LS)
    return Mzr + s * _gxa(m, alpha) * _col(m.Fx00)


def _branch(m: SimpleNamespace, a: _F, side: int) -> _F:
    """Sign-free aligning torque on one branch: ``-side sigma Mz(side a)`` for ``a > 0``."""
    return -side * _col(m.sigma) * _mz_parts(m, side * a)[0]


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
    h = MZ_DIFF_STEP

    def slope(a: _F) -> _F:
        aa = np.stack([a + h, a - h], axis=1)
        v = _branch(m, aa, side)
        return (v[:, 0] - v[:, 1]) / (2 * h)

    a_pk, ok1 = bracketed_root(slope, MZ_GRID[i - 1], MZ_GRID[i + 1])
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


def _trail_slope(m: SimpleNamespace, a: _F) -> _F:
    """Central difference dt/dalpha at ``a`` (B,), step :data:`MZ_DIFF_STEP`."""
    h = MZ_DIFF_STEP
    v = _trail(m, np.stack([a + h, a - h], axis=1))
    return (v[:, 0] - v[:, 1]) / (2 * h)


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
def _fw_lateral(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    lat0, lat2 = _lateral(p, ref, ref.F0), _lateral(p, ref, ref.F2)
    c0 = _pure_characteristics(lat0, None, +1)
    c2 = _pure_characteristics(lat2, None, +1)
    out["ky_nom"] = c0["k"]
    out["mu_y_nom"] = c0["mu"]
    out["alpha_peak_norm"] = c0["peak"] * c0["k"] / (c0["mu"] * ref.F0)
    out["alpha_peak_asym_nom"] = c0["asym"]
    out["fy_peak_asym_nom"] = c0["pasym"]
    out["fy_limit_ratio_nom"] = c0["limit"]
    out["fy_offset_nom"] = c0["offset"]
    out["ky_load_ratio"] = _safe_div(lat2.K, lat0.K)
    out["mu_y_load_ratio"] = _safe_div(c2["mu"], c0["mu"])
    out["alpha_peak_load_ratio"] = _safe_div(c2["peak"], c0["peak"])


def _fw_longitudinal(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    lon0, lon2 = _longitudinal(p, ref, ref.F0), _longitudinal(p, ref, ref.F2)
    c0 = _pure_characteristics(lon0, cat.KAPPA_LIMIT, -1)
    c2 = _pure_characteristics(lon2, cat.KAPPA_LIMIT, -1)
    out["kx_nom"] = c0["k"]
    out["mu_x_nom"] = c0["mu"]
    out["kappa_peak_norm"] = c0["peak"] * c0["k"] / (c0["mu"] * ref.F0)
    out["kappa_peak_asym_nom"] = c0["asym"]
    out["fx_peak_asym_nom"] = c0["pasym"]
    out["fx_limit_ratio_nom"] = c0["limit"]
    out["fx_offset_nom"] = c0["offset"]
    out["kx_load_ratio"] = _safe_div(lon2.K, lon0.K)
    out["mu_x_load_ratio"] = _safe_div(c2["mu"], c0["mu"])
    out["kappa_peak_load_ratio"] = _safe_div(c2["peak"], c0["peak"])


def _gyk_coeffs(p: Mapping[str, _F], ref: _Ref) -> tuple[_F, _F, _F, _F]:
    """Byk (at COMBINED_ALPHA), Cyk, Eyk, SHyk at FNOMIN, gamma = 0 (eqs. 4.E59-4.E65)."""
    Byk = p["RBY1"] / np.sqrt(1 + (p["RBY2"] * (cat.COMBINED_ALPHA - p["RBY3"])) ** 2)
    Byk = Byk * p["LYKA"]
    Eyk = np.minimum(p["REY1"] + p["REY2"] * ref.dfz0, 1.0)
    return Byk, p["RCY1"], Eyk, p["RHY1"] + p["RHY2"] * ref.dfz0


def _gxa_coeffs(p: Mapping[str, _F], ref: _Ref) -> tuple[_F, _F, _F, _F]:
    """Bxa (at COMBINED_KAPPA), Cxa, Exa, SHxa at FNOMIN, gamma = 0 (eqs. 4.E53-4.E57)."""
    Bxa = p["RBX1"] / np.sqrt(1 + (p["RBX2"] * cat.COMBINED_KAPPA) ** 2) * p["LXAL"]
    Exa = np.minimum(p["REX1"] + p["REX2"] * ref.dfz0, 1.0)
    return Bxa, p["RCX1"], Exa, p["RHX1"]


def _weight(B: _F, C: _F, E: _F, SH: _F, s: _F) -> _F:
    """Combined-slip weighting ``cos(C atan(phi(B (s+SH)))) / cos(C atan(phi(B SH)))``."""
    return np.cos(C * np.arctan(phi(B * (s + SH), E))) / np.cos(C * np.arctan(phi(B * SH, E)))


def _svyk(p: Mapping[str, _F], ref: _Ref, lat0: SimpleNamespace, kappa: float) -> _F:
    """kappa-induced side force SVyk at COMBINED_ALPHA, FNOMIN (eqs. 4.E66-4.E67)."""
    DVyk = lat0.mu * ref.F0 * (p["RVY1"] + p["RVY2"] * ref.dfz0)
    DVyk = DVyk / np.sqrt(1 + (p["RVY4"] * cat.COMBINED_ALPHA) ** 2)
    return DVyk * np.sin(p["RVY5"] * np.arctan(p["RVY6"] * kappa)) * p["LVYKA"]


def _fw_combined(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    lat0 = _lateral(p, ref, ref.F0)
    fy0 = _curve(lat0, np.full(np.shape(lat0.K), cat.COMBINED_ALPHA))
    Byk, Cyk, Eyk, SHyk = _gyk_coeffs(p, ref)

    def fy(k: float) -> _F:
        return _weight(Byk, Cyk, Eyk, SHyk, k) * fy0 + _svyk(p, ref, lat0, k)

    for k, name in zip(cat.COMBINED_KAPPAS, ("fy_kappa_loss_1", "fy_kappa_loss_2"), strict=True):
        out[name] = 1.0 - _safe_div(fy(k) + fy(-k), 2 * fy0)
    k2 = cat.COMBINED_KAPPAS[1]
    out["fy_kappa_induced"] = 0.5 * (fy(k2) - fy(-k2))
    Bxa, Cxa, Exa, SHxa = _gxa_coeffs(p, ref)
    for a, name in zip(cat.COMBINED_ALPHAS, ("fx_alpha_loss_1", "fx_alpha_loss_2"), strict=True):
        out[name] = 1.0 - _weight(Bxa, Cxa, Exa, SHxa, a)


def _mu_y_max(p: Mapping[str, _F], ref: _Ref) -> _F:
    """mu_y_nom of the tire (max|Fy|/Fz at FNOMIN)."""
    return _pure_characteristics(_lateral(p, ref, ref.F0), None, +1)["mu"]


def _fw_aligning(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    lat0, lon0 = _lateral(p, ref, ref.F0), _longitudinal(p, ref, ref.F0)
    m = _mz_context(p, ref, lat0, lon0)
    t0 = _trail_at_zero(m)
    a_pk, _m_pk, a_z = _mz_extrema(m, +1)
    _a_pkn, _m_pkn, a_zn = _mz_extrema(m, -1)
    out["trail_nom"] = t0
    a_tm = _trail_max(m)
    z_mean = 0.5 * (a_z + a_zn)
    a_lin = _safe_div(_mu_y_max(p, ref) * ref.F0, np.abs(lat0.K))
    out["alpha_mz_zero_nom"] = _safe_div(z_mean, a_lin)
    out["alpha_mz_zero_asym"] = _safe_div((a_zn + a_tm) - (a_z - a_tm), 2 * z_mean)
    out["alpha_mz_peak_ratio"] = _safe_div(a_pk, a_lin)
    out["alpha_trail_max_nom"] = a_tm
    ct = np.asarray(m.Ct, dtype=float)
    out["trail_reversal_nom"] = np.where((ct > 1) & (ct <= 2), np.cos(0.5 * np.pi * ct), np.nan)
    out["mz_residual_nom"] = m.Dr0 * np.cos(np.arctan(m.Br * m.SHf))
    a_r = cat.ALPHA_MZR_REF
    out["mzr_decay_nom"] = (
        np.cos(a_r) * np.cos(np.arctan(m.Br * (a_r + m.SHf))) / np.cos(np.arctan(m.Br * m.SHf))
    )
    fy_at0 = _curve(lat0, np.zeros(np.shape(lat0.K)))
    out["mz_fx_lever_nom"] = ref.R0 * (p["SSZ1"] + p["SSZ2"] * fy_at0 / ref.F0) * p["LS"]
    # trail at the second load
    dfz2 = ref.dfz2
    m2 = SimpleNamespace(**vars(m))
    m2.Dt = (p["QDZ1"] + p["QDZ2"] * dfz2) * ref.F2 * (ref.R0 / ref.fz0p) * p["LTR"]
    m2.Bt = (p["QBZ1"] + p["QBZ2"] * dfz2 + p["QBZ3"] * dfz2**2) * p["LKY"] / p["LMUY"]
    m2.Pt = p["QEZ1"] + p["QEZ2"] * dfz2 + p["QEZ3"] * dfz2**2
    m2.Qt = m2.Pt * p["QEZ4"]
    m2.SHt = p["QHZ1"] + p["QHZ2"] * dfz2
    out["trail_load_ratio"] = _safe_div(_trail_at_zero(m2), t0)


def _camber_stiffness(p: Mapping[str, _F], ref: _Ref, F: _F, version: str) -> _F:
    """Linearised camber stiffness Kyg0 [N/rad] at load F (6.x eq. 4.E30; 5.2 PHY3/PVY3 form)."""
    dfz = ref.dfz(F)
    if version == "5.2":
        return p["LKYC"] * (
            p["PHY3"] * _kya(p, ref, F) + F * (p["PVY3"] + p["PVY4"] * dfz) * p["LMUY"]
        )
    return F * (p["PKY6"] + p["PKY7"] * dfz) * p["LKYC"]


def _camber_mz_secant(batch: MFParameterBatch, ref: _Ref) -> _F:
    """(Mz(gamma=+1 deg) - Mz(gamma=-1 deg)) / (2 deg) at alpha = kappa = 0, FNOMIN."""
    g = cat.GAMMA_MZ_STEP
    o = evaluate(
        batch, _col(ref.F0), 0.0, 0.0, np.array([[g, -g]]), _col(ref.V), _col(ref.p0),
        limits=False, extras=False,
    )  # fmt: skip
    return (o.Mz[:, 0] - o.Mz[:, 1]) / (2 * g)


def _fw_camber(
    p: Mapping[str, _F], ref: _Ref, out: dict[str, _F], version: str, batch: MFParameterBatch
) -> None:
    k0 = _camber_stiffness(p, ref, ref.F0, version)
    out["camber_stiffness_nom"] = np.abs(k0)
    out["camber_stiffness_load_ratio"] = _safe_div(_camber_stiffness(p, ref, ref.F2, version), k0)
    g = cat.GAMMA_REF
    out["mu_y_camber_change"] = (1 - p["PDY3"] * g**2) - 1.0
    out["ky_camber_change"] = _safe_div(_kya(p, ref, ref.F0, gamma=g), _kya(p, ref, ref.F0)) - 1
    out["camber_mz_stiffness"] = _camber_mz_secant(batch, ref)


def _vertical_q(p: Mapping[str, _F], ref: _Ref) -> tuple[_F, _F]:
    """``(q1^2, q2)`` of ``Fz = Fz0 (q1 rho/R0 + q2 (rho/R0)^2)`` (notes §1.9)."""
    S = (p["VERTICAL_STIFFNESS"] * ref.R0 / ref.F0) ** 2
    return S - 4 * p["Q_FZ2"], p["Q_FZ2"]


def _cz_tangent(q1s: _F, q2: _F, ref: _Ref, load_ratio: float, y: _F | float = 1.0) -> _F:
    """Tangent stiffness dFz/drho [N/m] at ``load_ratio * FNOMIN`` with pressure factor y."""
    with np.errstate(invalid="ignore"):
        q1s = np.where(q1s < 0, np.nan, q1s)
        return (ref.F0 / ref.R0) * y * np.sqrt(q1s + 4 * q2 * load_ratio / y)


def _fw_vertical(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    q1s, q2 = _vertical_q(p, ref)
    c0 = _cz_tangent(q1s, q2, ref, 1.0)
    out["cz_nom"] = c0
    out["cz_progressivity"] = _safe_div(c0, _cz_tangent(q1s, q2, ref, cat.SECOND_LOAD_FACTOR))


def _fw_pressure(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F]) -> None:
    dpi = cat.PRESSURE_STEP
    out["ky_pressure_change"] = _safe_div(_kya(p, ref, ref.F0, dpi), _kya(p, ref, ref.F0)) - 1
    c0 = _pure_characteristics(_lateral(p, ref, ref.F0), None, +1)
    cp = _pure_characteristics(_lateral(p, ref, ref.F0, dpi), None, +1)
    out["mu_y_pressure_change"] = _safe_div(cp["mu"], c0["mu"]) - 1
    lon0, lonp = _longitudinal(p, ref, ref.F0), _longitudinal(p, ref, ref.F0, dpi)
    out["kx_pressure_change"] = _safe_div(lonp.K, lon0.K) - 1
    x0 = _pure_characteristics(lon0, cat.KAPPA_LIMIT, -1)
    xp = _pure_characteristics(lonp, cat.KAPPA_LIMIT, -1)
    out["mu_x_pressure_change"] = _safe_div(xp["mu"], x0["mu"]) - 1
    q1s, q2 = _vertical_q(p, ref)
    y = 1 + p["PFZ1"] * dpi
    out["cz_pressure_change"] = _safe_div(
        _cz_tangent(q1s, q2, ref, 1.0, y), _cz_tangent(q1s, q2, ref, 1.0)
    ) - 1  # fmt: skip
    out["trail_pressure_change"] = (1 - p["PPZ1"] * dpi) - 1.0
    out["c_rr_pressure_change"] = (1 + dpi) ** p["QSY8"] - 1


def _relaxation(p: Mapping[str, _F], ref: _Ref, F: _F, version: str) -> tuple[_F, _F]:
    """``(sigma_y, sigma_x)`` [m] at load F, gamma = 0 (Besselink 2010 eqs. 17-19; 5.2: PTX/PTY)."""
    dfz = ref.dfz(F)
    if version == "5.2":
        sx = (p["PTX1"] + p["PTX2"] * dfz) * np.exp(-p["PTX3"] * dfz) * p["LSGKP"] * ref.R0 * F
        sx = sx / ref.F0
        with np.errstate(divide="ignore", invalid="ignore"):
            sy = p["PTY1"] * np.sin(2 * np.arctan(F / (p["PTY2"] * ref.fz0p)))
        return sy * ref.R0 * p["LFZO"] * p["LSGAL"], sx
    Cx = p["LONGITUDINAL_STIFFNESS"] * (1 + p["PCFX1"] * dfz + p["PCFX2"] * dfz**2)
    Cy = p["LATERAL_STIFFNESS"] * (1 + p["PCFY1"] * dfz + p["PCFY2"] * dfz**2)
    sy = np.abs(_safe_div(_kya(p, ref, F), Cy))
    sx = np.abs(_safe_div(_longitudinal(p, ref, F).K, Cx))
    return sy, sx


def _fw_relaxation(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F], version: str) -> None:
    sy0, sx0 = _relaxation(p, ref, ref.F0, version)
    sy2, sx2 = _relaxation(p, ref, ref.F2, version)
    out["sigma_y_nom"] = sy0
    out["sigma_y_load_ratio"] = _safe_div(sy2, sy0)
    out["sigma_x_nom"] = sx0
    out["sigma_x_load_ratio"] = _safe_div(sx2, sx0)


def _c_rr_parts(p: Mapping[str, _F], ref: _Ref, F: _F, version: str) -> tuple[_F, _F]:
    """Rolling-resistance coefficient split as ``factor * (QSY1 + QSY2 Fx/Fz0 + ...)``.

    Returns ``(factor, fx_term)``: ``c_rr(F, v) = factor (QSY1 + fx_term + QSY3 v + QSY4 v^4)``
    with ``-My = c_rr R0 F`` (eq. A48 for 6.x, MF 5.2 manual; MFeval low-load reduction
    below FZMIN included).
    """
    Fx = _curve(_longitudinal(p, ref, F), np.zeros(np.shape(F)))
    with np.errstate(divide="ignore", invalid="ignore"):
        Fz = np.where(p["FZMIN"] > F, F * (F / p["FZMIN"]), F)
    if version == "5.2":
        factor = p["LMY"] * Fz / F
    else:
        factor = p["LMY"] * (ref.F0 / F) * (Fz / ref.F0) ** p["QSY7"]
    return factor, p["QSY2"] * Fx / ref.F0


def _c_rr(p: Mapping[str, _F], ref: _Ref, F: _F, v: float, version: str) -> _F:
    factor, fx_term = _c_rr_parts(p, ref, F, version)
    return factor * (p["QSY1"] + fx_term + p["QSY3"] * abs(v) + p["QSY4"] * v**4)


def _fw_rolling(p: Mapping[str, _F], ref: _Ref, out: dict[str, _F], version: str) -> None:
    c1 = _c_rr(p, ref, ref.F0, 1.0, version)
    out["c_rr_nom"] = c1
    out["c_rr_speed_ratio"] = _safe_div(_c_rr(p, ref, ref.F0, cat.SPEED_FACTOR, version), c1)
    if version != "5.2":
        out["c_rr_load_ratio"] = _safe_div(_c_rr(p, ref, ref.F2, 1.0, version), c1)


#: Translation blocks: (name, CVs, upstream blocks) in processing order.
_BLOCKS: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("lateral", ("ky_nom", "mu_y_nom", "alpha_peak_norm", "alpha_peak_asym_nom",
                 "fy_peak_asym_nom", "fy_limit_ratio_nom", "fy_offset_nom", "ky_load_ratio",
                 "mu_y_load_ratio", "alpha_peak_load_ratio"), ()),
    ("longitudinal", ("kx_nom", "mu_x_nom", "kappa_peak_norm", "kappa_peak_asym_nom",
                      "fx_peak_asym_nom", "fx_limit_ratio_nom", "fx_offset_nom",
                      "kx_load_ratio", "mu_x_load_ratio", "kappa_peak_load_ratio"), ()),
    ("combined", ("fy_kappa_loss_1", "fy_kappa_loss_2", "fy_kappa_induced", "fx_alpha_loss_1",
                  "fx_alpha_loss_2"), ("lateral",)),
    ("aligning", ("trail_nom", "alpha_mz_zero_nom", "alpha_mz_zero_asym", "alpha_mz_peak_ratio",
                  "alpha_trail_max_nom", "trail_reversal_nom", "mz_residual_nom", "mzr_decay_nom",
                  "mz_fx_lever_nom", "trail_load_ratio"),
     ("lateral", "longitudinal", "combined")),
    ("camber", ("camber_stiffness_nom", "camber_stiffness_load_ratio", "mu_y_camber_change",
                "ky_camber_change", "camber_mz_stiffness"),
     ("lateral", "longitudinal", "combined", "aligning")),
    ("vertical", ("cz_nom", "cz_progressivity"), ()),
    ("pressure", ("ky_pressure_change", "mu_y_pressure_change", "kx_pressure_change",
                  "mu_x_pressure_change", "cz_pressure_change", "trail_pressure_change",
                  "c_rr_pressure_change"), ("lateral", "longitudinal", "vertical")),
    ("relaxation", ("sigma_y_nom", "sigma_y_load_ratio", "sigma_x_nom", "sigma_x_load_ratio"),
     ("lateral", "longitudinal")),
    ("rolling", ("c_rr_nom", "c_rr_speed_ratio", "c_rr_load_ratio"), ("longitudinal",)),
)  # fmt: skip

_BLOCK_OF: dict[str, str] = {n: blk for blk, names, _ in _BLOCKS for n in names}
if set(_BLOCK_OF) != set(cat.cv_names()):  # pragma: no cover - guarded by tests
    raise RuntimeError("translation blocks and catalogue disagree")


def _block_deps(block: str, version: str) -> tuple[str, ...]:
    deps = dict((b, d) for b, _n, d in _BLOCKS)[block]
    if block == "relaxation" and version == "5.2":
        return ()  # PTX/PTY lengths do not depend on the slip stiffnesses
    if block == "camber" and version != "5.2":
        return deps  # camber_mz_stiffness depends on everything above
    return deps


def _forward(
    p: Mapping[str, _F], version: str, blocks: Sequence[str], batch: MFParameterBatch | None
) -> dict[str, _F]:
    """CVs of the given translation blocks for parameter dict ``p`` (arrays (B,))."""
    ref = _Ref(p)
    out: dict[str, _F] = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for blk in blocks:
            if blk == "lateral":
                _fw_lateral(p, ref, out)
            elif blk == "longitudinal":
                _fw_longitudinal(p, ref, out)
            elif blk == "combined":
                _fw_combined(p, ref, out)
            elif blk == "aligning":
                _fw_aligning(p, ref, out)
            elif blk == "camber":
                if batch is None:
                    batch = MFParameterBatch(version, dict(p))
                _fw_camber(p, ref, out, version, batch)
            elif blk == "vertical":
                _fw_vertical(p, ref, out)
            elif blk == "pressure":
                if version != "5.2":
                    _fw_pressure(p, ref, out)
            elif blk == "relaxation":
                _fw_relaxation(p, ref, out, version)
            elif blk == "rolling":
                _fw_rolling(p, ref, out, version)
    return out


def _check_names(names: Sequence[str] | None, version: str) -> tuple[str, ...]:
    if names is None:
        return cat.cv_names(version)
    names = tuple(names)
    seen: set[str] = set()
    for n in names:
        cv = cat.get_cv(n)  # ValueError naming an unknown CV
        if not cv.realisable(version):
            raise ValueError(
                f"characteristic value {n!r} is not realisable in MF {version} "
                f"(available in MF {', '.join(cv.versions)})"
            )
        if n in seen:
            raise ValueError(f"characteristic value {n!r} is given twice")
        seen.add(n)
    return names


def mf_to_cv(params: MFParameterBatch, names: Sequence[str] | None = None) -> np.ndarray:
    """Characteristic values of ``B`` parameter sets: array ``(B, n)`` (SI, catalogue units).

    ``names`` defaults to every CV realisable in ``params.version`` (catalogue
    order). Exact characteristic relations of the MF equations as
    :func:`sim.tire.magic_formula.evaluate` computes them (``limits=False``,
    gamma = 0, NOMPRES, LONGVL, FNOMIN and 0.5 FNOMIN). A CV that a parameter set
    does not define (no peak because C <= 1, a ratio of two zeros ...) is NaN.

    Raises
    ------
    ValueError
        For an unknown CV name or one not realisable in the version.
    """
    names = _check_names(names, params.version)
    blocks = [b for b, n, _ in _BLOCKS if any(x in names for x in n)]
    p = {k: np.asarray(v, dtype=float) for k, v in params.values.items()}
    out = _forward(p, params.version, blocks, params)
    return np.stack([np.asarray(out[n], dtype=float) for n in names], axis=1)


# ============================================================================ inverse: pure slip
def _grid_root(
    h: Callable[[np.ndarray], np.ndarray],
    grid: np.ndarray,
    refine: Callable[[_F], _F] | None = None,
) -> tuple[_F, _F]:
    """First sign change of ``h`` along the last axis of ``grid`` (B, N), refined by Illinois.

    ``h`` maps an array of shape (B, N) or (B,) to the same shape. Returns
    ``(root, ok)`` of shape (B,).
    """
    hg = h(grid)
    fin = np.isfinite(hg)
    change = fin[:, :-1] & fin[:, 1:] & (np.sign(hg[:, :-1]) != np.sign(hg[:, 1:]))
    has = change.any(axis=1)
    k = np.argmax(change, axis=1)
    r = np.arange(grid.shape[0])
    lo = np.where(has, grid[r, k], 0.0)
    hi = np.where(has, grid[r, k + 1], 1.0)
    f1 = refine if refine is not None else h
    x, ok = bracketed_root(f1, lo, hi, f_lo=np.where(has, hg[r, k], 1.0),
                           f_hi=np.where(has, hg[r, k + 1], -1.0))  # fmt: skip
    ok = ok & has
    return np.where(ok, x, np.nan), ok


def _solve_pure(
    t: Mapping[str, _F],
    keys: Mapping[str, str],
    F0: _F,
    F2: _F,
    K0: _F,
    K2: _F,
    x_lim: float | None,
    lim_side: int,
    dSH: _F,
    sv2_a: _F,
    sv2_c: _F,
    feas: _Feasibility,
    active: _F,
    what: str,
    c_ref: _F,
) -> SimpleNamespace:
    """Shape of a pure-slip curve (C, E at both loads and branches, SH, SV, D) from its CVs.

    ``t`` maps CV names to target arrays; ``keys`` maps the roles ``mu, peak,
    asym, pasym, limit, offset, mu_ratio, peak_ratio`` to CV names. The
    horizontal shift is found by a fixed-point iteration (the offset fixes
    ``y(SH)``; the peak positions, and with them C and E, depend on SH only at
    third order). ``SH(Fz2) = SH(Fz0) + dSH`` and ``SV(Fz2) = sv2_a SV(Fz0) + sv2_c``
    follow from the inherited load coefficients.
    """
    mu0, pasym = t[keys["mu"]], t[keys["pasym"]]
    asym = t[keys["asym"]]
    peak = t[keys["peak"]] * mu0 * F0 / np.abs(K0)  # normalised -> absolute peak slip
    ratio, offset = t[keys["limit"]], t[keys["offset"]]
    sig = _sgn1(K0)
    kabs = np.abs(K0)
    d0 = mu0 * F0 / (1 + np.abs(pasym))
    SV0 = sig * pasym * d0
    a_pos, a_neg = peak * (1 - asym), peak * (1 + asym)
    if lim_side > 0:
        g_lim = (ratio * (d0 + sig * SV0) - sig * SV0) / d0
    else:
        g_lim = (ratio * (d0 - sig * SV0) + sig * SV0) / d0
    v0 = sig * (offset - SV0) / d0
    bad = ~((g_lim > 0) & (g_lim < 1))
    feas.fail(active & bad, lambda i: (
        f"{keys['limit']}={_fmt(ratio[i])} gives a limit force outside (0, peak) of the "
        f"{what} curve"))  # fmt: skip
    bad = ~(np.abs(v0) < 1)
    feas.fail(active & bad, lambda i: (
        f"{keys['offset']}={_fmt(offset[i])} exceeds the {what} peak force"))  # fmt: skip
    SH = (offset - SV0) / K0
    C = b = Ep = En = np.full(np.shape(K0), np.nan)
    for _ in range(40):
        xp, xn = a_pos + SH, a_neg - SH
        if x_lim is None:
            xl = cat.ALPHA_LIMIT_FACTOR * a_pos + SH  # lim_side = +1
        else:
            xl = lim_side * x_lim + SH * lim_side
        xm_l = xp if lim_side > 0 else xn
        C, b, _e, okc = shape_from_limit(kabs, d0, xm_l, xl, g_lim * d0, eps=EPS, c_ref=c_ref)
        Ep = curvature_from_peak(b, C, xp)
        En = curvature_from_peak(b, C, xn)
        SH_new = inverse_rising_branch(v0 * d0, b, C, d0, Ep, En)
        step = np.abs(SH_new - SH)
        SH = np.where(np.isfinite(SH_new), SH_new, SH)
        if not np.any(step > 1e-17 + 1e-15 * np.abs(SH)):
            break
    xp, xn = a_pos + SH, a_neg - SH
    okc = np.isfinite(C) & (xp > 0) & (xn > 0)
    feas.fail(active & ~okc, lambda i: (
        f"{keys['limit']}={_fmt(ratio[i])} with {keys['peak']}={_fmt(t[keys['peak']][i])}, "
        f"{keys['mu']}={_fmt(mu0[i])} needs a {what} shape factor C outside (1, 2) or a "
        "curvature E > 1"))  # fmt: skip
    for E_side, nm in ((Ep, "alpha>0" if what == "Fy" else "drive"),
                       (En, "alpha<0" if what == "Fy" else "brake")):  # fmt: skip
        feas.fail(active & ~(E_side <= 1), lambda i, E_side=E_side, nm=nm: (
            f"{keys['peak']}={_fmt(t[keys['peak']][i])}, {keys['asym']}={_fmt(asym[i])} needs "
            f"E={_fmt(E_side[i])} > 1 on the {nm} {what} branch"))  # fmt: skip
    # curvature asymmetry factor (E+- = E0 (1 -+ P3))
    Esum = Ep + En
    both_zero = (np.abs(Ep) < 1e-300) & (np.abs(En) < 1e-300)
    P3 = np.where(both_zero, 0.0, _safe_div(En - Ep, Esum))
    E0 = 0.5 * Esum
    feas.fail(active & ~np.isfinite(P3), lambda i: (
        f"{keys['asym']}={_fmt(asym[i])} needs an asymmetric curvature while the mean "
        f"{what} curvature E is 0"))  # fmt: skip
    # second load
    SH2 = SH + dSH
    SV2 = sv2_a * SV0 + sv2_c
    mu2 = mu0 * t[keys["mu_ratio"]]
    d2 = mu2 * F2 - np.abs(SV2)
    feas.fail(active & ~(d2 > 0), lambda i: (
        f"{keys['mu_ratio']}={_fmt(t[keys['mu_ratio']][i])} gives no {what} peak at the "
        "second load"))  # fmt: skip
    b2 = np.abs(K2) / (C * d2 + EPS)
    target2 = peak * t[keys["peak_ratio"]]
    fp, fn = 1 - P3, 1 + P3
    with np.errstate(divide="ignore", invalid="ignore"):
        e_hi = np.minimum(np.where(fp > 0, 1 / fp, np.inf), np.where(fn > 0, 1 / fn, np.inf))
        e_lo = np.maximum(np.where(fp < 0, 1 / fp, -np.inf), np.where(fn < 0, 1 / fn, -np.inf))
    e_hi = np.where(np.isfinite(e_hi), e_hi, 1.0)
    e_lo = np.maximum(e_lo, -1e4)
    s = np.linspace(0.0, 1.0, 97)[None, :]
    grid = _col(e_hi) - (_col(e_hi) - _col(e_lo)) * s**3

    def mean_peak(E02: _F) -> _F:
        sh = E02.shape
        ex = (slice(None),) + (None,) * (len(sh) - 1)
        bb, cc = b2[ex], C[ex]
        return 0.5 * (peak_position(bb, cc, E02 * fp[ex]) + peak_position(bb, cc, E02 * fn[ex]))

    E02, ok2 = _grid_root(lambda e: mean_peak(e) - (target2[:, None] if e.ndim == 2 else target2),
                          np.where(np.isfinite(grid), grid, 0.0))  # fmt: skip
    feas.fail(active & ~ok2, lambda i: (
        f"{keys['peak_ratio']}={_fmt(t[keys['peak_ratio']][i])} is not reachable at the second "
        f"load: it needs a {what} curvature E > 1 (or, with the asymmetry factor "
        f"{_fmt(P3[i])}, no curvature gives that mean peak slip)"))  # fmt: skip
    _ = SH2
    return SimpleNamespace(C=C, E0=E0, P3=P3, E02=E02, SH=SH, SV=SV0, d0=d0, d2=d2, sig=sig)


def _two_load_linear(v0: _F, v2: _F, dfz0: _F, dfz2: _F) -> tuple[_F, _F]:
    """``(c1, c2)`` with ``c1 + c2 dfz_i = v_i`` at the two loads."""
    c2 = (v2 - v0) / (dfz2 - dfz0)
    return v0 - c2 * dfz0, c2


def _pky_two_loads(K0: _F, K2: _F, ref: _Ref, P4: _F, LKY: _F) -> tuple[_F, _F, _F]:
    """PKY1, PKY2 from the cornering stiffness at two loads (PKY4 kept).

    PKY4 = 2: ``Fz/Kya = a + b Fz^2`` (notes §1.12) -> closed form. Otherwise a
    bracketed root in ``v = atan(Fz0/(Fz0' PKY2))`` of
    ``sin(P4 atan(r tan v)) / sin(P4 v) = K2/K0`` (``r = Fz2/Fz0``).
    """
    u0, u2 = ref.F0 / ref.fz0p, ref.F2 / ref.fz0p
    b = _safe_div(u0 / K0 - u2 / K2, u0**2 - u2**2)
    a = u0 / K0 - b * u0**2
    with np.errstate(invalid="ignore"):
        P2_closed = np.sqrt(a / b)
    P1_closed = P2_closed / (2 * a * LKY * ref.fz0p)
    ok_closed = (a / b > 0) & np.isfinite(P1_closed)
    rho = K2 / K0
    r = u2 / u0
    absP4 = np.maximum(np.abs(P4), 1e-12)
    vmax = np.minimum(0.5 * np.pi, np.pi / absP4) * (1 - 1e-9)
    s = np.linspace(1e-6, 1.0, 200)[None, :]
    grid = s * _col(vmax)

    def h(v: _F) -> _F:
        P4e, re, rr = (x[:, None] if v.ndim == 2 else x for x in (P4, rho, r))
        return np.sin(P4e * np.arctan(rr * np.tan(v))) / np.sin(P4e * v) - re

    v, ok_root = _grid_root(h, grid)
    P2_root = u0 / np.tan(v)
    P1_root = K0 / (ref.fz0p * np.sin(P4 * v) * LKY)
    two = P4 == 2.0
    P1 = np.where(two, P1_closed, P1_root)
    P2 = np.where(two, P2_closed, P2_root)
    ok = np.where(two, ok_closed, ok_root) & np.isfinite(P1) & np.isfinite(P2)
    return P1, P2, ok


def _scaling_ok(feas: _Feasibility, active: _F, p: Mapping[str, _F], names: Sequence[str],
                block: str) -> None:  # fmt: skip
    for n in names:
        v = p[n]
        feas.fail(active & ~(np.isfinite(v) & (v != 0)), lambda i, n=n: (
            f"base scaling factor {n} = 0 cannot carry the {block} CVs"))  # fmt: skip


def _inv_lateral(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    _scaling_ok(feas, active, p, ("LKY", "LMUY", "LCY", "LEY", "LHY", "LVY"), "lateral")
    kb = _kya(p, ref, ref.F0)
    sgnK = np.where(kb > 0, 1.0, -1.0)  # ISO-W (Kya < 0) unless the base says otherwise
    K0 = sgnK * t["ky_nom"]
    K2 = K0 * t["ky_load_ratio"]
    feas.fail(active & ~(t["ky_nom"] > 0), lambda i: f"ky_nom={_fmt(t['ky_nom'][i])} <= 0")
    P1, P2, okk = _pky_two_loads(K0, K2, ref, p["PKY4"], p["LKY"])
    feas.fail(active & ~okk, lambda i: (
        f"ky_load_ratio={_fmt(t['ky_load_ratio'][i])} is not reachable with "
        f"PKY4={_fmt(p['PKY4'][i])} (needs PKY2 <= 0)"))  # fmt: skip
    keys = {"mu": "mu_y_nom", "peak": "alpha_peak_norm", "asym": "alpha_peak_asym_nom",
            "pasym": "fy_peak_asym_nom", "limit": "fy_limit_ratio_nom", "offset": "fy_offset_nom",
            "mu_ratio": "mu_y_load_ratio", "peak_ratio": "alpha_peak_load_ratio"}  # fmt: skip
    lv = p["LVY"] * p["LMUY"]
    dSH = p["PHY2"] * (ref.dfz2 - ref.dfz0) * p["LHY"]
    sv2_c = ref.F2 * p["PVY2"] * (ref.dfz2 - ref.dfz0) * lv
    s = _solve_pure(t, keys, ref.F0, ref.F2, K0, K2, None, +1, dSH,
                    ref.F2 / ref.F0, sv2_c, feas, active, "Fy", p["PCY1"] * p["LCY"])  # fmt: skip
    sgnD = _sgn1(p["PDY1"] + p["PDY2"] * ref.dfz0)
    m0 = sgnD * s.d0 / (ref.F0 * p["LMUY"])
    m2 = sgnD * s.d2 / (ref.F2 * p["LMUY"])
    PDY1, PDY2 = _two_load_linear(m0, m2, ref.dfz0, ref.dfz2)
    PEY1, PEY2 = _two_load_linear(s.E0 / p["LEY"], s.E02 / p["LEY"], ref.dfz0, ref.dfz2)
    new = {
        "PKY1": P1, "PKY2": P2, "PDY1": PDY1, "PDY2": PDY2, "PCY1": s.C / p["LCY"],
        "PEY1": PEY1, "PEY2": PEY2, "PEY3": s.P3,
        "PHY1": s.SH / p["LHY"] - p["PHY2"] * ref.dfz0,
        "PVY1": s.SV / (ref.F0 * lv) - p["PVY2"] * ref.dfz0,
    }  # fmt: skip
    _write(p, new, feas, active)


def _inv_longitudinal(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    _scaling_ok(feas, active, p, ("LKX", "LMUX", "LCX", "LEX", "LHX", "LVX"), "longitudinal")
    sgnK = _sgn1(_longitudinal(p, ref, ref.F0).K)
    K0 = sgnK * t["kx_nom"]
    K2 = K0 * t["kx_load_ratio"]
    feas.fail(active & ~(t["kx_nom"] > 0), lambda i: f"kx_nom={_fmt(t['kx_nom'][i])} <= 0")
    keys = {"mu": "mu_x_nom", "peak": "kappa_peak_norm", "asym": "kappa_peak_asym_nom",
            "pasym": "fx_peak_asym_nom", "limit": "fx_limit_ratio_nom", "offset": "fx_offset_nom",
            "mu_ratio": "mu_x_load_ratio", "peak_ratio": "kappa_peak_load_ratio"}  # fmt: skip
    lv = p["LVX"] * p["LMUX"]
    dSH = p["PHX2"] * (ref.dfz2 - ref.dfz0) * p["LHX"]
    sv2_c = ref.F2 * p["PVX2"] * (ref.dfz2 - ref.dfz0) * lv
    s = _solve_pure(t, keys, ref.F0, ref.F2, K0, K2, cat.KAPPA_LIMIT, -1, dSH,
                    ref.F2 / ref.F0, sv2_c, feas, active, "Fx", p["PCX1"] * p["LCX"])  # fmt: skip
    ex0, ex2 = np.exp(p["PKX3"] * ref.dfz0), np.exp(p["PKX3"] * ref.dfz2)
    PKX1, PKX2 = _two_load_linear(K0 / (ref.F0 * ex0 * p["LKX"]), K2 / (ref.F2 * ex2 * p["LKX"]),
                                  ref.dfz0, ref.dfz2)  # fmt: skip
    sgnD = _sgn1(p["PDX1"] + p["PDX2"] * ref.dfz0)
    m0 = sgnD * s.d0 / (ref.F0 * p["LMUX"])
    m2 = sgnD * s.d2 / (ref.F2 * p["LMUX"])
    PDX1, PDX2 = _two_load_linear(m0, m2, ref.dfz0, ref.dfz2)
    e0 = s.E0 / p["LEX"] - p["PEX3"] * ref.dfz0**2
    e2 = s.E02 / p["LEX"] - p["PEX3"] * ref.dfz2**2
    PEX1, PEX2 = _two_load_linear(e0, e2, ref.dfz0, ref.dfz2)
    new = {
        "PKX1": PKX1, "PKX2": PKX2, "PDX1": PDX1, "PDX2": PDX2, "PCX1": s.C / p["LCX"],
        "PEX1": PEX1, "PEX2": PEX2, "PEX4": s.P3,
        "PHX1": s.SH / p["LHX"] - p["PHX2"] * ref.dfz0,
        "PVX1": s.SV / (ref.F0 * lv) - p["PVX2"] * ref.dfz0,
    }  # fmt: skip
    _write(p, new, feas, active)


class _Work(dict):
    """Working parameter dict (name -> (B,) array) that remembers the base values."""

    base: Mapping[str, _F]


#: Relative difference below which a recomputed coefficient keeps the base value bit for bit
#: (round-off of an unchanged CV; keeps untouched coefficients identical to the base).
_SNAP_RTOL = 1e-9


def _write(p: dict[str, _F], new: Mapping[str, _F], feas: _Feasibility, active: _F) -> None:
    """Write ``new`` coefficients into ``p`` for active rows; NaN/inf marks a row infeasible.

    Values that differ from the base tire's only by round-off are snapped to the base value.
    """
    finite = np.ones(np.shape(feas.ok), dtype=bool)
    for k, v in new.items():
        v = np.broadcast_to(np.asarray(v, dtype=float), feas.ok.shape)
        bad = ~np.isfinite(v)
        feas.fail(active & bad, lambda i, k=k: f"{k} would not be finite")
        finite &= ~bad
    use = active & feas.ok & finite
    base = getattr(p, "base", None)
    for k, v in new.items():
        v = np.broadcast_to(np.asarray(v, dtype=float), feas.ok.shape)
        if base is not None and k in base:
            b0 = base[k]
            v = np.where(np.abs(v - b0) <= _SNAP_RTOL * np.abs(b0), b0, v)
        p[k] = np.where(use, v, p[k])


# ======================================================================= inverse: combined slip
def _solve_weights(
    s1: float, s2: float, G1: _F, G2: _F, E: _F, SH: _F, symmetric: bool
) -> tuple[_F, _F, _F]:
    """``(B, C, ok)`` of a combined-slip weight (eqs. 4.E51-4.E65).

    ``W(s) = cos(C atan(phi(B(s+SH), E))) / cos(C atan(phi(B SH, E)))``.

    Solves ``W(s_i) = G_i`` (or, with ``symmetric``, ``(W(s_i) + W(-s_i))/2 = G_i``)
    by nested bracketed roots: for trial ``B`` the shape factor ``C`` follows from
    the first level (the weight falls monotonically with C up to the first zero
    of the cosine), then ``B`` is found from the second level on a logarithmic
    grid. ``G1 = G2 = 1`` (no loss) gives ``C = 0``.
    """

    def w(Bv: _F, c: _F, e: _F, sh: _F, s: float) -> _F:
        if symmetric:
            return 0.5 * (_weight(Bv, c, e, sh, s) + _weight(Bv, c, e, sh, -s))
        return _weight(Bv, c, e, sh, s)

    def c_of_b(Bv: _F) -> _F:
        ex = (slice(None),) + (None,) * (Bv.ndim - 1)
        e, sh, g1 = E[ex], SH[ex], G1[ex]
        th = np.abs(np.arctan(phi(Bv * (s1 + sh), e)))
        if symmetric:
            th = np.maximum(th, np.abs(np.arctan(phi(Bv * (-s1 + sh), e))))
        cmax = 0.5 * np.pi / np.maximum(th, 1e-300) * (1 - 1e-12)
        c, _ok = bracketed_root(lambda c: w(Bv, c, e, sh, s1) - g1, np.zeros(Bv.shape), cmax)
        return c

    def h(Bv: _F) -> _F:
        ex = (slice(None),) + (None,) * (Bv.ndim - 1)
        return w(Bv, c_of_b(Bv), E[ex], SH[ex], s2) - G2[ex]

    grid = np.broadcast_to(np.logspace(-2, 3, 120)[None, :], (G1.shape[0], 120))
    Bv, ok = _grid_root(h, grid)
    C = c_of_b(np.where(ok, Bv, 1.0))
    none = (np.abs(G1 - 1) < 1e-14) & (np.abs(G2 - 1) < 1e-14)
    ok = (ok & np.isfinite(C) & (C > 0)) | none
    return np.where(none, np.nan, Bv), np.where(none, 0.0, C), ok


def _inv_combined(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    lat0 = _lateral(p, ref, ref.F0)
    fy0 = _curve(lat0, np.full(np.shape(lat0.K), cat.COMBINED_ALPHA))
    k1, k2 = cat.COMBINED_KAPPAS
    _b, _c, Eyk, SHyk = _gyk_coeffs(p, ref)
    B, C, ok = _solve_weights(k1, k2, 1 - t["fy_kappa_loss_1"], 1 - t["fy_kappa_loss_2"],
                              Eyk, SHyk, symmetric=True)  # fmt: skip
    feas.fail(active & ~ok, lambda i: (
        f"fy_kappa_loss_1={_fmt(t['fy_kappa_loss_1'][i])}, fy_kappa_loss_2="
        f"{_fmt(t['fy_kappa_loss_2'][i])} cannot be realised by Gyk (needs RCY1 <= 0 or "
        "RBY1 <= 0)"))  # fmt: skip
    fac = p["LYKA"] / np.sqrt(1 + (p["RBY2"] * (cat.COMBINED_ALPHA - p["RBY3"])) ** 2)
    RBY1 = np.where(np.isnan(B), p["RBY1"], B / fac)
    _write(p, {"RBY1": RBY1, "RCY1": C}, feas, active)
    # kappa-induced side force (odd part) -> RVY1, linear
    Byk, Cyk, Eyk, SHyk = _gyk_coeffs(p, ref)
    dG = 0.5 * (_weight(Byk, Cyk, Eyk, SHyk, k2) - _weight(Byk, Cyk, Eyk, SHyk, -k2))
    unit = _svyk({**p, "RVY1": np.ones_like(p["RVY1"]), "RVY2": np.zeros_like(p["RVY2"])},
                 ref, lat0, k2)  # fmt: skip
    need = t["fy_kappa_induced"] - dG * fy0
    none = (unit == 0) & (np.abs(need) <= 1e-9 * np.maximum(np.abs(fy0), 1.0))
    RVY1 = np.where(none, p["RVY1"], _safe_div(need, unit) - p["RVY2"] * ref.dfz0)
    feas.fail(active & ~np.isfinite(RVY1), lambda i: (
        "fy_kappa_induced needs RVY5, RVY6, LVYKA != 0 in the base"))  # fmt: skip
    _write(p, {"RVY1": RVY1}, feas, active)
    a1, a2 = cat.COMBINED_ALPHAS
    _b, _c, Exa, SHxa = _gxa_coeffs(p, ref)
    B, C, ok = _solve_weights(a1, a2, 1 - t["fx_alpha_loss_1"], 1 - t["fx_alpha_loss_2"],
                              Exa, SHxa, symmetric=False)  # fmt: skip
    feas.fail(active & ~ok, lambda i: (
        f"fx_alpha_loss_1={_fmt(t['fx_alpha_loss_1'][i])}, fx_alpha_loss_2="
        f"{_fmt(t['fx_alpha_loss_2'][i])} cannot be realised by Gxa (needs RCX1 <= 0 or "
        "RBX1 <= 0)"))  # fmt: skip
    fac = p["LXAL"] / np.sqrt(1 + (p["RBX2"] * cat.COMBINED_KAPPA) ** 2)
    RBX1 = np.where(np.isnan(B), p["RBX1"], B / fac)
    _write(p, {"RBX1": RBX1, "RCX1": C}, feas, active)


# ======================================================================= inverse: aligning torque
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
        Fy = _curve(m.lat, zz)
        ca = _cos_alpha_prime(zz, _col(m.V))
        self.tau_num = N / (Fy * ca * _col(m.LFZO))  # T(alpha_z) * Dt at the sign changes
        self.ca0 = _cos_alpha_prime(np.zeros_like(t0), m.V)
        self.scale = t0 * np.abs(m.lat.K)

    def take(self, idx: np.ndarray) -> _TrailProblem:
        return _TrailProblem(_take(self.m, idx), self.t0[idx], self.z_pos[idx], self.z_neg[idx],
                             self.m_pos[idx], self.a_tmax[idx])  # fmt: skip

    def _curvature(self, Bt: _F, Ct: _F, SHt: _F, Dt: _F) -> tuple[_F, _F, _F]:
        at = np.stack([self.z_pos + SHt, -self.z_neg + SHt], axis=1)
        u = _col(Bt) * at
        w = (2 / np.pi) * np.arctan(_col(Bt * Ct) * at)
        T = self.tau_num / _col(Dt)
        with np.errstate(invalid="ignore"):
            ang = np.arccos(T) / _col(Ct)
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
        for _ in range(6):
            P, Q, ok = self._curvature(Bt, Ct, SHt, Dt)
            m.Pt, m.Qt, m.Dt = P, Q, Dt

            def slope_of(sh: _F, m=m) -> _F:
                m.SHt = sh
                return _trail_slope(m, self.a_tmax)

            SHt, ok_s = bracketed_root(slope_of, SHt - win, SHt + win)
            ok &= ok_s
            SHt = np.where(ok_s, SHt, -self.a_tmax)
            m.SHt = SHt
            win = np.minimum(win, 1e-3)
            E0 = np.minimum(P + Q * (2 / np.pi) * np.arctan(Bt * Ct * SHt), 1.0)
            T0 = np.cos(Ct * np.arctan(phi(Bt * SHt, E0)))
            Dt = self.t0 / (T0 * self.ca0 * m.LFZO)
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
        h = MZ_DIFF_STEP
        a = np.stack([sub.m_pos + h, sub.m_pos - h], axis=1)
        Mz = _mz_parts(m, a)[0] * (-_col(m.sigma))
        r = (Mz[:, 0] - Mz[:, 1]) / (2 * h) / sub.scale
        return np.where(ok, r, np.nan).reshape(shape)


#: Grid of log(Bt) on which the Mz-peak condition is bracketed (Bt from 0.5 to 500).
_LOG_BT_GRID = np.log(np.geomspace(0.5, 500.0, 61))


def _inv_aligning(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    _scaling_ok(feas, active, p, ("LTR", "LKY", "LMUY", "LRES", "LS", "LFZO"), "aligning")
    lat0, lon0 = _lateral(p, ref, ref.F0), _longitudinal(p, ref, ref.F0)
    m = _mz_context(p, ref, lat0, lon0)
    dfz0 = ref.dfz0
    # lever arm s -> SSZ1 (closed form)
    fy_at0 = _curve(lat0, np.zeros(np.shape(lat0.K)))
    SSZ1 = t["mz_fx_lever_nom"] / (ref.R0 * p["LS"]) - p["SSZ2"] * fy_at0 / ref.F0
    # residual torque shape Br -> QBZ9, peak Dr -> QDZ6 (closed form)
    q = t["mzr_decay_nom"] / np.cos(cat.ALPHA_MZR_REF)
    x_r, x0 = cat.ALPHA_MZR_REF + m.SHf, m.SHf
    Br2 = _safe_div(1 - q**2, q**2 * x_r**2 - x0**2)
    okb = (Br2 >= 0) & np.isfinite(Br2)
    feas.fail(active & ~okb, lambda i: (
        f"mzr_decay_nom={_fmt(t['mzr_decay_nom'][i])} exceeds cos(3 deg): the residual torque "
        "cannot grow with slip angle"))  # fmt: skip
    Br = np.where(m.Br < 0, -1.0, 1.0) * np.sqrt(np.where(okb, Br2, 0.0))
    QBZ9 = (Br - p["QBZ10"] * lat0.B * lat0.C) * p["LMUY"] / p["LKY"]
    Dr0 = t["mz_residual_nom"] / np.cos(np.arctan(Br * m.SHf))
    QDZ6 = Dr0 / (ref.F0 * ref.R0 * p["LRES"] * p["LMUY"] * np.sign(ref.V)) - p["QDZ7"] * dfz0
    m.SSZ1, m.Br, m.Dr0 = SSZ1, Br, Dr0
    # trail shape: Ct from its CV, Bt from the Mz-peak condition (1-D root); Dt, Et0, QEZ4,
    # SHt in closed form / inner 1-D roots
    a_lin = _mu_y_max(p, ref) * ref.F0 / np.abs(lat0.K)
    z_mean = t["alpha_mz_zero_nom"] * a_lin
    az, a_tm = t["alpha_mz_zero_asym"], t["alpha_trail_max_nom"]
    z_pos = z_mean * (1 - az) + a_tm
    z_neg = z_mean * (1 + az) - a_tm
    m_pos = t["alpha_mz_peak_ratio"] * a_lin
    rev = t["trail_reversal_nom"]
    okr = (rev > -1) & (rev < 0)
    feas.fail(
        active & ~okr,
        lambda i: f"trail_reversal_nom={_fmt(rev[i])} is outside (-1, 0) (Ct outside (1, 2))",
    )
    Ct = np.where(okr, (2 / np.pi) * np.arccos(np.clip(rev, -1, 0)), 1.5)
    prob = _TrailProblem(m, t["trail_nom"], z_pos, z_neg, m_pos, a_tm)
    b = np.shape(z_pos)[0]
    grid = np.broadcast_to(_LOG_BT_GRID, (b, _LOG_BT_GRID.size))
    log_bt, okb = _grid_root(lambda x: prob.slope(x, Ct), grid)
    feas.fail(active & ~okb, lambda i: (
        "aligning-torque shape not realisable with Bt > 0, Et <= 1: trail_nom="
        f"{_fmt(t['trail_nom'][i])}, alpha_mz_zero_nom={_fmt(t['alpha_mz_zero_nom'][i])}, "
        f"alpha_mz_peak_ratio={_fmt(t['alpha_mz_peak_ratio'][i])}, trail_reversal_nom="
        f"{_fmt(rev[i])}"))  # fmt: skip
    base_bt = np.where(m.Bt > 0, m.Bt, 10.0)
    Bt = np.where(okb, np.exp(np.where(okb, log_bt, 0.0)), base_bt)
    Dt, P, Q, SHt, okc = prob.closed(Bt, Ct)
    feas.fail(active & ~okc, lambda i: "aligning-torque closed-form step failed")
    feas.fail(active & ~(np.abs(P) > 1e-300) & (np.abs(Q) > 0), lambda i: (
        "alpha_mz_zero_asym needs QEZ4 -> inf (mean trail curvature 0)"))  # fmt: skip
    QEZ4 = np.where(np.abs(P) > 1e-300, _safe_div(Q, P), 0.0)
    # trail at the second load -> QDZ1, QDZ2
    dfz2 = ref.dfz2
    QBZ1 = Bt * p["LMUY"] / p["LKY"] - p["QBZ2"] * dfz0 - p["QBZ3"] * dfz0**2
    QEZ1 = P - p["QEZ2"] * dfz0 - p["QEZ3"] * dfz0**2
    QHZ1 = SHt - p["QHZ2"] * dfz0
    Bt2 = (QBZ1 + p["QBZ2"] * dfz2 + p["QBZ3"] * dfz2**2) * p["LKY"] / p["LMUY"]
    SHt2 = QHZ1 + p["QHZ2"] * dfz2
    Pt2 = QEZ1 + p["QEZ2"] * dfz2 + p["QEZ3"] * dfz2**2
    Et2 = np.minimum(Pt2 * (1 + QEZ4 * (2 / np.pi) * np.arctan(Bt2 * Ct * SHt2)), 1.0)
    T2 = np.cos(Ct * np.arctan(phi(Bt2 * SHt2, Et2)))
    t2 = t["trail_nom"] * t["trail_load_ratio"]
    Dt2 = t2 / (T2 * prob.ca0 * p["LFZO"])
    k = ref.R0 / ref.fz0p * p["LTR"]
    QDZ1, QDZ2 = _two_load_linear(Dt / (ref.F0 * k), Dt2 / (ref.F2 * k), dfz0, dfz2)
    new = {"SSZ1": SSZ1, "QBZ9": QBZ9, "QDZ6": QDZ6, "QBZ1": QBZ1, "QCZ1": Ct, "QEZ1": QEZ1,
           "QEZ4": QEZ4, "QHZ1": QHZ1, "QDZ1": QDZ1, "QDZ2": QDZ2}  # fmt: skip
    _write(p, new, feas, active)


# ============================================================================ inverse: the rest
def _inv_camber(
    p: dict[str, _F],
    ref: _Ref,
    t: Mapping[str, _F],
    feas: _Feasibility,
    active: _F,
    version: str,
) -> None:
    _scaling_ok(feas, active, p, ("LKYC", "LKZC"), "camber")
    base_k = _camber_stiffness(p, ref, ref.F0, version)
    k0 = np.where(base_k > 0, 1.0, -1.0) * t["camber_stiffness_nom"]
    k2 = k0 * t["camber_stiffness_load_ratio"]
    new: dict[str, _F] = {}
    if version == "5.2":
        # LKYC (PHY3 Kya + F (PVY3 + PVY4 dfz) LMUY) = K at both loads: linear in PHY3, PVY4
        r0 = k0 / p["LKYC"] - ref.F0 * p["PVY3"] * p["LMUY"]
        r2 = k2 / p["LKYC"] - ref.F2 * p["PVY3"] * p["LMUY"]
        a0, a2 = _kya(p, ref, ref.F0), _kya(p, ref, ref.F2)
        c0, c2 = ref.F0 * ref.dfz0 * p["LMUY"], ref.F2 * ref.dfz2 * p["LMUY"]
        det = a0 * c2 - a2 * c0
        new["PHY3"] = _safe_div(r0 * c2 - r2 * c0, det)
        new["PVY4"] = _safe_div(a0 * r2 - a2 * r0, det)
    else:
        new["PKY6"], new["PKY7"] = _two_load_linear(
            k0 / (ref.F0 * p["LKYC"]), k2 / (ref.F2 * p["LKYC"]), ref.dfz0, ref.dfz2
        )
    g = cat.GAMMA_REF
    new["PDY3"] = -t["mu_y_camber_change"] / g**2
    s0 = np.sin(p["PKY4"] * np.arctan((ref.F0 / ref.fz0p) / p["PKY2"]))
    sg = np.sin(p["PKY4"] * np.arctan((ref.F0 / ref.fz0p) / (p["PKY2"] + p["PKY5"] * g**2)))
    new["PKY3"] = (1 - (1 + t["ky_camber_change"]) * _safe_div(s0, sg)) / g
    _write(p, new, feas, active)
    # camber aligning-torque secant: linear in QDZ8 (it only scales a term of Dr)
    Fz0 = ref.F0
    fac = Fz0 * ref.R0 * p["LKZC"] * p["LMUY"]
    feas.fail(active & ~(np.abs(fac) > 0), lambda i: "camber_mz_stiffness needs LKZC != 0")
    pa = dict(p)
    pa["QDZ8"] = np.zeros_like(p["QDZ8"])
    y0 = _camber_mz_secant(MFParameterBatch(version, pa), ref)
    pa["QDZ8"] = np.ones_like(p["QDZ8"])
    y1 = _camber_mz_secant(MFParameterBatch(version, pa), ref)
    _write(p, {"QDZ8": _safe_div(t["camber_mz_stiffness"] - y0, y1 - y0)}, feas, active)


def _inv_vertical(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    cz, prog = t["cz_nom"], t["cz_progressivity"]
    S = (cz * ref.R0 / ref.F0) ** 2
    r = cat.SECOND_LOAD_FACTOR
    q2 = S * (1 - 1 / prog**2) / (4 * (1 - r))
    ok = (cz > 0) & (S - 4 * q2 >= 0)
    feas.fail(
        active & ~ok,
        lambda i: (
            f"cz_progressivity={_fmt(prog[i])} needs Q_FZ1^2 < 0 (at most sqrt(2)) or cz_nom <= 0"
        ),
    )
    _write(p, {"VERTICAL_STIFFNESS": cz, "Q_FZ2": q2}, feas, active)


def _inv_pressure(
    p: dict[str, _F], ref: _Ref, t: Mapping[str, _F], feas: _Feasibility, active: _F
) -> None:
    dpi = cat.PRESSURE_STEP
    lat0 = _lateral(p, ref, ref.F0)
    lon0 = _longitudinal(p, ref, ref.F0)
    new: dict[str, _F] = {}
    u = ref.F0 / ref.fz0p
    s0 = np.sin(p["PKY4"] * np.arctan(u / p["PKY2"]))
    sp = np.sin(p["PKY4"] * np.arctan(u / (p["PKY2"] * (1 + p["PPY2"] * dpi))))
    new["PPY1"] = ((1 + t["ky_pressure_change"]) * _safe_div(s0, sp) - 1) / dpi
    d, sv = np.abs(lat0.D), np.abs(lat0.SV)
    ratio = ((1 + t["mu_y_pressure_change"]) * (d + sv) - sv) / d
    new["PPY3"] = (ratio - 1 - p["PPY4"] * dpi**2) / dpi
    new["PPX1"] = (t["kx_pressure_change"] - p["PPX2"] * dpi**2) / dpi
    d, sv = np.abs(lon0.D), np.abs(lon0.SV)
    ratio = ((1 + t["mu_x_pressure_change"]) * (d + sv) - sv) / d
    new["PPX3"] = (ratio - 1 - p["PPX4"] * dpi**2) / dpi
    # tangent stiffness ratio c: q1^2 y^2 + 4 q2 y = c^2 S  (y = 1 + PFZ1 dpi)
    q1s, q2 = _vertical_q(p, ref)
    S = q1s + 4 * q2
    c2S = (1 + t["cz_pressure_change"]) ** 2 * S
    with np.errstate(invalid="ignore", divide="ignore"):
        y = np.where(q1s > 0, (-4 * q2 + np.sqrt(16 * q2**2 + 4 * q1s * c2S)) / (2 * q1s),
                     c2S / (4 * q2))  # fmt: skip
    feas.fail(
        active & ~(y > 0),
        lambda i: (
            f"cz_pressure_change={_fmt(t['cz_pressure_change'][i])} needs a negative stiffness"
        ),
    )
    new["PFZ1"] = (y - 1) / dpi
    new["PPZ1"] = -t["trail_pressure_change"] / dpi
    feas.fail(
        active & ~(t["c_rr_pressure_change"] > -1),
        lambda i: "c_rr_pressure_change <= -1 would make the rolling resistance vanish",
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        new["QSY8"] = np.log1p(t["c_rr_pressure_change"]) / math.log1p(dpi)
    _write(p, new, feas, active)


def _inv_relaxation(
    p: dict[str, _F],
    ref: _Ref,
    t: Mapping[str, _F],
    feas: _Feasibility,
    active: _F,
    version: str,
) -> None:
    sy0, sy2 = t["sigma_y_nom"], t["sigma_y_nom"] * t["sigma_y_load_ratio"]
    sx0, sx2 = t["sigma_x_nom"], t["sigma_x_nom"] * t["sigma_x_load_ratio"]
    feas.fail(active & ~((sy0 > 0) & (sx0 > 0) & (sy2 > 0) & (sx2 > 0)), lambda i: (
        "relaxation lengths must be positive"))  # fmt: skip
    new: dict[str, _F] = {}
    d0, d2 = ref.dfz0, ref.dfz2
    if version == "5.2":
        # sigma_y = PTY1 sin(2 atan(F/(PTY2 Fz0'))) R0 LFZO LSGAL; sin(2 atan x) = 2x/(1+x^2)
        k = ref.R0 * p["LFZO"] * p["LSGAL"]
        g0, g2 = ref.F0 / ref.fz0p, ref.F2 / ref.fz0p
        # y_i = sy_i/k = PTY1 2 (g_i/P2) / (1 + (g_i/P2)^2)
        #   -> g_i / y_i = (P2^2 + g_i^2) / (2 PTY1 P2), linear in g_i^2
        A0, A2 = g0 * k / sy0, g2 * k / sy2
        bb = (A0 - A2) / (g0**2 - g2**2)  # = 1/(2 PTY1 P2)
        aa = A0 - bb * g0**2  # = P2/(2 PTY1)
        with np.errstate(invalid="ignore"):
            P2 = np.sqrt(aa / bb)
        ok = (aa / bb > 0) & (aa > 0)
        feas.fail(active & ~ok, lambda i: (
            f"sigma_y_load_ratio={_fmt(t['sigma_y_load_ratio'][i])} is outside the MF 5.2 range "
            "(0.5, 2)"))  # fmt: skip
        new["PTY2"] = P2
        new["PTY1"] = P2 / (2 * aa)
        kx = p["LSGKP"] * ref.R0 / ref.F0
        v0 = sx0 / (kx * ref.F0 * np.exp(-p["PTX3"] * d0))
        v2 = sx2 / (kx * ref.F2 * np.exp(-p["PTX3"] * d2))
        new["PTX1"], new["PTX2"] = _two_load_linear(v0, v2, d0, d2)
    else:
        ky0, ky2 = np.abs(_kya(p, ref, ref.F0)), np.abs(_kya(p, ref, ref.F2))
        kx0 = np.abs(_longitudinal(p, ref, ref.F0).K)
        kx2 = np.abs(_longitudinal(p, ref, ref.F2).K)
        for stiff, c1, c2name, k0, k2, s0, s2 in (
            ("LATERAL_STIFFNESS", "PCFY1", "PCFY2", ky0, ky2, sy0, sy2),
            ("LONGITUDINAL_STIFFNESS", "PCFX1", "PCFX2", kx0, kx2, sx0, sx2),
        ):
            C0, C2 = k0 / s0, k2 / s2  # structural stiffness at both loads
            # C_i = L (1 + P2 d_i^2) + (L P1) d_i  -> linear in (L, L P1)
            q = p[c2name]
            a0, a2 = 1 + q * d0**2, 1 + q * d2**2
            det = a0 * d2 - a2 * d0
            L = _safe_div(C0 * d2 - C2 * d0, det)
            LP1 = _safe_div(a0 * C2 - a2 * C0, det)
            feas.fail(active & ~(L > 0), lambda i, stiff=stiff: f"{stiff} would be <= 0")
            new[stiff] = L
            new[c1] = _safe_div(LP1, L)
    _write(p, new, feas, active)


def _inv_rolling(
    p: dict[str, _F],
    ref: _Ref,
    t: Mapping[str, _F],
    feas: _Feasibility,
    active: _F,
    version: str,
) -> None:
    f0, fx0 = _c_rr_parts(p, ref, ref.F0, version)
    c1 = t["c_rr_nom"] / f0
    c2 = t["c_rr_nom"] * t["c_rr_speed_ratio"] / f0
    v2 = cat.SPEED_FACTOR
    # c_i/f = QSY1 + fx + QSY3 v_i + QSY4 v_i^4, v = 1 and v2
    Q3 = (c2 - c1 - p["QSY4"] * (v2**4 - 1)) / (v2 - 1)
    Q1 = c1 - fx0 - Q3 - p["QSY4"]
    new = {"QSY1": Q1, "QSY3": Q3}
    if version != "5.2":
        _f2, fx2 = _c_rr_parts(p, ref, ref.F2, version)
        base2 = Q1 + fx2 + Q3 + p["QSY4"]
        base0 = Q1 + fx0 + Q3 + p["QSY4"]
        # c(F2)/c(F0) = (base2/base0) (F0/F2) (Fz'(F2)/F0)^QSY7 (Fz' = F2 above FZMIN)
        with np.errstate(divide="ignore", invalid="ignore"):
            F2e = np.where(p["FZMIN"] > ref.F2, ref.F2 * (ref.F2 / p["FZMIN"]), ref.F2)
            y = t["c_rr_load_ratio"] * base0 / base2 * (ref.F2 / ref.F0)
            new["QSY7"] = np.log(y) / np.log(F2e / ref.F0)
        feas.fail(active & ~(y > 0), lambda i: "c_rr_load_ratio needs a negative coefficient")
    _write(p, new, feas, active)


# ============================================================================ neutral base
#: Neutral MF coefficient values of :func:`neutral_base`: no offsets, asymmetries,
#: pressure or camber effects beyond a generic camber stiffness, scaling factors 1,
#: and generic passenger-car shape coefficients (Pacejka 2012 Table 4.1 ranges /
#: MFeval 4.0 readTIR defaults rounded). Keys not listed take the MFeval defaults
#: of :data:`sim.tire.tir_defaults.MF_DEFAULTS`, except that every ``L*`` is 1.
NEUTRAL_COEFFICIENTS: Mapping[str, float] = {
    # longitudinal
    "PCX1": 1.6, "PDX1": 1.2, "PDX2": -0.1, "PDX3": 0.0, "PEX1": 0.0, "PEX2": 0.0,
    "PEX3": 0.0, "PEX4": 0.0, "PKX1": 20.0, "PKX2": 0.0, "PKX3": 0.0, "PHX1": 0.0,
    "PHX2": 0.0, "PVX1": 0.0, "PVX2": 0.0,
    # lateral
    "PCY1": 1.3, "PDY1": 1.0, "PDY2": -0.1, "PDY3": 0.0, "PEY1": -0.5, "PEY2": 0.0,
    "PEY3": 0.0, "PEY4": 0.0, "PEY5": 0.0, "PKY1": -15.0, "PKY2": 1.7, "PKY3": 0.0,
    "PKY4": 2.0, "PKY5": 0.0, "PKY6": -1.0, "PKY7": 0.0, "PHY1": 0.0, "PHY2": 0.0,
    "PHY3": 0.0, "PVY1": 0.0, "PVY2": 0.0, "PVY3": 0.0, "PVY4": 0.0,
    # pressure
    "PPX1": 0.0, "PPX2": 0.0, "PPX3": 0.0, "PPX4": 0.0, "PPY1": 0.0, "PPY2": 0.0,
    "PPY3": 0.0, "PPY4": 0.0, "PPY5": 0.0, "PPZ1": 0.0, "PPZ2": 0.0, "PFZ1": 0.0,
    "PPMX1": 0.0,
    # combined slip (no kappa-induced side force)
    "RBX1": 15.0, "RBX2": 10.0, "RBX3": 0.0, "RCX1": 1.0, "REX1": 0.0, "REX2": 0.0,
    "RHX1": 0.0, "RBY1": 10.0, "RBY2": 10.0, "RBY3": 0.0, "RBY4": 0.0, "RCY1": 1.0,
    "REY1": 0.0, "REY2": 0.0, "RHY1": 0.0, "RHY2": 0.0, "RVY1": 0.0, "RVY2": 0.0,
    "RVY3": 0.0, "RVY4": 20.0, "RVY5": 2.0, "RVY6": 10.0,
    # aligning torque
    "QBZ1": 10.0, "QBZ2": 0.0, "QBZ3": 0.0, "QBZ4": 0.0, "QBZ5": 0.0, "QBZ9": 10.0,
    "QBZ10": 0.0, "QCZ1": 1.2, "QDZ1": 0.1, "QDZ2": 0.0, "QDZ3": 0.0, "QDZ4": 0.0,
    "QDZ6": 0.0, "QDZ7": 0.0, "QDZ8": -0.05, "QDZ9": 0.0, "QDZ10": 0.0, "QDZ11": 0.0,
    "QEZ1": -1.0, "QEZ2": 0.0, "QEZ3": 0.0, "QEZ4": 0.0, "QEZ5": 0.0, "QHZ1": 0.0,
    "QHZ2": 0.0, "QHZ3": 0.0, "QHZ4": 0.0, "SSZ1": 0.0, "SSZ2": 0.0, "SSZ3": 0.0,
    "SSZ4": 0.0,
    # overturning, rolling resistance
    "QSX1": 0.0, "QSX2": 0.0, "QSX3": 0.0, "QSX12": 0.0, "QSX13": 0.0, "QSX14": 0.0,
    "QSY1": 0.01, "QSY2": 0.0, "QSY3": 0.0, "QSY4": 0.0, "QSY5": 0.0, "QSY6": 0.0,
    "QSY7": 1.0, "QSY8": 0.0,
    # vertical and structural
    "VERTICAL_STIFFNESS": 200000.0, "Q_FZ2": 1e-4, "Q_V1": 0.0, "Q_V2": 0.0,
    "Q_FCX": 0.0, "Q_FCY": 0.0, "Q_RE0": 1.0, "LONGITUDINAL_STIFFNESS": 300000.0,
    "LATERAL_STIFFNESS": 100000.0, "PCFX1": 0.0, "PCFX2": 0.0, "PCFX3": 0.0,
    "PCFY1": 0.0, "PCFY2": 0.0, "PCFY3": 0.0,
    # MF 5.2 relaxation (sigma_kappa = 0.8 R0 at FNOMIN, sigma_alpha max 1.5 R0 at 2 FNOMIN)
    "PTX1": 0.8, "PTX2": 0.0, "PTX3": 0.0, "PTY1": 1.5, "PTY2": 2.0,
}  # fmt: skip

#: Keys copied from the ``like`` tire by :func:`neutral_base` (they are not MF coefficients).
NEUTRAL_COPIED_KEYS: tuple[str, ...] = (
    "FITTYP", "FNOMIN", "UNLOADED_RADIUS", "WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH",
    "LONGVL", "VXLOW", "INFLPRES", "NOMPRES", "FZMIN", "FZMAX", "ALPMIN", "ALPMAX", "KPUMIN",
    "KPUMAX", "CAMMIN", "CAMMAX", "PRESMIN", "PRESMAX", "MASS", "IXX", "IYY", "BELT_MASS",
    "BELT_IXX", "BELT_IYY", "GRAVITY", "BOTTOM_OFFST", "BOTTOM_STIFF",
)  # fmt: skip


def neutral_base(like: Mapping[str, float] | MFParameterBatch) -> MFParameterBatch:
    """A neutral base tire with the dimensions, loads, speeds, pressures and version of ``like``.

    Every MF coefficient is set to the documented neutral value
    (:data:`NEUTRAL_COEFFICIENTS`, else the MFeval default), all scaling factors
    to 1; the keys :data:`NEUTRAL_COPIED_KEYS` (geometry, FNOMIN, LONGVL/VXLOW,
    pressures, validity ranges, inertia) and any key ``like`` has that is not an
    MF coefficient are copied. The result has as many tires as ``like``.
    """
    from sim.tire.tir_defaults import MF_DEFAULTS

    batch = like if isinstance(like, MFParameterBatch) else MFParameterBatch.from_dict(like)
    b = batch.size
    values: dict[str, np.ndarray] = {}
    for k, v in MF_DEFAULTS.items():
        values[k] = np.full(b, float(v))
    for k in values:
        if (
            k.startswith("L")
            and k[1:].isupper()
            and k not in ("LONGVL", "LATERAL_STIFFNESS", "LONGITUDINAL_STIFFNESS")
        ):
            values[k] = np.ones(b)  # fmt: skip
    for k, v in NEUTRAL_COEFFICIENTS.items():
        values[k] = np.full(b, float(v))
    for k, v in batch.values.items():
        if k in NEUTRAL_COPIED_KEYS or k not in values:
            values[k] = np.array(v, dtype=float)
    return MFParameterBatch(batch.version, values)


# ============================================================================ main entry
def _as_batch(base: MFParameterBatch | Mapping[str, float]) -> MFParameterBatch:
    if isinstance(base, MFParameterBatch):
        return base
    return MFParameterBatch.from_dict(base)


def _check_cvs(cvs: np.ndarray | Sequence, names: tuple[str, ...]) -> np.ndarray:
    X = np.asarray(cvs, dtype=float)
    if X.ndim == 1:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != len(names):
        raise ValueError(f"cvs must have shape (B, {len(names)}) for the given names, got "
                         f"{np.shape(cvs)}")  # fmt: skip
    bad = ~np.isfinite(X)
    if bad.any():
        row, col = (int(v[0]) for v in np.nonzero(bad))
        raise ValueError(
            f"characteristic value {names[col]!r} is not finite ({X[row, col]}) in row {row}"
        )
    return X


def _verify_tolerance(name: str, target: _F) -> _F:
    cv = cat.get_cv(name)
    return VERIFY_RTOL * np.maximum(np.abs(target), 0.1 * (cv.ub - cv.lb))


def cv_to_mf(
    cvs: np.ndarray,
    base: MFParameterBatch | Mapping[str, float],
    names: Sequence[str] | None = None,
    *,
    verify: bool = True,
) -> TranslationResult:
    """MF parameter sets realising CV vectors on top of a base tire.

    Parameters
    ----------
    cvs:
        ``(B, n)`` CV values in catalogue (SI) units, column ``j`` = ``names[j]``;
        a 1-D vector is one individual.
    base:
        The base tire: a batch of 1 (broadcast to ``B``), a batch of ``B``, or a
        parameter dict (one tire, needs ``FITTYP``).
    names:
        The CVs the columns hold; default every CV realisable in the base's
        version. CVs not given keep the base tire's values.
    verify:
        Read the CVs of every feasible result back with :func:`mf_to_cv` and
        declare mismatches (> ``VERIFY_RTOL``) infeasible.

    Returns
    -------
    TranslationResult
        ``params`` (finite everywhere; the base's values for infeasible rows),
        ``feasible`` and ``reasons``.

    Raises
    ------
    ValueError
        For an unknown/duplicate/unrealisable CV name, a shape mismatch, or a
        NaN/inf CV value (naming the CV and the row).
    """
    base_b = _as_batch(base)
    version = base_b.version
    names = _check_names(names, version)
    X = _check_cvs(cvs, names)
    b = X.shape[0]
    if base_b.size == 1:
        base_cv = _forward({k: np.asarray(v, dtype=float) for k, v in base_b.values.items()},
                           version, [n for n, _c, _d in _BLOCKS], base_b)  # fmt: skip
        base_cv = {k: np.repeat(v, b) for k, v in base_cv.items()}
        base_b = base_b.take(np.zeros(b, dtype=int))
    elif base_b.size == b:
        base_cv = _forward({k: np.asarray(v, dtype=float) for k, v in base_b.values.items()},
                           version, [n for n, _c, _d in _BLOCKS], base_b)  # fmt: skip
    else:
        raise ValueError(f"base has {base_b.size} tires, cvs has {b} rows")
    targets = dict(base_cv)
    for j, n in enumerate(names):
        targets[n] = X[:, j]
    selected = set(names)
    p = _Work({k: np.array(v, dtype=float) for k, v in base_b.values.items()})
    p.base = {k: np.asarray(v, dtype=float) for k, v in base_b.values.items()}
    feas = _Feasibility(b)
    ref = _Ref(p)
    dirty: dict[str, bool] = {}
    recomputed: dict[str, np.ndarray] = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for blk, blk_names, _deps in _BLOCKS:
            own = [n for n in blk_names if cat.get_cv(n).realisable(version)]
            d = any(n in selected for n in own) or any(dirty[x] for x in _block_deps(blk, version))
            dirty[blk] = d
            if not d or not own:
                continue
            nan_inherited = np.zeros(b, dtype=bool)
            for n in own:
                if n not in selected:
                    nan_inherited |= ~np.isfinite(targets[n])
            active = ~nan_inherited
            recomputed[blk] = active
            t = {n: np.where(active, targets[n], 0.0) if n in targets else None for n in own}
            if blk == "lateral":
                _inv_lateral(p, ref, t, feas, active)
            elif blk == "longitudinal":
                _inv_longitudinal(p, ref, t, feas, active)
            elif blk == "combined":
                _inv_combined(p, ref, t, feas, active)
            elif blk == "aligning":
                _inv_aligning(p, ref, t, feas, active)
            elif blk == "camber":
                _inv_camber(p, ref, t, feas, active, version)
            elif blk == "vertical":
                _inv_vertical(p, ref, t, feas, active)
            elif blk == "pressure":
                _inv_pressure(p, ref, t, feas, active)
            elif blk == "relaxation":
                _inv_relaxation(p, ref, t, feas, active, version)
            elif blk == "rolling":
                _inv_rolling(p, ref, t, feas, active, version)
    if verify and recomputed:
        batch = MFParameterBatch(version, dict(p))
        block_names = {x: y for x, y, _ in _BLOCKS}
        check = [n for blk in recomputed for n in block_names[blk]
                 if cat.get_cv(n).realisable(version)]  # fmt: skip
        back = _forward(p, version, list(recomputed), batch)
        for n in check:
            active = recomputed[_BLOCK_OF[n]]
            tol = _verify_tolerance(n, targets[n])
            err = np.abs(back[n] - targets[n])
            bad = active & feas.ok & ~(err <= tol)
            feas.fail(bad, lambda i, n=n: (
                f"{n}: the MF parameter set reads back {_fmt(back[n][i])} instead of "
                f"{_fmt(targets[n][i])}"))  # fmt: skip
    ok = feas.ok
    values = {k: np.where(ok, v, base_b.values[k]) for k, v in dict(p).items()}
    return TranslationResult(MFParameterBatch(version, values), ok.copy(), feas.reasons(), names)
