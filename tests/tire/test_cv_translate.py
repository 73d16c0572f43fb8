"""Tests of the CV <-> MF translation (sim.tire.cv_translate).

Every CV read by ``mf_to_cv`` is checked against an independent evaluation of
the model (:func:`sim.tire.magic_formula.evaluate`: dense slip grids, finite
differences, direct outputs) for all four shared ``.tir`` files, plus the
reference numbers of ``/work/shared/reference/README.md``; ``cv_to_mf`` is
checked by round trips, by rebuilding the shared tires on a neutral base, and
on bad input.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sim.tire import cv_catalogue as cat
from sim.tire.cv_translate import (
    COEFFICIENT_KEPT,
    NEUTRAL_COEFFICIENTS,
    TranslationResult,
    cv_to_mf,
    mf_to_cv,
    neutral_base,
)
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir

TIRES = Path("/work/shared/tires")
FILES = {
    "mf61": TIRES / "MagicFormula61_Paramerters.tir",
    "mf62": TIRES / "MagicFormula62_Paramerters.tir",
    "mf52": TIRES / "MagicFormula52_Paramerters.tir",
    "truck": TIRES / "335_65R22_5_G275MSA_40psi.tir",
}
DEG = math.pi / 180


@pytest.fixture(scope="module")
def tires() -> dict[str, MFParameterBatch]:
    return {k: read_tir(p).to_batch() for k, p in FILES.items()}


def _cvs(b: MFParameterBatch) -> dict[str, float]:
    names = cat.cv_names(b.version)
    return dict(zip(names, mf_to_cv(b, names)[0], strict=True))


def _ev(b: MFParameterBatch, Fz, kappa, alpha, gamma=0.0, P=None, V=None, **kw):
    p = b.values
    V = p["LONGVL"][0] if V is None else V
    P = p["NOMPRES"][0] if P is None else P
    kw.setdefault("extras", False)
    return evaluate(b, Fz, kappa, alpha, gamma, V, P, limits=False, **kw)


def _row(x) -> np.ndarray:
    return np.asarray(x, dtype=float)[None, :]


# ============================================================================ anchors
def test_reference_anchors_mf61(tires) -> None:
    c = _cvs(tires["mf61"])
    ky = cat.get_cv("ky_nom")
    assert c["ky_nom"] == pytest.approx(141694.3, abs=0.05)
    assert ky.to_display(c["ky_nom"]) == pytest.approx(2473.0, abs=0.05)
    assert c["kx_nom"] == pytest.approx(339976.4, abs=0.05)
    F0 = 6752.0
    assert c["mu_y_nom"] * F0 == pytest.approx(6886.6, abs=0.05)
    # the larger peak is the alpha < 0 one, at -6.42 deg (fine search of the README)
    peak = c["alpha_peak_norm"] * c["mu_y_nom"] * F0 / c["ky_nom"]
    a_neg = peak * (1 + c["alpha_peak_asym_nom"])
    assert a_neg / DEG == pytest.approx(6.42, abs=0.005)
    assert c["fy_peak_asym_nom"] < 0  # |F+| < |F-|
    assert c["fy_offset_nom"] == pytest.approx(-158.0, abs=0.05)
    # Fx peaks: +8410.2 N (drive) and -7439.4 N (brake)
    fmax = c["mu_x_nom"] * F0
    assert fmax == pytest.approx(8410.2, abs=0.05)
    f_brake = fmax * (1 - c["fx_peak_asym_nom"]) / (1 + c["fx_peak_asym_nom"])
    assert f_brake == pytest.approx(7439.4, abs=0.05)


def test_reference_anchors_mf52(tires) -> None:
    c = _cvs(tires["mf52"])
    assert cat.get_cv("ky_nom").to_display(c["ky_nom"]) == pytest.approx(1240.95, abs=0.005)
    assert c["kx_nom"] == pytest.approx(157021.8, abs=0.05)


# ============================================================================ CVs vs evaluate
@pytest.mark.parametrize("key", list(FILES))
def test_lateral_and_longitudinal_cvs_match_evaluate(tires, key) -> None:
    b = tires[key]
    c = _cvs(b)
    F0 = b["FNOMIN"][0]
    F2 = cat.SECOND_LOAD_FACTOR * F0
    step = 5e-6
    a = np.arange(-0.55, 0.55 + step / 2, step)[None, :]
    k = np.arange(-0.8, 0.8 + step / 2, step)[None, :]

    def peaks(x, y):
        pos, neg = x > 0, x < 0
        ip, i_n = np.argmax(np.abs(np.where(pos, y, 0))), np.argmax(np.abs(np.where(neg, y, 0)))
        return x[ip], x[i_n], y[ip], y[i_n]

    for what, grid, kx, kmu, kpk, kas, kpa, klim, koff, ratios in (
        ("Fy", a, "ky_nom", "mu_y_nom", "alpha_peak_norm", "alpha_peak_asym_nom",
         "fy_peak_asym_nom", "fy_limit_ratio_nom", "fy_offset_nom",
         ("ky_load_ratio", "mu_y_load_ratio", "alpha_peak_load_ratio")),
        ("Fx", k, "kx_nom", "mu_x_nom", "kappa_peak_norm", "kappa_peak_asym_nom",
         "fx_peak_asym_nom", "fx_limit_ratio_nom", "fx_offset_nom",
         ("kx_load_ratio", "mu_x_load_ratio", "kappa_peak_load_ratio")),
    ):  # fmt: skip
        lat = what == "Fy"

        def curve(F, slip, lat=lat):
            o = _ev(b, F, 0.0, slip, 0.0) if lat else _ev(b, F, slip, 0.0, 0.0)
            return (o.Fy if lat else o.Fx)[0], (o.Kya if lat else o.Kxk)[0]

        y, K = curve(F0, grid)
        xp, xn, yp, yn = peaks(grid[0], y)
        assert c[kx] == pytest.approx(abs(K[0]), rel=1e-12)
        assert c[kmu] * F0 == pytest.approx(np.abs(y).max(), rel=1e-8)
        peak = c[kpk] * c[kmu] * F0 / c[kx]
        a_pos, a_neg = peak * (1 - c[kas]), peak * (1 + c[kas])
        assert a_pos == pytest.approx(xp, abs=2e-5)
        assert a_neg == pytest.approx(-xn, abs=2e-5)
        assert c[kpa] == pytest.approx((abs(yp) - abs(yn)) / (abs(yp) + abs(yn)), abs=1e-9)
        if lat:  # limit at 2.5 x the alpha>0 peak slip, ratio to that peak
            yl, _ = curve(F0, np.array([[a_pos, cat.ALPHA_LIMIT_FACTOR * a_pos]]))
            assert yl[0] == pytest.approx(yp, rel=1e-9)
            assert c[klim] == pytest.approx(yl[1] / yl[0], rel=1e-10)
        else:  # locked wheel, ratio to the brake peak
            yl, _ = curve(F0, np.array([[-a_neg, cat.KAPPA_LIMIT]]))
            assert yl[0] == pytest.approx(yn, rel=1e-9)
            assert c[klim] == pytest.approx(yl[1] / yl[0], rel=1e-10)
        y0, _ = curve(F0, np.zeros((1, 1)))
        assert c[koff] == pytest.approx(y0[0], abs=1e-8)
        # second load
        y2, K2 = curve(F2, grid)
        xp2, xn2, _yp2, _yn2 = peaks(grid[0], y2)
        assert c[ratios[0]] == pytest.approx(K2[0] / K[0], rel=1e-12)
        assert c[ratios[1]] == pytest.approx(np.abs(y2).max() / F2 / c[kmu], rel=1e-8)
        assert c[ratios[2]] == pytest.approx(0.5 * (xp2 - xn2) / peak, abs=3e-5 / peak)


@pytest.mark.parametrize("key", list(FILES))
def test_aligning_cvs_match_evaluate(tires, key) -> None:
    b = tires[key]
    c = _cvs(b)
    p = b.values
    F0 = p["FNOMIN"][0]
    o0 = _ev(b, F0, 0.0, np.array([[0.0, cat.ALPHA_MZR_REF]]))
    assert c["trail_nom"] == pytest.approx(o0.t[0, 0], rel=1e-12)
    assert c["mz_residual_nom"] == pytest.approx(o0.Mzr[0, 0], abs=1e-9)
    if abs(o0.Mzr[0, 0]) > 1e-3:
        assert c["mzr_decay_nom"] == pytest.approx(o0.Mzr[0, 1] / o0.Mzr[0, 0], rel=1e-10)
    a_lin = c["mu_y_nom"] * F0 / c["ky_nom"]
    z_mean = c["alpha_mz_zero_nom"] * a_lin
    a_t = c["alpha_trail_max_nom"]
    z_pos = z_mean * (1 - c["alpha_mz_zero_asym"]) + a_t
    z_neg = z_mean * (1 + c["alpha_mz_zero_asym"]) - a_t
    m_pos = c["alpha_mz_peak_ratio"] * a_lin
    step = 2e-5
    a = np.arange(-0.7, 0.7 + step / 2, step)
    o = _ev(b, F0, 0.0, a[None, :])
    mz, t = o.Mz[0], o.t[0]
    pk = np.abs(mz).max()
    pos = a > 0
    i = np.argmax(np.where(pos, mz, -np.inf))  # ISO-W: Mz > 0 for alpha > 0
    assert a[i] == pytest.approx(m_pos, abs=2 * step)
    after = np.flatnonzero(pos & (a > a[i]) & (mz <= 0))[0]
    assert a[after - 1] <= z_pos + 1e-12 <= a[after] + 1e-12
    j = np.argmin(np.where(~pos, mz, np.inf))
    before = np.flatnonzero((a < a[j]) & (mz >= 0))[-1]
    assert a[before] - 1e-12 <= -z_neg <= a[before + 1] + 1e-12
    oz = _ev(b, F0, 0.0, np.array([[z_pos, -z_neg]]))
    assert np.abs(oz.Mz[0]).max() < 1e-8 * pk
    near = np.abs(a) < 10 * DEG
    assert a[near][np.argmax(t[near])] == pytest.approx(a_t, abs=2 * step)
    assert c["trail_reversal_nom"] == pytest.approx(math.cos(0.5 * math.pi * p["QCZ1"][0]))
    # trail at the second load
    o2 = _ev(b, cat.SECOND_LOAD_FACTOR * F0, 0.0, 0.0)
    assert c["trail_load_ratio"] == pytest.approx(o2.t[0] / o0.t[0, 0], rel=1e-12)
    # lever arm: Mz at alpha = 0 changes by R0 LS Fx(0) per unit SSZ1 (the s Fx term)
    dz = 1e-3
    o_s = _ev(b.replace(SSZ1=p["SSZ1"] + dz), F0, 0.0, 0.0)
    o_b = _ev(b, F0, 0.0, 0.0)
    ds_fx = (o_s.Mz[0] - o_b.Mz[0]) / (dz * p["UNLOADED_RADIUS"][0] * p["LS"][0])
    assert ds_fx == pytest.approx(o_b.Fx[0], abs=1e-6)
    s0 = p["UNLOADED_RADIUS"][0] * (p["SSZ1"][0] + p["SSZ2"][0] * o_b.Fy[0] / F0) * p["LS"][0]
    assert c["mz_fx_lever_nom"] == pytest.approx(s0, abs=1e-15)


@pytest.mark.parametrize("key", list(FILES))
def test_camber_cvs_match_evaluate(tires, key) -> None:
    b = tires[key]
    c = _cvs(b)
    F0 = b["FNOMIN"][0]
    h = 1e-4
    g = cat.GAMMA_REF
    for F, k in ((F0, 1.0), (cat.SECOND_LOAD_FACTOR * F0, c["camber_stiffness_load_ratio"])):
        o = _ev(b, F, 0.0, 0.0, np.array([[h, -h]]))
        fd = (o.Fy[0, 0] - o.Fy[0, 1]) / (2 * h)
        assert c["camber_stiffness_nom"] * k == pytest.approx(abs(fd), rel=0.02)
    o = _ev(b, F0, 0.0, 0.0, np.array([[0.0, g]]))
    assert c["mu_y_camber_change"] == pytest.approx(o.muy[0, 1] / o.muy[0, 0] - 1, abs=1e-14)
    assert c["ky_camber_change"] == pytest.approx(o.Kya[0, 1] / o.Kya[0, 0] - 1, abs=1e-14)
    gs = cat.GAMMA_MZ_STEP
    o = _ev(b, F0, 0.0, 0.0, np.array([[gs, -gs]]))
    assert c["camber_mz_stiffness"] == pytest.approx((o.Mz[0, 0] - o.Mz[0, 1]) / (2 * gs))


def _cz_tangent(b: MFParameterBatch, F: float, P: float | None = None) -> float:
    """dFz/drho from evaluate's deflection, static (omega = 0), force coupling switched off."""
    nf = b.replace(Q_FCX=0.0, Q_FCY=0.0)
    d = 1e-3 * F
    o = _ev(nf, np.array([[F - d, F + d]]), 0.0, 0.0, 0.0, P=P, omega=0.0, extras=True)
    return 2 * d / (o.rho[0, 1] - o.rho[0, 0])


@pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning")  # PTY2 = 0 (truck file)
@pytest.mark.parametrize("key", list(FILES))
def test_vertical_relaxation_rolling_combined_match_evaluate(tires, key) -> None:
    b = tires[key]
    c = _cvs(b)
    p = b.values
    F0 = p["FNOMIN"][0]
    F2 = cat.SECOND_LOAD_FACTOR * F0
    cz0 = _cz_tangent(b, F0)
    assert c["cz_nom"] == pytest.approx(cz0, rel=1e-6)
    assert c["cz_progressivity"] == pytest.approx(cz0 / _cz_tangent(b, F2), rel=1e-6)
    o = _ev(b, np.array([[F0, F2]]), 0.0, 0.0, extras=True)
    assert c["sigma_y_nom"] == pytest.approx(o.sigmay[0, 0], rel=1e-12, abs=1e-15)
    assert c["sigma_x_nom"] == pytest.approx(o.sigmax[0, 0], rel=1e-12, abs=1e-15)
    if o.sigmay[0, 0] > 0:
        assert c["sigma_y_load_ratio"] == pytest.approx(o.sigmay[0, 1] / o.sigmay[0, 0])
        assert c["sigma_x_load_ratio"] == pytest.approx(o.sigmax[0, 1] / o.sigmax[0, 0])
    R0, V = p["UNLOADED_RADIUS"][0], p["LONGVL"][0]
    My = _ev(b, F0, 0.0, 0.0, V=np.array([[V, cat.SPEED_FACTOR * V]])).My[0]
    assert c["c_rr_nom"] == pytest.approx(-My[0] / (R0 * F0), rel=1e-12)
    assert c["c_rr_speed_ratio"] == pytest.approx(My[1] / My[0], rel=1e-12)
    if b.version != "5.2":
        My2 = _ev(b, F2, 0.0, 0.0).My[0]
        assert c["c_rr_load_ratio"] == pytest.approx((My2 / F2) / (My[0] / F0), rel=1e-12)
    ka, kb = cat.COMBINED_KAPPAS
    kap = np.array([[0.0, ka, -ka, kb, -kb]])
    fy = _ev(b, F0, kap, cat.COMBINED_ALPHA).Fy[0]
    assert c["fy_kappa_loss_1"] == pytest.approx(1 - (fy[1] + fy[2]) / (2 * fy[0]), abs=1e-12)
    assert c["fy_kappa_loss_2"] == pytest.approx(1 - (fy[3] + fy[4]) / (2 * fy[0]), abs=1e-12)
    fy0 = _ev(b, F0, kap, 0.0).Fy[0]  # the kappa-induced force is read at alpha = 0
    assert c["fy_kappa_induced"] == pytest.approx(0.5 * (fy0[3] - fy0[4]), abs=1e-8)
    al = np.array([[0.0, *cat.COMBINED_ALPHAS]])
    fx = _ev(b, F0, cat.COMBINED_KAPPA, al).Fx[0]
    assert c["fx_alpha_loss_1"] == pytest.approx(1 - fx[1] / fx[0], abs=1e-12)
    assert c["fx_alpha_loss_2"] == pytest.approx(1 - fx[2] / fx[0], abs=1e-12)


