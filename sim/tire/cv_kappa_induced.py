"""The κ-induced side force S_Vyκ of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the five CVs of the side force a longitudinal slip induces, both directions.
MF 5.2/6.1/6.2 (Pacejka 2012 eqs. 4.E66-4.E67, ISO-W axes, SI units)::

    S_Vyκ = D_Vyκ sin(RVY5 atan(RVY6 κ)) λ_Vyκ
    D_Vyκ = μ_y F_z (RVY1 + RVY2 df_z + RVY3 γ) cos(atan(RVY4 α))

and ``F_y = G_yκ F_y0 + S_Vyκ``. At drive slip of a fraction of a percent (constant-speed
cornering) and with camber, S_Vyκ can be a few percent of the side force, which is what the
validation floor (``benchmarks/validation_floor.py``, ADR 0009) found missing. The CVs:

* ``fy_kappa_induced`` [N]: odd part ``(F_y(α₀, +κ₂) - F_y(α₀, -κ₂))/2`` at α₀ = 0,
  κ₂ = 0.15, γ = 0, FNOMIN -> RVY1. At α = 0 the odd part of ``G_yκ F_y0`` is only that of
  the offsets, so the CV is S_Vyκ itself, the side force of straight braking; at 3° it also
  held ``G_yκ``'s asymmetry (RHY1), which S_Vyκ then carried, amplified by the slip-angle
  decay, into braking (the first version of this block: validation floor 31 % instead of
  5.3 %, ADR 0009);
* ``fy_kappa_induced_camber`` [N/rad]: its secant over γ = ±1° -> RVY3;
* ``fy_kappa_induced_load`` [-]: the change of the odd part per unit load from FNOMIN to the
  second load, ``odd(F₂)/F₂ - odd(F₀)/F₀`` -> RVY2;
* ``kappa_induced_slip_ratio`` [-]: the slip shape ``S(κ_d)/S(κ₂)``, ``S(κ) = sin(RVY5
  atan(RVY6 κ))``, κ_d = 0.005 (drive slip): how early S_Vyκ saturates -> |RVY6| (RVY5 is
  the base's); between κ_d/κ₂ (linear) and 1 (saturated at κ_d) for |RVY5| <= 1;
* ``kappa_induced_alpha_ratio`` [-]: the slip-angle decay ``cos(atan(RVY4 α₂))/cos(atan(RVY4
  α₁))`` at α₁ = 1°, α₂ = 4° -> |RVY4|; between α₁/α₂ and 1.

The two ratios are ratios of S_Vyκ itself (its factors), defined even where D_Vyκ = 0.
The three force CVs are exact relations of :func:`sim.tire.magic_formula.evaluate`
(``limits=False``, NOMPRES, LONGVL); ``F_y`` is affine in (RVY1, RVY2, RVY3), so the inverse
solves a 3×3 linear system per tire once RVY4 (closed form) and RVY6 (a bracketed root on a
log grid) are set.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_common import Feasibility, Ref, col, fmt, grid_root, write
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch

_F = np.ndarray

#: The three force CVs, solved for (in this order) the linear coefficients below.
FORCE_CVS: tuple[str, str, str] = (
    "fy_kappa_induced", "fy_kappa_induced_camber", "fy_kappa_induced_load",
)  # fmt: skip
_LINEAR: tuple[str, str, str] = ("RVY1", "RVY3", "RVY2")
#: Log grid of |RVY6| searched by the inverse of the slip-shape ratio.
_RVY6_GRID = np.logspace(-2.0, 5.0, 141)
#: |RVY6| that realises the linear slip shape (the ratio's lower limit κ_d/κ₂, RVY6 -> 0)
#: when a κ-induced force is asked for: ``S(κ) ≈ RVY5 RVY6 κ`` stays proportional to κ (the
#: ratio is off by ≈ (RVY6 κ₂)² κ_d/κ₂ = 7.5e-10, far inside the read-back tolerance).
#: RVY6 = 0 itself makes S_Vyκ vanish, so with it a linear shape (Chrono's PAC2002 tires)
#: could carry no κ-induced force at all; without a force asked for, RVY6 = 0 is kept.
LINEAR_RVY6 = 1e-3


def slip_shape_ratio(rvy5: _F, rvy6: _F) -> _F:
    """``S(κ_d)/S(κ₂)`` of ``S(κ) = sin(RVY5 atan(RVY6 κ))`` (even in both; limits at 0)."""
    kd, k2 = cat.KAPPA_DRIVE, cat.COMBINED_KAPPAS[1]
    a5, a6 = np.abs(np.asarray(rvy5, dtype=float)), np.abs(np.asarray(rvy6, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = np.arctan(a6 * kd), np.arctan(a6 * k2)
        r = np.where(a5 > 0, np.sin(a5 * t1) / np.sin(a5 * t2), t1 / t2)
    return np.where(a6 > 0, r, kd / k2)


def alpha_decay_ratio(rvy4: _F) -> _F:
    """``cos(atan(RVY4 α₂)) / cos(atan(RVY4 α₁))`` (eq. 4.E67's slip-angle factor)."""
    a1, a2 = cat.INDUCED_ALPHAS
    r4 = np.asarray(rvy4, dtype=float)
    return np.sqrt((1 + (r4 * a1) ** 2) / (1 + (r4 * a2) ** 2))


def _points(ref: Ref) -> tuple[_F, _F, _F, _F]:
    """Operating points (Fz, κ, α, γ), shape (B, 8): value ±κ₂; camber ±κ₂ at ±γ; F₂ ±κ₂."""
    k, g = cat.COMBINED_KAPPAS[1], cat.INDUCED_GAMMA_STEP
    kap = np.array([[k, -k, k, -k, k, -k, k, -k]])
    gam = np.array([[0.0, 0.0, g, g, -g, -g, 0.0, 0.0]])
    F0, F2 = col(ref.F0), col(ref.F2)
    Fz = np.concatenate([F0, F0, F0, F0, F0, F0, F2, F2], axis=1)
    return Fz, kap, np.full((1, 8), cat.INDUCED_ALPHA), gam


def _fy(batch: MFParameterBatch, ref: Ref) -> _F:
    Fz, kap, alpha, gam = _points(ref)
    o = evaluate(batch, Fz, kap, alpha, gam, col(ref.V), col(ref.p0), limits=False, extras=False)
    return o.Fy


def _force_cvs(fy: _F, ref: Ref) -> _F:
    """The three force CVs ``(B, 3)`` from ``F_y`` at :func:`_points` (linear in ``fy``)."""
    odd = 0.5 * (fy[:, 0::2] - fy[:, 1::2])  # value, camber +γ, camber -γ, second load
    value = odd[:, 0]
    camber = (odd[:, 1] - odd[:, 2]) / (2 * cat.INDUCED_GAMMA_STEP)
    load = odd[:, 3] / ref.F2 - value / ref.F0
    return np.stack([value, camber, load], axis=1)


def fw_kappa_induced(p: Mapping[str, _F], ref: Ref, out: dict[str, _F], version: str) -> None:
    """The five κ-induced side-force CVs of parameter dict ``p`` (arrays (B,))."""
    f = _force_cvs(_fy(MFParameterBatch(version, dict(p)), ref), ref)
    for j, name in enumerate(FORCE_CVS):
        out[name] = f[:, j]
    out["kappa_induced_slip_ratio"] = slip_shape_ratio(p["RVY5"], p["RVY6"])
    out["kappa_induced_alpha_ratio"] = alpha_decay_ratio(p["RVY4"])


def _inv_alpha_ratio(p: dict[str, _F], q: _F, feas: Feasibility, active: _F) -> None:
    """|RVY4| from the decay ratio q: ``q² (1 + R² α₂²) = 1 + R² α₁²`` (sign of the base)."""
    a1, a2 = cat.INDUCED_ALPHAS
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.sqrt((1 - q**2) / (q**2 * a2**2 - a1**2))
    r = np.where(q == 1.0, 0.0, r)
    bad = ~((q > a1 / a2) & (q <= 1.0))
    feas.fail(active & bad, lambda i: (
        f"kappa_induced_alpha_ratio={fmt(q[i])} must lie in ({fmt(a1 / a2)}, 1] "
        "(cos(atan(RVY4 alpha)) cannot decay faster)"))  # fmt: skip
    sign = np.where(p["RVY4"] < 0, -1.0, 1.0)
    write(p, {"RVY4": np.where(bad, np.nan, sign * r)}, feas, active)


def _inv_slip_ratio(p: dict[str, _F], r: _F, feas: Feasibility, active: _F) -> None:
    """|RVY6| from the slip-shape ratio for the base's RVY5 (first crossing on a log grid)."""
    r5 = p["RVY5"]
    grid = np.broadcast_to(_RVY6_GRID[None, :], (r.shape[0], _RVY6_GRID.size))

    def h(x: _F) -> _F:
        ex = (slice(None),) + (None,) * (x.ndim - 1)
        return slip_shape_ratio(r5[ex], x) - r[ex]

    x, ok = grid_root(h, grid)
    linear = np.abs(r - cat.KAPPA_DRIVE / cat.COMBINED_KAPPAS[1]) <= 1e-12  # RVY6 -> 0
    x, ok = np.where(linear, 0.0, x), ok | linear
    feas.fail(active & ~ok, lambda i: (
        f"kappa_induced_slip_ratio={fmt(r[i])} cannot be realised with the base's "
        f"RVY5={fmt(r5[i])} (from {fmt(cat.KAPPA_DRIVE / cat.COMBINED_KAPPAS[1])}, linear, "
        "up to 1 for |RVY5| <= 1)"))  # fmt: skip
    sign = np.where(p["RVY6"] < 0, -1.0, 1.0)
    write(p, {"RVY6": np.where(ok, sign * x, np.nan)}, feas, active)


def inv_kappa_induced(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], feas: Feasibility, active: _F, version: str
) -> None:
    """RVY4, RVY6, then RVY1, RVY3, RVY2 of the κ-induced side force from its five CVs."""
    _inv_alpha_ratio(p, t["kappa_induced_alpha_ratio"], feas, active)
    _inv_slip_ratio(p, t["kappa_induced_slip_ratio"], feas, active)
    theta, solvable, none = _solve_forces(p, ref, t, version)
    kd, k2 = cat.KAPPA_DRIVE, cat.COMBINED_KAPPAS[1]
    linear = np.abs(t["kappa_induced_slip_ratio"] - kd / k2) <= 1e-12
    retry = active & ~solvable & ~none & linear & np.isfinite(p["RVY6"])
    if np.any(retry):  # the linear limit with a force asked for: a vanishing RVY6 > 0
        sign = np.where(p["RVY6"] < 0, -1.0, 1.0)
        write(p, {"RVY6": sign * LINEAR_RVY6}, feas, retry)
        th2, sol2, none2 = _solve_forces(p, ref, t, version)
        theta = np.where(retry[:, None], th2, theta)
        solvable, none = np.where(retry, sol2, solvable), np.where(retry, none2, none)
    feas.fail(active & ~solvable & ~none, lambda i: (
        f"fy_kappa_induced={fmt(t['fy_kappa_induced'][i])} needs RVY5, RVY6, LVYKA != 0 "
        "in the base"))  # fmt: skip
    new = {k: np.where(none, p[k], np.where(solvable, theta[:, j], np.nan))
           for j, k in enumerate(_LINEAR)}  # fmt: skip
    write(p, new, feas, active & (solvable | none))


