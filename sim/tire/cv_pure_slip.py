"""Pure-slip force curves of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the Fy0/Fx0 Magic Formula coefficients of a parameter set at a given
load (gamma = 0, optional pressure step), the characteristics read off such a
curve (stiffness, peak, peak slips, asymmetries, limit ratio, offset) and the
description of the two pure-slip directions (:data:`PURE_FY`, :data:`PURE_FX`)
the forward and inverse lateral/longitudinal blocks share.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_common import EPS, Ref, safe_div, sgn1
from sim.tire.shape import magic_formula, peak_position

_F = np.ndarray


def kya(p: Mapping[str, _F], ref: Ref, F: _F, dpi: float = 0.0, gamma: float = 0.0) -> _F:
    """Cornering stiffness Kya [N/rad] (eq. 4.E25 with pressure, Besselink 2010)."""
    fz0p = ref.fz0p
    k = p["PKY1"] * fz0p * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * abs(gamma))
    arg = (F / fz0p) / ((p["PKY2"] + p["PKY5"] * gamma**2) * (1 + p["PPY2"] * dpi))
    return k * np.sin(p["PKY4"] * np.arctan(arg)) * p["LKY"]


def lateral(p: Mapping[str, _F], ref: Ref, F: _F, dpi: float = 0.0) -> SimpleNamespace:
    """Pure-slip Fy0 coefficients at load ``F``, gamma = 0 (eqs. 4.E19-4.E30)."""
    dfz = ref.dfz(F)
    E0 = p["PEY1"] + p["PEY2"] * dfz
    return _pure_coefficients(p, "Y", F, dfz, dpi, kya(p, ref, F, dpi), E0, p["PEY3"])


def longitudinal(p: Mapping[str, _F], ref: Ref, F: _F, dpi: float = 0.0) -> SimpleNamespace:
    """Pure-slip Fx0 coefficients at load ``F``, gamma = 0 (eqs. 4.E9-4.E18)."""
    dfz = ref.dfz(F)
    K = F * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz)
    K = K * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2) * p["LKX"]
    E0 = p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2
    return _pure_coefficients(p, "X", F, dfz, dpi, K, E0, p["PEX4"])


def _pure_coefficients(
    p: Mapping[str, _F], ax: str, F: _F, dfz: _F, dpi: float, K: _F, E0: _F, e_asym: _F
) -> SimpleNamespace:
    """The part of Fy0 (``ax = "Y"``) and Fx0 (``ax = "X"``) the two share.

    Peak factor, shape, stiffness factor, curvatures and shifts from PD?1/2,
    PP?3/4, PC?1, PH?1/2, PV?1/2 and their scaling factors, given the slip
    stiffness ``K``, the mean curvature ``E0`` and the curvature asymmetry
    coefficient ``e_asym`` (PEY3 / PEX4).
    """
    mu = p[f"PD{ax}1"] + p[f"PD{ax}2"] * dfz
    mu = mu * (1 + p[f"PP{ax}3"] * dpi + p[f"PP{ax}4"] * dpi**2) * p[f"LMU{ax}"]
    D = mu * F
    C = p[f"PC{ax}1"] * p[f"LC{ax}"]
    B = K / (C * D + EPS * sgn1(D))
    Ep = np.minimum(E0 * (1 - e_asym) * p[f"LE{ax}"], 1.0)
    En = np.minimum(E0 * (1 + e_asym) * p[f"LE{ax}"], 1.0)
    SH = (p[f"PH{ax}1"] + p[f"PH{ax}2"] * dfz) * p[f"LH{ax}"]
    SV = F * (p[f"PV{ax}1"] + p[f"PV{ax}2"] * dfz) * p[f"LV{ax}"] * p[f"LMU{ax}"]
    return SimpleNamespace(K=K, B=B, C=C, D=D, Ep=Ep, En=En, SH=SH, SV=SV, mu=mu, F=F)


def lateral_at_camber(
    p: Mapping[str, _F], ref: Ref, F: _F, gamma: float, version: str
) -> SimpleNamespace:
    """Pure-slip Fy0 coefficients at load ``F`` and camber ``gamma`` [rad], NOMPRES.

    :func:`lateral`'s curve with the kernel's camber terms (eqs. 4.E19-4.E30; MF 5.2's SHy
    with PHY3): Kya with PKY3 |gamma| and PKY5 gamma^2, the curvature
    ``E+- = E0 (1 + PEY5 gamma^2 -+ (PEY3 + PEY4 gamma)) LEY`` (clamped at 1), the peak
    factor with ``1 - PDY3 gamma^2`` and the camber thrust as the vertical shift ``SVyg``
    plus the horizontal shift ``(Kyg0 gamma - SVyg)/Kya`` (6.x) or ``PHY3 gamma LKYC``
    (5.2). ISO-W.
    """
    dfz = ref.dfz(F)
    K = kya(p, ref, F, gamma=gamma)
    a = 1 + p["PEY5"] * gamma**2  # E+- = (E0 a) (1 -+ q / a)
    q = p["PEY3"] + p["PEY4"] * gamma
    c = _pure_coefficients(p, "Y", F, dfz, 0.0, K, (p["PEY1"] + p["PEY2"] * dfz) * a, q / a)
    c.mu = c.mu * (1 - p["PDY3"] * gamma**2)
    c.D = c.mu * F
    c.B = K / (c.C * c.D + EPS * sgn1(c.D))
    svg = F * (p["PVY3"] + p["PVY4"] * dfz) * gamma * p["LKYC"] * p["LMUY"]
    if version == "5.2":
        c.SH = c.SH + p["PHY3"] * gamma * p["LKYC"]
    else:
        kyg0 = F * (p["PKY6"] + p["PKY7"] * dfz) * p["LKYC"]
        c.SH = c.SH + (kyg0 * gamma - svg) / (K + EPS * sgn1(K))
    c.SV = c.SV + svg
    return c


def curve(c: SimpleNamespace, x: _F) -> _F:
    """Pure-slip force ``D sin(C atan(phi(B(x+SH), E))) + SV`` at slip ``x`` ((B,) or (B, N))."""
    nd = np.ndim(x)

    def f(v: _F) -> _F:
        v = np.asarray(v, dtype=float)
        return v.reshape(v.shape + (1,) * (nd - 1)) if nd > 1 else v

    xs = x + f(c.SH)
    E = np.where(xs < 0, f(c.En), f(c.Ep))
    return magic_formula(xs, f(c.B), f(c.C), f(c.D), E) + f(c.SV)


def pure_characteristics(c: SimpleNamespace, x_lim: float | None, lim_side: int) -> dict[str, _F]:
    """Peak, peak slips, asymmetries, limit ratio and offset of a pure-slip curve.

    ``lim_side`` = +1: the limit ratio refers to the positive-slip extremum, -1
    to the negative one; ``x_lim = None`` puts the limit slip at
    ``ALPHA_LIMIT_FACTOR`` times the positive-slip peak slip. Sign-free:
    ``sigma = sign(K)``; the positive-slip
    extremum is ``sigma |D| + SV``.
    """
    sig = sgn1(c.K)
    b, d = np.abs(c.B), np.abs(c.D)
    xp = peak_position(b, c.C, c.Ep)
    xn = peak_position(b, c.C, c.En)
    a_pos = xp - c.SH
    a_neg = xn + c.SH
    f_pos = np.abs(sig * d + c.SV)
    f_neg = np.abs(-sig * d + c.SV)
    peak_f = np.where(np.isfinite(xp) & np.isfinite(xn), np.maximum(f_pos, f_neg), np.nan)
    xl = cat.ALPHA_LIMIT_FACTOR * a_pos if x_lim is None else np.broadcast_to(x_lim, np.shape(c.K))
    f_lim = curve(c, np.where(np.isfinite(xl), xl, 0.0))
    f_ref = sig * d + c.SV if lim_side > 0 else -sig * d + c.SV
    return {
        "k": np.abs(c.K),
        "mu": peak_f / c.F,
        "peak": 0.5 * (a_pos + a_neg),
        "asym": safe_div(a_neg - a_pos, a_neg + a_pos),
        "pasym": safe_div(f_pos - f_neg, f_pos + f_neg),
        "limit": safe_div(f_lim, f_ref),
        "offset": curve(c, np.zeros(np.shape(c.K))),
        "a_pos": a_pos,
        "a_neg": a_neg,
    }


def mu_y_max(p: Mapping[str, _F], ref: Ref) -> _F:
    """mu_y_nom of the tire (max|Fy|/Fz at FNOMIN)."""
    return pure_characteristics(lateral(p, ref, ref.F0), None, +1)["mu"]


@dataclass(frozen=True)
class PureDirection:
    """One pure-slip direction: coefficients, limit-slip convention and its ten CVs.

    ``cvs`` maps the roles ``k, mu, peak, asym, pasym, limit, offset, k_ratio,
    mu_ratio, peak_ratio`` to the CV names, and optionally ``pasym_load`` (the peak
    asymmetry at the second load minus at FNOMIN, which drives PV?2; without it PV?2 is
    the base's) and ``offset_load`` (the zero-slip force per unit load at the second
    load minus at FNOMIN, which drives PH?2; without it PH?2 is the base's).
    ``x_lim = None`` puts the limit slip at ``ALPHA_LIMIT_FACTOR`` times the positive
    peak slip; ``lim_side`` is the extremum the limit ratio refers to (see
    :func:`pure_characteristics`).
    """

    ax: str  # coefficient letter: "Y" (PDY1, PEY1, ...) or "X"
    block: str  # translation block name
    what: str  # force name in messages
    coefficients: Callable[..., SimpleNamespace]
    x_lim: float | None
    lim_side: int
    e_asym: str  # curvature asymmetry coefficient
    e_quad: str | None  # quadratic load term of the curvature, if any
    cvs: Mapping[str, str]


_ROLES = ("k", "mu", "peak", "asym", "pasym", "limit", "offset", "k_ratio", "mu_ratio",
          "peak_ratio")  # fmt: skip


def _by_role(*names: str, **optional: str) -> dict[str, str]:
    return dict(zip(_ROLES, names, strict=True)) | optional


#: The lateral pure-slip direction (Fy0 over alpha).
PURE_FY = PureDirection(
    ax="Y", block="lateral", what="Fy", coefficients=lateral, x_lim=None, lim_side=+1,
    e_asym="PEY3", e_quad=None,
    cvs=_by_role("ky_nom", "mu_y_nom", "alpha_peak_norm", "alpha_peak_asym_nom",
                 "fy_peak_asym_nom", "fy_limit_ratio_nom", "fy_offset_nom", "ky_load_ratio",
                 "mu_y_load_ratio", "alpha_peak_load_ratio", pasym_load="fy_peak_asym_load",
                 offset_load="fy_offset_load"),
)  # fmt: skip
#: The longitudinal pure-slip direction (Fx0 over kappa).
PURE_FX = PureDirection(
    ax="X", block="longitudinal", what="Fx", coefficients=longitudinal, x_lim=cat.KAPPA_LIMIT,
    lim_side=-1, e_asym="PEX4", e_quad="PEX3",
    cvs=_by_role("kx_nom", "mu_x_nom", "kappa_peak_norm", "kappa_peak_asym_nom",
                 "fx_peak_asym_nom", "fx_limit_ratio_nom", "fx_offset_nom", "kx_load_ratio",
                 "mu_x_load_ratio", "kappa_peak_load_ratio", pasym_load="fx_peak_asym_load"),
)  # fmt: skip