@pytest.mark.parametrize("key", ["mf61", "mf62"])
def test_pressure_cvs_match_evaluate(tires, key) -> None:
    b = tires[key]
    c = _cvs(b)
    p = b.values
    F0, p0 = p["FNOMIN"][0], p["NOMPRES"][0]
    pp = p0 * (1 + cat.PRESSURE_STEP)
    step = 5e-6
    a = np.arange(-0.4, 0.4, step)[None, :]
    k = np.arange(-0.6, 0.6, step)[None, :]
    ly0, lyp = _ev(b, F0, 0.0, a, P=p0), _ev(b, F0, 0.0, a, P=pp)
    lx0, lxp = _ev(b, F0, k, 0.0, P=p0), _ev(b, F0, k, 0.0, P=pp)
    assert c["ky_pressure_change"] == pytest.approx(lyp.Kya[0, 0] / ly0.Kya[0, 0] - 1, abs=1e-13)
    assert c["kx_pressure_change"] == pytest.approx(lxp.Kxk[0, 0] / lx0.Kxk[0, 0] - 1, abs=1e-13)
    ratio = np.abs(lyp.Fy).max() / np.abs(ly0.Fy).max() - 1
    assert c["mu_y_pressure_change"] == pytest.approx(ratio, abs=1e-8)
    ratio = np.abs(lxp.Fx).max() / np.abs(lx0.Fx).max() - 1
    assert c["mu_x_pressure_change"] == pytest.approx(ratio, abs=1e-8)
    o = _ev(b, F0, 0.0, 0.0, P=np.array([[p0, pp]]))
    assert c["trail_pressure_change"] == pytest.approx(o.t[0, 1] / o.t[0, 0] - 1, abs=1e-13)
    assert c["c_rr_pressure_change"] == pytest.approx(o.My[0, 1] / o.My[0, 0] - 1, abs=1e-13)
    cz = _cz_tangent(b, F0, pp) / _cz_tangent(b, F0, p0) - 1
    assert c["cz_pressure_change"] == pytest.approx(cz, abs=1e-6)