def _solve_forces(
    p: dict[str, _F], ref: Ref, t: Mapping[str, _F], version: str
) -> tuple[_F, _F, _F]:
    """RVY1, RVY3, RVY2 ``(B, 3)`` from the three force CVs (RVY4-6 set), whether the system
    is solvable, and whether no force is asked for where it is not (then any value does)."""
    zero = {k: np.zeros_like(p[k]) for k in _LINEAR}
    rest = _force_cvs(_fy(MFParameterBatch(version, {**p, **zero}), ref), ref)
    cols = []
    for k in _LINEAR:  # F_y is affine in RVY1, RVY3, RVY2: the columns of the system
        unit = {**zero, k: np.ones_like(p[k])}
        cols.append(_force_cvs(_fy(MFParameterBatch(version, {**p, **unit}), ref), ref) - rest)
    M = np.stack(cols, axis=2)  # (B, 3 CVs, 3 coefficients)
    rhs = np.stack([t[n] for n in FORCE_CVS], axis=1) - rest
    scale = np.maximum(np.abs(M).max(axis=(1, 2)), 1e-300)
    det = np.linalg.det(M / scale[:, None, None])
    solvable = np.abs(det) > 1e-12
    safe = np.where(solvable[:, None, None], M, np.eye(3)[None])
    theta = np.linalg.solve(safe, rhs[:, :, None])[:, :, 0]
    # no κ-induced force possible (RVY5, RVY6 or LVYKA = 0): fine if none is asked for
    none = ~solvable & np.all(np.abs(rhs) <= 1e-9 * np.maximum(np.abs(rest), 1.0), axis=1)
    return theta, solvable, none
