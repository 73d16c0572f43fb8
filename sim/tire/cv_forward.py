"""Forward direction of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the exact characteristic relations ``mf_to_cv`` evaluates, block by
block (lateral, longitudinal, combined, camber, vertical, pressure, relaxation,
rolling; the aligning block lives in :mod:`sim.tire.cv_aligning`), and the
dispatch :func:`forward` over the requested blocks. The relations the inverse
blocks reuse (combined-slip weights, camber stiffness, vertical and
rolling-resistance forms) are public.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_aligning import fw_aligning
from sim.tire.cv_common import Ref, col, safe_div
from sim.tire.cv_kappa_induced import fw_kappa_induced
from sim.tire.cv_pure_slip import (
    PURE_FX,
    PURE_FY,
    PureDirection,
    curve,
    kya,
    lateral,
    lateral_at_camber,
    longitudinal,
    pure_characteristics,
)
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.shape import phi

_F = np.ndarray


def _fw_pure(p: Mapping[str, _F], ref: Ref, out: dict[str, _F], d: PureDirection) -> None:
    """The pure-slip CVs of direction ``d`` (at FNOMIN and the second load)."""
    n0, n2 = d.coefficients(p, ref, ref.F0), d.coefficients(p, ref, ref.F2)
    c0 = pure_characteristics(n0, d.x_lim, d.lim_side)
    c2 = pure_characteristics(n2, d.x_lim, d.lim_side)
    cv = d.cvs
    out[cv["k"]] = c0["k"]
    out[cv["mu"]] = c0["mu"]
    out[cv["peak"]] = c0["peak"] * c0["k"] / (c0["mu"] * ref.F0)
    for role in ("asym", "pasym", "limit", "offset"):
        out[cv[role]] = c0[role]
    out[cv["k_ratio"]] = safe_div(n2.K, n0.K)
    out[cv["mu_ratio"]] = safe_div(c2["mu"], c0["mu"])
    out[cv["peak_ratio"]] = safe_div(c2["peak"], c0["peak"])
    if "pasym_load" in cv:
        out[cv["pasym_load"]] = c2["pasym"] - c0["pasym"]
    if "offset_load" in cv:
        out[cv["offset_load"]] = c2["offset"] / ref.F2 - c0["offset"] / ref.F0


def gyk_coeffs(p: Mapping[str, _F], ref: Ref) -> tuple[_F, _F, _F, _F]:
    """Byk (at COMBINED_ALPHA), Cyk, Eyk, SHyk at FNOMIN, gamma = 0 (eqs. 4.E59-4.E65)."""
    Byk = p["RBY1"] / np.sqrt(1 + (p["RBY2"] * (cat.COMBINED_ALPHA - p["RBY3"])) ** 2)
    Byk = Byk * p["LYKA"]
    Eyk = np.minimum(p["REY1"] + p["REY2"] * ref.dfz0, 1.0)
    return Byk, p["RCY1"], Eyk, p["RHY1"] + p["RHY2"] * ref.dfz0


def gxa_coeffs(p: Mapping[str, _F], ref: Ref) -> tuple[_F, _F, _F, _F]:
    """Bxa (at COMBINED_KAPPA), Cxa, Exa, SHxa at FNOMIN, gamma = 0 (eqs. 4.E53-4.E57)."""
    Bxa = p["RBX1"] / np.sqrt(1 + (p["RBX2"] * cat.COMBINED_KAPPA) ** 2) * p["LXAL"]
    Exa = np.minimum(p["REX1"] + p["REX2"] * ref.dfz0, 1.0)
    return Bxa, p["RCX1"], Exa, p["RHX1"]


def weight(B: _F, C: _F, E: _F, SH: _F, s: _F) -> _F:
    """Combined-slip weighting ``cos(C atan(phi(B (s+SH)))) / cos(C atan(phi(B SH)))``."""
    return np.cos(C * np.arctan(phi(B * (s + SH), E))) / np.cos(C * np.arctan(phi(B * SH, E)))


def _fw_combined(p: Mapping[str, _F], ref: Ref, out: dict[str, _F]) -> None:
    """The Fy and Fx loss CVs (the κ-induced side force S_Vyk, odd in κ, cancels in the mean;
    its CVs are :mod:`sim.tire.cv_kappa_induced`)."""
    Byk, Cyk, Eyk, SHyk = gyk_coeffs(p, ref)
    for k, name in zip(cat.COMBINED_KAPPAS, ("fy_kappa_loss_1", "fy_kappa_loss_2"), strict=True):
        g_mean = 0.5 * (weight(Byk, Cyk, Eyk, SHyk, k) + weight(Byk, Cyk, Eyk, SHyk, -k))
        out[name] = 1.0 - g_mean
    Bxa, Cxa, Exa, SHxa = gxa_coeffs(p, ref)
    for a, name in zip(cat.COMBINED_ALPHAS, ("fx_alpha_loss_1", "fx_alpha_loss_2"), strict=True):
        out[name] = 1.0 - weight(Bxa, Cxa, Exa, SHxa, a)


def camber_stiffness(p: Mapping[str, _F], ref: Ref, F: _F, version: str) -> _F:
    """Linearised camber stiffness Kyg0 [N/rad] at load F (6.x eq. 4.E30; 5.2 PHY3/PVY3 form)."""
    dfz = ref.dfz(F)
    if version == "5.2":
        return p["LKYC"] * (
            p["PHY3"] * kya(p, ref, F) + F * (p["PVY3"] + p["PVY4"] * dfz) * p["LMUY"]
        )
    return F * (p["PKY6"] + p["PKY7"] * dfz) * p["LKYC"]


def camber_vertical_shift(p: Mapping[str, _F], ref: Ref, F: _F) -> _F:
    """The vertical-shift part of the camber thrust per radian, S_Vyγ/γ [N/rad] at load F
    (``F (PVY3 + PVY4 dfz) LKYC LMUY``, eqs. 4.E28 / MF 5.2's S_Vy; both versions)."""
    return F * (p["PVY3"] + p["PVY4"] * ref.dfz(F)) * p["LKYC"] * p["LMUY"]


def camber_mz_secant(batch: MFParameterBatch, ref: Ref) -> _F:
    """(Mz(gamma=+1 deg) - Mz(gamma=-1 deg)) / (2 deg) at alpha = kappa = 0, FNOMIN."""
    g = cat.GAMMA_MZ_STEP
    o = evaluate(
        batch, col(ref.F0), 0.0, 0.0, np.array([[g, -g]]), col(ref.V), col(ref.p0),
        limits=False, extras=False,
    )  # fmt: skip
    return (o.Mz[:, 0] - o.Mz[:, 1]) / (2 * g)


def _fw_camber(
    p: Mapping[str, _F], ref: Ref, out: dict[str, _F], version: str, batch: MFParameterBatch
) -> None:
    k0 = camber_stiffness(p, ref, ref.F0, version)
    out["camber_stiffness_nom"] = np.abs(k0)
    out["camber_thrust_peak_share"] = safe_div(camber_vertical_shift(p, ref, ref.F0), k0)
    out["camber_stiffness_load_ratio"] = safe_div(camber_stiffness(p, ref, ref.F2, version), k0)
    g = cat.GAMMA_REF
    out["mu_y_camber_change"] = (1 - p["PDY3"] * g**2) - 1.0
    out["ky_camber_change"] = safe_div(kya(p, ref, ref.F0, gamma=g), kya(p, ref, ref.F0)) - 1
    out["camber_mz_stiffness"] = camber_mz_secant(batch, ref)
    out["alpha_peak_asym_camber"] = camber_peak_asymmetry(p, ref, g, version) - (
        camber_peak_asymmetry(p, ref, 0.0, version)
    )


def camber_peak_asymmetry(p: Mapping[str, _F], ref: Ref, gamma: float, version: str) -> _F:
    """Peak-slip asymmetry ``(a- - a+)/(a- + a+)`` of Fy0(alpha) at FNOMIN and camber
    ``gamma`` [rad] (a+/a-: the peak slip magnitudes on the alpha > 0 / < 0 branches)."""
    c = lateral_at_camber(p, ref, ref.F0, gamma, version)
    return pure_characteristics(c, None, +1)["asym"]


def vertical_q(p: Mapping[str, _F], ref: Ref) -> tuple[_F, _F]:
    """``(q1^2, q2)`` of ``Fz = Fz0 (q1 rho/R0 + q2 (rho/R0)^2)`` (notes §1.9)."""
    S = (p["VERTICAL_STIFFNESS"] * ref.R0 / ref.F0) ** 2
    return S - 4 * p["Q_FZ2"], p["Q_FZ2"]


def _cz_tangent(q1s: _F, q2: _F, ref: Ref, load_ratio: float, y: _F | float = 1.0) -> _F:
    """Tangent stiffness dFz/drho [N/m] at ``load_ratio * FNOMIN`` with pressure factor y."""
    with np.errstate(invalid="ignore"):
        q1s = np.where(q1s < 0, np.nan, q1s)
        return (ref.F0 / ref.R0) * y * np.sqrt(q1s + 4 * q2 * load_ratio / y)


def _fw_vertical(p: Mapping[str, _F], ref: Ref, out: dict[str, _F]) -> None:
    q1s, q2 = vertical_q(p, ref)
    c0 = _cz_tangent(q1s, q2, ref, 1.0)
    out["cz_nom"] = c0
    out["cz_progressivity"] = safe_div(c0, _cz_tangent(q1s, q2, ref, cat.SECOND_LOAD_FACTOR))


def _fw_pressure(p: Mapping[str, _F], ref: Ref, out: dict[str, _F]) -> None:
    dpi = cat.PRESSURE_STEP
    out["ky_pressure_change"] = safe_div(kya(p, ref, ref.F0, dpi), kya(p, ref, ref.F0)) - 1
    c0 = pure_characteristics(lateral(p, ref, ref.F0), None, +1)
    cp = pure_characteristics(lateral(p, ref, ref.F0, dpi), None, +1)
    out["mu_y_pressure_change"] = safe_div(cp["mu"], c0["mu"]) - 1
    lon0, lonp = longitudinal(p, ref, ref.F0), longitudinal(p, ref, ref.F0, dpi)
    out["kx_pressure_change"] = safe_div(lonp.K, lon0.K) - 1
    x0 = pure_characteristics(lon0, cat.KAPPA_LIMIT, -1)
    xp = pure_characteristics(lonp, cat.KAPPA_LIMIT, -1)
    out["mu_x_pressure_change"] = safe_div(xp["mu"], x0["mu"]) - 1
    q1s, q2 = vertical_q(p, ref)
    y = 1 + p["PFZ1"] * dpi
    out["cz_pressure_change"] = safe_div(
        _cz_tangent(q1s, q2, ref, 1.0, y), _cz_tangent(q1s, q2, ref, 1.0)
    ) - 1  # fmt: skip
    out["trail_pressure_change"] = (1 - p["PPZ1"] * dpi) - 1.0
    out["c_rr_pressure_change"] = (1 + dpi) ** p["QSY8"] - 1


def _relaxation(p: Mapping[str, _F], ref: Ref, F: _F, version: str) -> tuple[_F, _F]:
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
    sy = np.abs(safe_div(kya(p, ref, F), Cy))
    sx = np.abs(safe_div(longitudinal(p, ref, F).K, Cx))
    return sy, sx


def _fw_relaxation(p: Mapping[str, _F], ref: Ref, out: dict[str, _F], version: str) -> None:
    sy0, sx0 = _relaxation(p, ref, ref.F0, version)
    sy2, sx2 = _relaxation(p, ref, ref.F2, version)
    out["sigma_y_nom"] = sy0
    out["sigma_y_load_ratio"] = safe_div(sy2, sy0)
    out["sigma_x_nom"] = sx0
    out["sigma_x_load_ratio"] = safe_div(sx2, sx0)


def low_load_fz(p: Mapping[str, _F], F: _F) -> _F:
    """The load the rolling resistance sees: MFeval's ``F^2 / FZMIN`` below FZMIN."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(p["FZMIN"] > F, F * (F / p["FZMIN"]), F)


def c_rr_parts(p: Mapping[str, _F], ref: Ref, F: _F, version: str) -> tuple[_F, _F]:
    """Rolling-resistance coefficient split as ``factor * (QSY1 + QSY2 Fx/Fz0 + ...)``.

    Returns ``(factor, fx_term)``: ``c_rr(F, v) = factor (QSY1 + fx_term + QSY3 v + QSY4 v^4)``
    with ``-My = c_rr R0 F`` (eq. A48 for 6.x, MF 5.2 manual; MFeval low-load reduction
    below FZMIN included).
    """
    Fx = curve(longitudinal(p, ref, F), np.zeros(np.shape(F)))
    Fz = low_load_fz(p, F)
    if version == "5.2":
        factor = p["LMY"] * Fz / F
    else:
        factor = p["LMY"] * (ref.F0 / F) * (Fz / ref.F0) ** p["QSY7"]
    return factor, p["QSY2"] * Fx / ref.F0


def _c_rr(p: Mapping[str, _F], ref: Ref, F: _F, v: float, version: str) -> _F:
    factor, fx_term = c_rr_parts(p, ref, F, version)
    return factor * (p["QSY1"] + fx_term + p["QSY3"] * abs(v) + p["QSY4"] * v**4)


def _fw_rolling(p: Mapping[str, _F], ref: Ref, out: dict[str, _F], version: str) -> None:
    c1 = _c_rr(p, ref, ref.F0, 1.0, version)
    out["c_rr_nom"] = c1
    out["c_rr_speed_ratio"] = safe_div(_c_rr(p, ref, ref.F0, cat.SPEED_FACTOR, version), c1)
    if version != "5.2":
        out["c_rr_load_ratio"] = safe_div(_c_rr(p, ref, ref.F2, 1.0, version), c1)


def forward(
    p: Mapping[str, _F], version: str, blocks: Sequence[str], batch: MFParameterBatch | None
) -> dict[str, _F]:
    """CVs of the given translation blocks for parameter dict ``p`` (arrays (B,))."""
    ref = Ref(p)
    out: dict[str, _F] = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for blk in blocks:
            if blk == "lateral":
                _fw_pure(p, ref, out, PURE_FY)
            elif blk == "longitudinal":
                _fw_pure(p, ref, out, PURE_FX)
            elif blk == "combined":
                _fw_combined(p, ref, out)
            elif blk == "aligning":
                fw_aligning(p, ref, out)
            elif blk == "camber":
                if batch is None:
                    batch = MFParameterBatch(version, dict(p))
                _fw_camber(p, ref, out, version, batch)
            elif blk == "kappa_induced":
                fw_kappa_induced(p, ref, out, version)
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