# ============================================================================ round trips
def _previous_box(names):
    """The bounds first set around the MF 6.1 sample (``cat.PREVIOUS_BOUNDS``) as arrays."""
    return (np.array([cat.PREVIOUS_BOUNDS[n][0] for n in names]),
            np.array([cat.PREVIOUS_BOUNDS[n][1] for n in names]))  # fmt: skip


@pytest.mark.parametrize(("key", "share"), [("mf61", 0.15), ("mf52", 0.10)])
def test_feasible_share_of_the_fitted_defaults(tires, key, share) -> None:
    """Uniform vectors over all CVs in the corpus-fitted defaults are realisable less often
    than in the previous box (ADR 0018: 21 % on the MF 6.1 sample, 15 % on MF 5.2, measured
    with 1000 draws); the validation's 21 CVs on a neutral base: 92 % and 66 %."""
    base = tires[key]
    names = cat.cv_names(base.version)
    lb, ub = cat.default_bounds(names, base.values)
    X = lb + (ub - lb) * np.random.default_rng(1).random((1000, len(names)))
    assert cv_to_mf(X, base, names).feasible.mean() >= share


@pytest.mark.parametrize("key", ["mf61", "mf52"])
def test_random_round_trip(tires, key) -> None:
    """mf_to_cv(cv_to_mf(x)) == x for 1000 random feasible CV vectors in the previous box.

    Uniform vectors are drawn in batches of 500 (seeded) until 1000 are feasible; the
    feasible fraction must be at least 50 %. (The previous box, set around the MF 6.1 sample,
    is mostly realisable; the corpus-fitted defaults are wider: :func:`test_feasible_share`.)
    """
    base = tires[key]
    names = cat.cv_names(base.version)
    lb, ub = _previous_box(names)
    rng = np.random.default_rng(20240613)
    drawn = feasible = 0
    errors = []
    while feasible < 1000:
        X = lb + (ub - lb) * rng.random((500, len(names)))
        res = cv_to_mf(X, base, names)
        assert isinstance(res, TranslationResult)
        assert res.params.size == 500 and res.names == names
        for v in res.params.values.values():
            assert np.isfinite(v).all()
        feas = res.feasible
        assert all((r == "") == f for r, f in zip(res.reasons, feas, strict=True))
        # infeasible individuals get the base tire's parameters
        bad = np.flatnonzero(~feas)
        for k, v in res.params.values.items():
            assert np.array_equal(v[bad], np.full(bad.size, base[k][0]), equal_nan=True), k
        take = np.flatnonzero(feas)[: 1000 - feasible]
        back = mf_to_cv(res.params.take(take), names)
        # relative error; signed CVs that can be ~0 are scaled by 1e-3 of their default range
        scale = np.maximum(np.abs(X[take]), 1e-3 * (ub - lb))
        errors.append(np.abs(back - X[take]) / scale)
        drawn += 500
        feasible += take.size
        assert drawn <= 2000, f"only {feasible} feasible of {drawn}"
    assert feasible / drawn >= 0.5
    err = np.concatenate(errors)
    assert err.shape[0] == 1000
    assert err.max() <= 1e-6, names[int(np.argmax(err.max(axis=0)))]


