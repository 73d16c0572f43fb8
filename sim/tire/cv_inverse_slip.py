"""Slip-force inversions of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the lateral, longitudinal and combined-slip blocks of ``cv_to_mf`` --
the pure-slip curve shape from its ten CVs (C, E at both loads and branches, SH,
SV, D; PKY1/PKY2 from the cornering stiffness at two loads) and the
combined-slip weights (RBY1/RCY1, RBX1/RCX1) by nested bracketed roots.
"""

from __future__ import annotations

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
from sim.tire.cv_forward import gxa_coeffs, gyk_coeffs, weight
from sim.tire.cv_pure_slip import (
    PURE_FX,
    PURE_FY,
    PureDirection,
    kya,
    longitudinal,
)
from sim.tire.shape import (
    bracketed_root,
    curvature_from_peak,
    inverse_rising_branch,
    peak_position,
    phi,
    shape_from_limit,
)

_F = np.ndarray


# ============================================================================ pure slip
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
    pasym2: _F | None,
    feas: Feasibility,
    active: _F,
    what: str,
    c_ref: _F,
    offset2: _F | None = None,
) -> SimpleNamespace:
    """Shape of a pure-slip curve (C, E at both loads and branches, SH, SV, D) from its CVs.

    ``t`` maps CV names to target arrays; ``keys`` maps the roles ``mu, peak,
    asym, pasym, limit, offset, mu_ratio, peak_ratio`` to CV names. The
    horizontal shift is found by a fixed-point iteration (the offset fixes
    ``y(SH)``; the peak positions, and with them C and E, depend on SH only at
    third order). ``SH(Fz2) = SH(Fz0) + dSH`` and ``SV(Fz2) = sv2_a SV(Fz0) + sv2_c``
    follow from the inherited load coefficients, unless the peak asymmetry at the second
    load ``pasym2`` is given: then ``SV(Fz2) = sign(K) pasym2 D(Fz2)`` as at FNOMIN; with
    the zero-slip force at the second load ``offset2``, ``SH(Fz2)`` is the shift that puts
    it on the second load's curve (C, E and the peak slips there do not depend on it).
    """
    mu0, pasym = t[keys["mu"]], t[keys["pasym"]]
    asym = t[keys["asym"]]
    peak = t[keys["peak"]] * mu0 * F0 / np.abs(K0)  # normalised -> absolute peak slip
    ratio, offset = t[keys["limit"]], t[keys["offset"]]
    sig = sgn1(K0)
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
        f"{keys['limit']}={fmt(ratio[i])} gives a limit force outside (0, peak) of the "
        f"{what} curve"))  # fmt: skip
    bad = ~(np.abs(v0) < 1)
    feas.fail(active & bad, lambda i: (
        f"{keys['offset']}={fmt(offset[i])} exceeds the {what} peak force"))  # fmt: skip
    SH = (offset - SV0) / K0
    C = b = Ep = En = np.full(np.shape(K0), np.nan)
    # each row keeps its shape from the iteration it settled in, so that its result does not
    # depend on the other rows of the batch (they would otherwise keep iterating it)
    done = np.zeros(np.shape(K0), dtype=bool)
    for _ in range(40):
        xp, xn = a_pos + SH, a_neg - SH
        if x_lim is None:
            xl = cat.ALPHA_LIMIT_FACTOR * a_pos + SH  # lim_side = +1
        else:
            xl = lim_side * x_lim + SH * lim_side
        xm_l = xp if lim_side > 0 else xn
        C_i, b_i, _e, _okc = shape_from_limit(kabs, d0, xm_l, xl, g_lim * d0, eps=EPS,
                                              c_ref=c_ref)  # fmt: skip
        Ep_i = curvature_from_peak(b_i, C_i, xp)
        En_i = curvature_from_peak(b_i, C_i, xn)
        SH_new = inverse_rising_branch(v0 * d0, b_i, C_i, d0, Ep_i, En_i)
        step = np.abs(SH_new - SH)
        C, b = np.where(done, C, C_i), np.where(done, b, b_i)
        Ep, En = np.where(done, Ep, Ep_i), np.where(done, En, En_i)
        SH_next = np.where(done | ~np.isfinite(SH_new), SH, SH_new)
        done = done | ~(step > 1e-17 + 1e-15 * np.abs(SH_next))
        SH = SH_next
        if done.all():
            break
    xp, xn = a_pos + SH, a_neg - SH
    okc = np.isfinite(C) & (xp > 0) & (xn > 0)
    feas.fail(active & ~okc, lambda i: (
        f"{keys['limit']}={fmt(ratio[i])} with {keys['peak']}={fmt(t[keys['peak']][i])}, "
        f"{keys['mu']}={fmt(mu0[i])} needs a {what} shape factor C outside (1, 2) or a "
        "curvature E > 1"))  # fmt: skip
    for E_side, nm in ((Ep, "alpha>0" if what == "Fy" else "drive"),
                       (En, "alpha<0" if what == "Fy" else "brake")):  # fmt: skip
        feas.fail(active & ~(E_side <= 1), lambda i, E_side=E_side, nm=nm: (
            f"{keys['peak']}={fmt(t[keys['peak']][i])}, {keys['asym']}={fmt(asym[i])} needs "
            f"E={fmt(E_side[i])} > 1 on the {nm} {what} branch"))  # fmt: skip
    # curvature asymmetry factor (E+- = E0 (1 -+ P3))
    Esum = Ep + En
    both_zero = (np.abs(Ep) < 1e-300) & (np.abs(En) < 1e-300)
    P3 = np.where(both_zero, 0.0, safe_div(En - Ep, Esum))
    E0 = 0.5 * Esum
    feas.fail(active & ~np.isfinite(P3), lambda i: (
        f"{keys['asym']}={fmt(asym[i])} needs an asymmetric curvature while the mean "
        f"{what} curvature E is 0"))  # fmt: skip
    # second load
    SH2 = SH + dSH
    mu2 = mu0 * t[keys["mu_ratio"]]
    if pasym2 is None:
        SV2 = sv2_a * SV0 + sv2_c
        d2 = mu2 * F2 - np.abs(SV2)
    else:  # max|F| = D + |SV|, SV = sign(K) pasym D (as at FNOMIN)
        d2 = mu2 * F2 / (1 + np.abs(pasym2))
        SV2 = sig * pasym2 * d2
    feas.fail(active & ~(d2 > 0), lambda i: (
        f"{keys['mu_ratio']}={fmt(t[keys['mu_ratio']][i])} gives no {what} peak at the "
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
    grid = col(e_hi) - (col(e_hi) - col(e_lo)) * s**3

    def mean_peak(E02: _F) -> _F:
        sh = E02.shape
        ex = (slice(None),) + (None,) * (len(sh) - 1)
        bb, cc = b2[ex], C[ex]
        return 0.5 * (peak_position(bb, cc, E02 * fp[ex]) + peak_position(bb, cc, E02 * fn[ex]))

    E02, ok2 = grid_root(lambda e: mean_peak(e) - (target2[:, None] if e.ndim == 2 else target2),
                         np.where(np.isfinite(grid), grid, 0.0))  # fmt: skip
    feas.fail(active & ~ok2, lambda i: (
        f"{keys['peak_ratio']}={fmt(t[keys['peak_ratio']][i])} is not reachable at the second "
        f"load: it needs a {what} curvature E > 1 (or, with the asymmetry factor "
        f"{fmt(P3[i])}, no curvature gives that mean peak slip)"))  # fmt: skip
    if offset2 is not None:
        v2 = sig * (offset2 - SV2) / d2
        feas.fail(active & ~(np.abs(v2) < 1), lambda i: (
            f"{keys['offset_load']}={fmt(t[keys['offset_load']][i])} gives a zero-slip force "
            f"beyond the {what} peak at the second load"))  # fmt: skip
        SH2 = inverse_rising_branch(v2 * d2, b2, C, d2, E02 * fp, E02 * fn)
    return SimpleNamespace(C=C, E0=E0, P3=P3, E02=E02, SH=SH, SH2=SH2, SV=SV0, SV2=SV2, d0=d0,
                           d2=d2, sig=sig)  # fmt: skip


def _pky_two_loads(K0: _F, K2: _F, ref: Ref, P4: _F, LKY: _F) -> tuple[_F, _F, _F]:
    """PKY1, PKY2 from the cornering stiffness at two loads (PKY4 kept).

    PKY4 = 2: ``Fz/Kya = a + b Fz^2`` (notes §1.12) -> closed form. Otherwise a
    bracketed root in ``v = atan(Fz0/(Fz0' PKY2))`` of
    ``sin(P4 atan(r tan v)) / sin(P4 v) = K2/K0`` (``r = Fz2/Fz0``).
    """
    u0, u2 = ref.F0 / ref.fz0p, ref.F2 / ref.fz0p
    b = safe_div(u0 / K0 - u2 / K2, u0**2 - u2**2)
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
    grid = s * col(vmax)

    def h(v: _F) -> _F:
        P4e, re, rr = (x[:, None] if v.ndim == 2 else x for x in (P4, rho, r))
        return np.sin(P4e * np.arctan(rr * np.tan(v))) / np.sin(P4e * v) - re

    v, ok_root = grid_root(h, grid)
    P2_root = u0 / np.tan(v)
    P1_root = K0 / (ref.fz0p * np.sin(P4 * v) * LKY)
    two = P4 == 2.0
    P1 = np.where(two, P1_closed, P1_root)
    P2 = np.where(two, P2_closed, P2_root)
    ok = np.where(two, ok_closed, ok_root) & np.isfinite(P1) & np.isfinite(P2)
    return P1, P2, ok


def _inv_pure(
    p: dict[str, _F],
    ref: Ref,
    t: Mapping[str, _F],
    feas: Feasibility,
    active: _F,
    d: PureDirection,
    sgnK: _F,
    stiffness: Callable[[_F, _F], dict[str, _F]],
) -> None:
    """Pure-slip coefficients of direction ``d`` from its CVs.

    ``sgnK`` is the sign of the slip stiffness to realise; ``stiffness(K0, K2)``
    gives the stiffness coefficients (PKY1/2, PKX1/2) for the slip stiffness at
    both loads and marks what it cannot realise. PD?1/2, PC?1, PE?1/2 with the
    asymmetry coefficient, PH?1 and PV?1 (and PV?2 with ``pasym_load``, PH?2 with
    ``offset_load``) follow from
    :func:`_solve_pure`.
    """
    ax, cv = d.ax, d.cvs
    scales = tuple(f"L{q}{ax}" for q in ("K", "MU", "C", "E", "H", "V"))
    scaling_ok(feas, active, p, scales, d.block)
    K0 = sgnK * t[cv["k"]]
    K2 = K0 * t[cv["k_ratio"]]
    feas.fail(active & ~(t[cv["k"]] > 0), lambda i: f"{cv['k']}={fmt(t[cv['k']][i])} <= 0")
    new = stiffness(K0, K2)
    lv = p[f"LV{ax}"] * p[f"LMU{ax}"]
    dSH = p[f"PH{ax}2"] * (ref.dfz2 - ref.dfz0) * p[f"LH{ax}"]
    sv2_c = ref.F2 * p[f"PV{ax}2"] * (ref.dfz2 - ref.dfz0) * lv
    # a load CV given as None keeps the base's PV?2 / PH?2 (cv_translate.COEFFICIENT_KEPT)
    pasym_load = t.get(cv["pasym_load"]) if "pasym_load" in cv else None
    offset_load = t.get(cv["offset_load"]) if "offset_load" in cv else None
    pasym2 = None if pasym_load is None else t[cv["pasym"]] + pasym_load
    offset2 = None if offset_load is None else ref.F2 * (t[cv["offset"]] / ref.F0 + offset_load)
    s = _solve_pure(t, cv, ref.F0, ref.F2, K0, K2, d.x_lim, d.lim_side, dSH, ref.F2 / ref.F0,
                    sv2_c, pasym2, feas, active, d.what, p[f"PC{ax}1"] * p[f"LC{ax}"],
                    offset2)  # fmt: skip
    sgnD = sgn1(p[f"PD{ax}1"] + p[f"PD{ax}2"] * ref.dfz0)
    m0 = sgnD * s.d0 / (ref.F0 * p[f"LMU{ax}"])
    m2 = sgnD * s.d2 / (ref.F2 * p[f"LMU{ax}"])
    new[f"PD{ax}1"], new[f"PD{ax}2"] = two_load_linear(m0, m2, ref.dfz0, ref.dfz2)
    new[f"PC{ax}1"] = s.C / p[f"LC{ax}"]
    e0, e2 = s.E0 / p[f"LE{ax}"], s.E02 / p[f"LE{ax}"]
    if d.e_quad is not None:
        e0 = e0 - p[d.e_quad] * ref.dfz0**2
        e2 = e2 - p[d.e_quad] * ref.dfz2**2
    new[f"PE{ax}1"], new[f"PE{ax}2"] = two_load_linear(e0, e2, ref.dfz0, ref.dfz2)
    new[d.e_asym] = s.P3
    if offset2 is None:
        new[f"PH{ax}1"] = s.SH / p[f"LH{ax}"] - p[f"PH{ax}2"] * ref.dfz0
    else:
        new[f"PH{ax}1"], new[f"PH{ax}2"] = two_load_linear(
            s.SH / p[f"LH{ax}"], s.SH2 / p[f"LH{ax}"], ref.dfz0, ref.dfz2
        )
    if pasym2 is None:
        new[f"PV{ax}1"] = s.SV / (ref.F0 * lv) - p[f"PV{ax}2"] * ref.dfz0
    else:
        new[f"PV{ax}1"], new[f"PV{ax}2"] = two_load_linear(
            s.SV / (ref.F0 * lv), s.SV2 / (ref.F2 * lv), ref.dfz0, ref.dfz2
        )
    write(p, new, feas, active)


def inv_lateral(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    def pky(K0: _F, K2: _F) -> dict[str, _F]:
        P1, P2, okk = _pky_two_loads(K0, K2, ref, p["PKY4"], p["LKY"])
        feas.fail(active & ~okk, lambda i: (
            f"ky_load_ratio={fmt(t['ky_load_ratio'][i])} is not reachable with "
            f"PKY4={fmt(p['PKY4'][i])} (needs PKY2 <= 0)"))  # fmt: skip
        return {"PKY1": P1, "PKY2": P2}

    # ISO-W (Kya < 0) unless the base says otherwise
    sgnK = np.where(kya(p, ref, ref.F0) > 0, 1.0, -1.0)
    _inv_pure(p, ref, t, feas, active, PURE_FY, sgnK, pky)


def inv_longitudinal(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    def pkx(K0: _F, K2: _F) -> dict[str, _F]:
        ex0, ex2 = np.exp(p["PKX3"] * ref.dfz0), np.exp(p["PKX3"] * ref.dfz2)
        k0, k2 = K0 / (ref.F0 * ex0 * p["LKX"]), K2 / (ref.F2 * ex2 * p["LKX"])
        PKX1, PKX2 = two_load_linear(k0, k2, ref.dfz0, ref.dfz2)
        return {"PKX1": PKX1, "PKX2": PKX2}

    _inv_pure(p, ref, t, feas, active, PURE_FX, sgn1(longitudinal(p, ref, ref.F0).K), pkx)


# ============================================================================ combined slip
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
            return 0.5 * (weight(Bv, c, e, sh, s) + weight(Bv, c, e, sh, -s))
        return weight(Bv, c, e, sh, s)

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
    Bv, ok = grid_root(h, grid)
    C = c_of_b(np.where(ok, Bv, 1.0))
    none = (np.abs(G1 - 1) < 1e-14) & (np.abs(G2 - 1) < 1e-14)
    ok = (ok & np.isfinite(C) & (C > 0)) | none
    return np.where(none, np.nan, Bv), np.where(none, 0.0, C), ok


def _inv_weight(
    p: dict[str, _F],
    t: Mapping[str, _F],
    feas: Feasibility,
    active: _F,
    g: str,
    cvs: tuple[str, str],
    slips: tuple[float, float],
    E: _F,
    SH: _F,
    fac: _F,
    coeffs: tuple[str, str],
    symmetric: bool,
) -> None:
    """RB?1, RC?1 of the combined-slip weight ``g`` (Gyk, Gxa) from its two loss CVs.

    The losses ``cvs`` are taken at ``slips`` (see :func:`_solve_weights`);
    ``fac`` turns the weight's B at the reference slip into RB?1; ``coeffs``
    names RB?1 and RC?1.
    """
    n1, n2 = cvs
    rb, rc = coeffs
    B, C, ok = _solve_weights(*slips, 1 - t[n1], 1 - t[n2], E, SH, symmetric=symmetric)
    feas.fail(active & ~ok, lambda i: (
        f"{n1}={fmt(t[n1][i])}, {n2}={fmt(t[n2][i])} cannot be realised by {g} (needs {rc} <= 0 "
        f"or {rb} <= 0)"))  # fmt: skip
    write(p, {rb: np.where(np.isnan(B), p[rb], B / fac), rc: C}, feas, active)


def inv_combined(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F
) -> None:
    _b, _c, Eyk, SHyk = gyk_coeffs(p, ref)
    fac = p["LYKA"] / np.sqrt(1 + (p["RBY2"] * (cat.COMBINED_ALPHA - p["RBY3"])) ** 2)
    _inv_weight(p, t, feas, active, "Gyk", ("fy_kappa_loss_1", "fy_kappa_loss_2"),
                cat.COMBINED_KAPPAS, Eyk, SHyk, fac, ("RBY1", "RCY1"), symmetric=True)  # fmt: skip
    _b, _c, Exa, SHxa = gxa_coeffs(p, ref)
    fac = p["LXAL"] / np.sqrt(1 + (p["RBX2"] * cat.COMBINED_KAPPA) ** 2)
    _inv_weight(p, t, feas, active, "Gxa", ("fx_alpha_loss_1", "fx_alpha_loss_2"),
                cat.COMBINED_ALPHAS, Exa, SHxa, fac, ("RBX1", "RCX1"), symmetric=False)  # fmt: skip
