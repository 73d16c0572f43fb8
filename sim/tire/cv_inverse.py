"""Inverse direction of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the per-block inversions ``cv_to_mf`` runs for the camber, vertical,
pressure, relaxation and rolling blocks, and the dispatch :func:`invert_block`
over all blocks (the slip-force blocks live in :mod:`sim.tire.cv_inverse_slip`,
the aligning block in :mod:`sim.tire.cv_aligning`). Each block writes its
coefficients into the working parameter dict for the active rows and marks the
rows it cannot realise infeasible.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import SimpleNamespace

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_aligning import inv_aligning
from sim.tire.cv_common import (
    Feasibility,
    Ref,
    col,
    fmt,
    grid_root,
    safe_div,
    scaling_ok,
    two_load_linear,
    write,
)
from sim.tire.cv_forward import (
    c_rr_parts,
    camber_mz_secant,
    camber_peak_asymmetry,
    camber_stiffness,
    low_load_fz,
    vertical_q,
)
from sim.tire.cv_inverse_slip import inv_combined, inv_lateral, inv_longitudinal
from sim.tire.cv_kappa_induced import inv_kappa_induced
from sim.tire.cv_pure_slip import kya, lateral, lateral_at_camber, longitudinal
from sim.tire.parameters import MFParameterBatch
from sim.tire.shape import peak_position

_F = np.ndarray


def _inv_camber(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F, version: str
) -> None:
    scaling_ok(feas, active, p, ("LKYC", "LKZC"), "camber")
    base_k = camber_stiffness(p, ref, ref.F0, version)
    k0 = np.where(base_k > 0, 1.0, -1.0) * t["camber_stiffness_nom"]
    k2 = k0 * t["camber_stiffness_load_ratio"]
    share = t.get("camber_thrust_peak_share")  # None: PVY3 kept (COEFFICIENT_KEPT)
    new: dict[str, _F] = {}
    if share is not None:
        feas.fail(active & ~(np.abs(p["LMUY"]) > 0), lambda i: (
            "camber_thrust_peak_share needs LMUY != 0"))  # fmt: skip
        # the vertical-shift part at FNOMIN: F0 (PVY3 + PVY4 dfz0) LKYC LMUY = share k0
        v0 = share * k0 / (ref.F0 * p["LKYC"] * p["LMUY"])
    if version == "5.2" and share is None:
        # LKYC (PHY3 Kya + F (PVY3 + PVY4 dfz) LMUY) = K at both loads: linear in PHY3, PVY4
        r0 = k0 / p["LKYC"] - ref.F0 * p["PVY3"] * p["LMUY"]
        r2 = k2 / p["LKYC"] - ref.F2 * p["PVY3"] * p["LMUY"]
        a0, a2 = kya(p, ref, ref.F0), kya(p, ref, ref.F2)
        c0, c2 = ref.F0 * ref.dfz0 * p["LMUY"], ref.F2 * ref.dfz2 * p["LMUY"]
        det = a0 * c2 - a2 * c0
        new["PHY3"] = safe_div(r0 * c2 - r2 * c0, det)
        new["PVY4"] = safe_div(a0 * r2 - a2 * r0, det)
    elif version == "5.2":
        # K = LKYC (PHY3 Kya + F (PVY3 + PVY4 dfz) LMUY) at both loads, and the share at
        # FNOMIN: PHY3 carries (1 - share) k0, then PVY3, PVY4 from the two loads
        a0, a2 = kya(p, ref, ref.F0), kya(p, ref, ref.F2)
        new["PHY3"] = safe_div((1 - share) * k0, p["LKYC"] * a0)
        v2 = (k2 / p["LKYC"] - new["PHY3"] * a2) / (ref.F2 * p["LMUY"])
        new["PVY3"], new["PVY4"] = two_load_linear(v0, v2, ref.dfz0, ref.dfz2)
    else:
        new["PKY6"], new["PKY7"] = two_load_linear(
            k0 / (ref.F0 * p["LKYC"]), k2 / (ref.F2 * p["LKYC"]), ref.dfz0, ref.dfz2
        )
        if share is not None:
            new["PVY3"] = v0 - p["PVY4"] * ref.dfz0
    g = cat.GAMMA_REF
    new["PDY3"] = -t["mu_y_camber_change"] / g**2
    s0 = np.sin(p["PKY4"] * np.arctan((ref.F0 / ref.fz0p) / p["PKY2"]))
    sg = np.sin(p["PKY4"] * np.arctan((ref.F0 / ref.fz0p) / (p["PKY2"] + p["PKY5"] * g**2)))
    new["PKY3"] = (1 - (1 + t["ky_camber_change"]) * safe_div(s0, sg)) / g
    write(p, new, feas, active)
    change = t.get("alpha_peak_asym_camber")  # None: PEY4 kept (COEFFICIENT_KEPT)
    if change is not None:  # before QDZ8: Fy(alpha = 0, gamma) feeds the camber Mz
        _inv_camber_asymmetry(p, ref, change, feas, active, version)
    # camber aligning-torque secant: linear in QDZ8 (it only scales a term of Dr)
    Fz0 = ref.F0
    fac = Fz0 * ref.R0 * p["LKZC"] * p["LMUY"]
    feas.fail(active & ~(np.abs(fac) > 0), lambda i: "camber_mz_stiffness needs LKZC != 0")
    pa = dict(p)
    pa["QDZ8"] = np.zeros_like(p["QDZ8"])
    y0 = camber_mz_secant(MFParameterBatch(version, pa), ref)
    pa["QDZ8"] = np.ones_like(p["QDZ8"])
    y1 = camber_mz_secant(MFParameterBatch(version, pa), ref)
    write(p, {"QDZ8": safe_div(t["camber_mz_stiffness"] - y0, y1 - y0)}, feas, active)


def _inv_camber_asymmetry(
    p: dict[str, _F], ref: Ref, change: _F, feas: Feasibility, active: _F, version: str
) -> None:
    """PEY4 from ``alpha_peak_asym_camber``, the camber change of the Fy peak-slip asymmetry.

    At ``gamma = GAMMA_REF`` only the curvature's asymmetry factor ``q = PEY3 + PEY4 gamma``
    moves (:func:`sim.tire.cv_pure_slip.lateral_at_camber`): the branch curvatures are
    ``E+- = e (a -+ q)`` with ``e = (PEY1 + PEY2 dfz0) LEY`` and ``a = 1 + PEY5 gamma^2``.
    A larger ``q`` lowers ``E+`` (the alpha > 0 peak comes at a smaller slip) and raises
    ``E-``, so the asymmetry ``(a- - a+)/(a- + a+)`` rises strictly with ``q`` while both
    curvatures stay below 1, i.e. for ``|q| < w = 1/|e| - sgn(e) a``; the root is bracketed
    on a grid over that interval and refined (Illinois).
    """
    g = cat.GAMMA_REF
    target = camber_peak_asymmetry(p, ref, 0.0, version) + change
    c = lateral_at_camber(p, ref, ref.F0, g, version)
    e = (p["PEY1"] + p["PEY2"] * ref.dfz0) * p["LEY"]
    a = 1 + p["PEY5"] * g**2
    with np.errstate(divide="ignore"):
        w = np.where(np.abs(e) > 0, 1 / np.abs(e) - np.sign(e) * a, 0.0)
    w = np.minimum(w, 1e4) * (1 - 1e-9)
    b = np.abs(c.B)

    def asym(q: _F) -> _F:
        ex = (slice(None),) + (None,) * (np.ndim(q) - 1)
        xp = peak_position(b[ex], c.C[ex], e[ex] * (a[ex] - q)) - c.SH[ex]
        xn = peak_position(b[ex], c.C[ex], e[ex] * (a[ex] + q)) + c.SH[ex]
        return (xn - xp) / (xn + xp)

    grid = col(np.maximum(w, 0.0)) * np.linspace(-1.0, 1.0, 129)[None, :]
    q, ok = grid_root(lambda x: asym(x) - (target[:, None] if x.ndim == 2 else target), grid)
    # no curvature (e = 0): the asymmetry does not depend on q; only its own value is reachable
    q_now = p["PEY3"] + p["PEY4"] * g
    flat = (e == 0) & (np.abs(asym(q_now) - target) <= 1e-12)
    q = np.where(flat, q_now, q)
    ok = (ok & (w > 0)) | flat
    lo = asym(-np.maximum(w, 0.0)) - (target - change)
    hi = asym(np.maximum(w, 0.0)) - (target - change)
    feas.fail(active & ~ok, lambda i: (
        f"alpha_peak_asym_camber={fmt(change[i])} needs a Fy curvature E != 0 at FNOMIN "
        f"(without it the peak-slip asymmetry changes by {fmt(lo[i])} at any PEY4)"
        if e[i] == 0 else
        f"alpha_peak_asym_camber={fmt(change[i])} is not reachable: with the Fy curvature "
        f"below 1 on both branches the peak-slip asymmetry can change by {fmt(lo[i])} to "
        f"{fmt(hi[i])} at {math.degrees(g):g} deg camber"))  # fmt: skip
    write(p, {"PEY4": (q - p["PEY3"]) / g}, feas, active)


def _inv_vertical(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    cz, prog = t["cz_nom"], t["cz_progressivity"]
    S = (cz * ref.R0 / ref.F0) ** 2
    r = cat.SECOND_LOAD_FACTOR
    q2 = S * (1 - 1 / prog**2) / (4 * (1 - r))
    ok = (cz > 0) & (S - 4 * q2 >= 0)
    feas.fail(
        active & ~ok,
        lambda i: (
            f"cz_progressivity={fmt(prog[i])} needs Q_FZ1^2 < 0 (at most sqrt(2)) or cz_nom <= 0"
        ),
    )
    write(p, {"VERTICAL_STIFFNESS": cz, "Q_FZ2": q2}, feas, active)


def _peak_pressure_coefficient(c: SimpleNamespace, change: _F, pp4: _F, dpi: float) -> _F:
    """PPY3/PPX3 giving the peak force ``|D| + |SV|`` of curve ``c`` the relative ``change``.

    Only ``D`` scales with ``1 + PP?3 dpi + PP?4 dpi^2`` (PP?4 kept).
    """
    d, sv = np.abs(c.D), np.abs(c.SV)
    ratio = ((1 + change) * (d + sv) - sv) / d
    return (ratio - 1 - pp4 * dpi**2) / dpi


def _inv_pressure(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    dpi = cat.PRESSURE_STEP
    lat0 = lateral(p, ref, ref.F0)
    lon0 = longitudinal(p, ref, ref.F0)
    new: dict[str, _F] = {}
    u = ref.F0 / ref.fz0p
    s0 = np.sin(p["PKY4"] * np.arctan(u / p["PKY2"]))
    sp = np.sin(p["PKY4"] * np.arctan(u / (p["PKY2"] * (1 + p["PPY2"] * dpi))))
    new["PPY1"] = ((1 + t["ky_pressure_change"]) * safe_div(s0, sp) - 1) / dpi
    new["PPY3"] = _peak_pressure_coefficient(lat0, t["mu_y_pressure_change"], p["PPY4"], dpi)
    new["PPX1"] = (t["kx_pressure_change"] - p["PPX2"] * dpi**2) / dpi
    new["PPX3"] = _peak_pressure_coefficient(lon0, t["mu_x_pressure_change"], p["PPX4"], dpi)
    # tangent stiffness ratio c: q1^2 y^2 + 4 q2 y = c^2 S  (y = 1 + PFZ1 dpi)
    q1s, q2 = vertical_q(p, ref)
    S = q1s + 4 * q2
    c2S = (1 + t["cz_pressure_change"]) ** 2 * S
    with np.errstate(invalid="ignore", divide="ignore"):
        y = np.where(q1s > 0, (-4 * q2 + np.sqrt(16 * q2**2 + 4 * q1s * c2S)) / (2 * q1s),
                     c2S / (4 * q2))  # fmt: skip
    feas.fail(
        active & ~(y > 0),
        lambda i: (
            f"cz_pressure_change={fmt(t['cz_pressure_change'][i])} needs a negative stiffness"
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
    write(p, new, feas, active)


def _inv_relaxation(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F, version: str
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
            f"sigma_y_load_ratio={fmt(t['sigma_y_load_ratio'][i])} is outside the MF 5.2 range "
            "(0.5, 2)"))  # fmt: skip
        new["PTY2"] = P2
        new["PTY1"] = P2 / (2 * aa)
        kx = p["LSGKP"] * ref.R0 / ref.F0
        v0 = sx0 / (kx * ref.F0 * np.exp(-p["PTX3"] * d0))
        v2 = sx2 / (kx * ref.F2 * np.exp(-p["PTX3"] * d2))
        new["PTX1"], new["PTX2"] = two_load_linear(v0, v2, d0, d2)
    else:
        ky0, ky2 = np.abs(kya(p, ref, ref.F0)), np.abs(kya(p, ref, ref.F2))
        kx0 = np.abs(longitudinal(p, ref, ref.F0).K)
        kx2 = np.abs(longitudinal(p, ref, ref.F2).K)
        for stiff, c1, c2name, k0, k2, s0, s2 in (
            ("LATERAL_STIFFNESS", "PCFY1", "PCFY2", ky0, ky2, sy0, sy2),
            ("LONGITUDINAL_STIFFNESS", "PCFX1", "PCFX2", kx0, kx2, sx0, sx2),
        ):
            C0, C2 = k0 / s0, k2 / s2  # structural stiffness at both loads
            # C_i = L (1 + P2 d_i^2) + (L P1) d_i  -> linear in (L, L P1)
            q = p[c2name]
            a0, a2 = 1 + q * d0**2, 1 + q * d2**2
            det = a0 * d2 - a2 * d0
            L = safe_div(C0 * d2 - C2 * d0, det)
            LP1 = safe_div(a0 * C2 - a2 * C0, det)
            feas.fail(active & ~(L > 0), lambda i, stiff=stiff: f"{stiff} would be <= 0")
            new[stiff] = L
            new[c1] = safe_div(LP1, L)
    write(p, new, feas, active)


def _inv_rolling(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F, version: str
) -> None:
    f0, fx0 = c_rr_parts(p, ref, ref.F0, version)
    c1 = t["c_rr_nom"] / f0
    c2 = t["c_rr_nom"] * t["c_rr_speed_ratio"] / f0
    v2 = cat.SPEED_FACTOR
    # c_i/f = QSY1 + fx + QSY3 v_i + QSY4 v_i^4, v = 1 and v2
    Q3 = (c2 - c1 - p["QSY4"] * (v2**4 - 1)) / (v2 - 1)
    Q1 = c1 - fx0 - Q3 - p["QSY4"]
    new = {"QSY1": Q1, "QSY3": Q3}
    if version != "5.2":
        _f2, fx2 = c_rr_parts(p, ref, ref.F2, version)
        base2 = Q1 + fx2 + Q3 + p["QSY4"]
        base0 = Q1 + fx0 + Q3 + p["QSY4"]
        # c(F2)/c(F0) = (base2/base0) (F0/F2) (Fz'(F2)/F0)^QSY7 (Fz' = F2 above FZMIN)
        with np.errstate(divide="ignore", invalid="ignore"):
            F2e = low_load_fz(p, ref.F2)
            y = t["c_rr_load_ratio"] * base0 / base2 * (ref.F2 / ref.F0)
            new["QSY7"] = np.log(y) / np.log(F2e / ref.F0)
        feas.fail(active & ~(y > 0), lambda i: "c_rr_load_ratio needs a negative coefficient")
    write(p, new, feas, active)


_Inversion = Callable[[dict[str, _F], Ref, Mapping[str, _F], Feasibility, _F], None]
_VersionedInversion = Callable[[dict[str, _F], Ref, Mapping[str, _F], Feasibility, _F, str], None]

#: Inversion of each translation block by name: blocks whose relations are the same in all
#: MF versions ...
_INVERSE: dict[str, _Inversion] = {
    "lateral": inv_lateral,
    "longitudinal": inv_longitudinal,
    "combined": inv_combined,
    "aligning": inv_aligning,
    "vertical": _inv_vertical,
    "pressure": _inv_pressure,
}
#: ... and blocks whose relations differ between MF 5.2 and 6.x (they take the version).
_INVERSE_VERSIONED: dict[str, _VersionedInversion] = {
    "camber": _inv_camber,
    "kappa_induced": inv_kappa_induced,
    "relaxation": _inv_relaxation,
    "rolling": _inv_rolling,
}


def invert_block(
    blk: str,
    p: dict[str, _F],
    ref: Ref,
    t: Mapping[str, _F],
    feas: Feasibility,
    active: _F,
    version: str,
) -> None:
    """Run the inversion of translation block ``blk`` (see ``cv_translate._BLOCKS``)."""
    if blk in _INVERSE_VERSIONED:
        _INVERSE_VERSIONED[blk](p, ref, t, feas, active, version)
    else:
        _INVERSE[blk](p, ref, t, feas, active)