@pytest.mark.parametrize("key", list(FILES))
def test_own_cvs_reproduce_the_base(tires, key) -> None:
    """Translating a tire's own CVs onto itself returns its parameters."""
    b = tires[key]
    names = cat.cv_names(b.version)
    x = mf_to_cv(b, names)
    names = [n for n, v in zip(names, x[0], strict=True) if np.isfinite(v)]
    res = cv_to_mf(mf_to_cv(b, names), b, names)
    assert res.feasible[0], res.reasons[0]
    for k in b.names():
        assert res.params[k][0] == pytest.approx(b[k][0], rel=1e-7, abs=1e-12), k


@pytest.mark.parametrize("key", list(FILES))
def test_curves_rebuilt_on_neutral_base(tires, key) -> None:
    """cv_to_mf(mf_to_cv(tire)) on a neutral base reproduces Fy, Fx, Mz within 1 % of peak."""
    tire = tires[key]
    names = cat.cv_names(tire.version)
    x = mf_to_cv(tire, names)[0]
    # CVs the file does not define (e.g. no relaxation data: sigma = 0, ratios 0/0) are
    # left to the neutral base
    usable = [
        n
        for n, v in zip(names, x, strict=True)
        if np.isfinite(v) and cat.get_cv(n).physical_lb <= v <= cat.get_cv(n).physical_ub
    ]
    assert set(names) - set(usable) <= {
        "sigma_y_nom", "sigma_y_load_ratio", "sigma_x_nom", "sigma_x_load_ratio",
    }  # fmt: skip
    nb = neutral_base(tire)
    res = cv_to_mf(mf_to_cv(tire, usable), nb, usable)
    assert res.feasible[0], res.reasons[0]
    rebuilt = res.params
    p = tire.values
    F0, V, P = p["FNOMIN"][0], p["LONGVL"][0], p["NOMPRES"][0]
    a = np.linspace(-15, 15, 601)[None, :] * DEG
    k = np.linspace(-0.5, 0.5, 501)[None, :]
    for limits in (False, True):
        o1 = evaluate(tire, F0, 0.0, a, 0.0, V, P, limits=limits, extras=False)
        o2 = evaluate(rebuilt, F0, 0.0, a, 0.0, V, P, limits=limits, extras=False)
        q1 = evaluate(tire, F0, k, 0.0, 0.0, V, P, limits=limits, extras=False)
        q2 = evaluate(rebuilt, F0, k, 0.0, 0.0, V, P, limits=limits, extras=False)
        for y1, y2, what in ((o1.Fy, o2.Fy, "Fy"), (o1.Mz, o2.Mz, "Mz"), (q1.Fx, q2.Fx, "Fx")):
            rel = np.abs(y1 - y2).max() / np.abs(y1).max()
            assert rel < 0.01, (what, limits, rel)


def test_scaling_factors_are_kept_both_ways(tires) -> None:
    """A base with non-unit scaling factors (and LFZO != 1): round trips stay exact."""
    scales = dict(LFZO=1.05, LKY=0.9, LMUY=1.1, LCY=1.02, LEY=0.95, LHY=1.2, LVY=0.8,
                  LKX=1.1, LMUX=0.95, LCX=0.97, LEX=1.05, LHX=0.9, LVX=1.1, LTR=1.1, LRES=0.9,
                  LS=1.2, LKYC=0.9, LKZC=1.1, LXAL=0.9, LYKA=1.1, LVYKA=0.8, LMY=1.1)  # fmt: skip
    base = tires["mf61"].replace(**scales)
    names = cat.cv_names(base.version)
    own = cv_to_mf(mf_to_cv(base, names), base, names)
    assert own.feasible[0], own.reasons[0]
    for k in base.names():
        assert own.params[k][0] == pytest.approx(base[k][0], rel=1e-7, abs=1e-12), k
    for k in scales:
        assert own.params[k][0] == base[k][0]
    lb, ub = _previous_box(names)
    X = lb + (ub - lb) * np.random.default_rng(7).random((200, len(names)))
    res = cv_to_mf(X, base, names)
    assert res.feasible.mean() >= 0.5
    back = mf_to_cv(res.params, names)
    ok = res.feasible
    scale = np.maximum(np.abs(X), 1e-3 * (ub - lb))
    assert (np.abs(back[ok] - X[ok]) / scale[ok]).max() <= 1e-6


def test_neutral_base_properties(tires) -> None:
    like = tires["mf61"]
    nb = neutral_base(like)
    assert nb.version == like.version and nb.size == 1
    for k in ("FNOMIN", "UNLOADED_RADIUS", "WIDTH", "LONGVL", "NOMPRES", "INFLPRES", "FZMAX"):
        assert nb[k][0] == like[k][0], k
    for k in nb.names():
        if k.startswith("L") and k not in ("LONGVL", "LATERAL_STIFFNESS", "LONGITUDINAL_STIFFNESS"):
            assert nb[k][0] == 1.0, k
    for k, v in NEUTRAL_COEFFICIENTS.items():
        assert nb[k][0] == v, k
    c = _cvs(nb)
    for n in (
        "fy_offset_nom",
        "fx_offset_nom",
        "alpha_peak_asym_nom",
        "fy_peak_asym_nom",
        "kappa_peak_asym_nom",
        "fx_peak_asym_nom",
        "mz_residual_nom",
        "fy_kappa_induced",
    ):
        assert c[n] == pytest.approx(0.0, abs=1e-9), n  # fmt: skip
    assert neutral_base(dict(like.row(0))).version == "6.1"


# ============================================================================ semantics
def test_unselected_cvs_and_untouched_blocks_are_inherited(tires) -> None:
    base = tires["mf61"]
    names = cat.cv_names(base.version)
    c0 = mf_to_cv(base, names)[0]
    new_ky = 120000.0
    res = cv_to_mf(np.array([[new_ky]]), base, ["ky_nom"])
    assert res.feasible[0], res.reasons[0]
    c1 = mf_to_cv(res.params, names)[0]
    lb, ub = cat.default_bounds(names)
    for n, v0, v1, lo, hi in zip(names, c0, c1, lb, ub, strict=True):
        if n in COEFFICIENT_KEPT:  # they keep the base's coefficient instead (ADR 0020)
            continue
        expected = new_ky if n == "ky_nom" else v0
        assert v1 == pytest.approx(expected, rel=1e-7, abs=1e-7 * (hi - lo)), n
    for k in ("PHY2", "PVY2", "PVY3", "PEY4", "QBZ2"):  # the COEFFICIENT_KEPT CVs' coefficients
        assert res.params[k][0] == base[k][0], k
    # blocks that do not depend on the lateral force keep the base coefficients bit for bit
    for k in ("VERTICAL_STIFFNESS", "Q_FZ2", "PKX1", "PCX1", "PEX1", "QSY1", "QSY3", "QSY7"):
        assert res.params[k][0] == base[k][0], k
    # coefficients no CV drives are untouched
    for k in ("PKY4", "PEY5", "QBZ4", "QSX3", "LMUY"):
        assert res.params[k][0] == base[k][0], k


def test_batch_is_vectorised_and_base_broadcast(tires) -> None:
    base = tires["mf61"]
    names = ["ky_nom", "mu_y_nom", "alpha_mz_zero_nom", "cz_nom"]
    X = np.array(
        [[100000.0, 1.0, 2.3, 2.5e5], [140000.0, 1.1, 2.6, 3.0e5], [80000.0, 0.9, 2.1, 2e5]]
    )
    res = cv_to_mf(X, base, names)
    assert res.feasible.all(), res.reasons
    for i in range(3):
        single = cv_to_mf(X[i], base, names)
        for k in ("PKY1", "PDY1", "QEZ1", "QBZ1", "VERTICAL_STIFFNESS"):
            assert single.params[k][0] == pytest.approx(res.params[k][i], rel=1e-9), k
    # a batch of B bases and a parameter dict are accepted too
    res_b = cv_to_mf(X, base.take([0, 0, 0]), names)
    assert np.array_equal(res_b.params["PKY1"], res.params["PKY1"])
    res_d = cv_to_mf(X[:1], base.row(0), names)
    assert res_d.params["PKY1"][0] == res.params["PKY1"][0]


def test_infeasible_individual_is_reported_and_finite(tires) -> None:
    base = tires["mf61"]
    names = ["alpha_peak_norm", "fy_limit_ratio_nom", "cz_progressivity"]
    X = np.array([
        [2.4, 0.90, 1.05],   # feasible
        [2.9, 0.60, 1.05],   # a late peak cannot fall to 60 % (needs C >= 2 or E > 1)
        [2.4, 0.90, 1.50],   # progressivity above sqrt(2) needs Q_FZ1^2 < 0
    ])  # fmt: skip
    res = cv_to_mf(X, base, names)
    assert res.feasible.tolist() == [True, False, False]
    assert "fy_limit_ratio_nom" in res.reasons[1]
    assert "cz_progressivity" in res.reasons[2]
    for k, v in res.params.values.items():
        assert np.isfinite(v).all(), k
        assert v[1] == base[k][0] and v[2] == base[k][0], k


# ============================================================================ bad input
def test_nan_cv_raises_naming_cv_and_row(tires) -> None:
    names = ["ky_nom", "mu_y_nom"]
    X = np.array([[1.2e5, 1.0], [1.2e5, np.nan]])
    with pytest.raises(ValueError, match=r"'mu_y_nom'.*row 1"):
        cv_to_mf(X, tires["mf61"], names)
    with pytest.raises(ValueError, match="ky_nom"):
        cv_to_mf(np.array([[np.inf, 1.0]]), tires["mf61"], names)


def test_unknown_or_unrealisable_cv_raises(tires) -> None:
    with pytest.raises(ValueError, match="grip_magic"):
        cv_to_mf(np.array([[1.0]]), tires["mf61"], ["grip_magic"])
    with pytest.raises(ValueError, match="grip_magic"):
        mf_to_cv(tires["mf61"], ["ky_nom", "grip_magic"])
    with pytest.raises(ValueError, match="ky_pressure_change"):
        cv_to_mf(np.array([[0.01]]), tires["mf52"], ["ky_pressure_change"])
    with pytest.raises(ValueError, match="ky_pressure_change"):
        mf_to_cv(tires["mf52"], ["ky_pressure_change"])
    with pytest.raises(ValueError, match="shape"):
        cv_to_mf(np.ones((2, 3)), tires["mf61"], ["ky_nom", "mu_y_nom"])


def test_empty_bounds_raise_naming_cv() -> None:
    with pytest.raises(ValueError, match="kx_nom"):
        cat.validate_cv_selection(["ky_nom", "kx_nom"], [6e4, 2e5], [7e4, 2e5])
