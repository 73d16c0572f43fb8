"""The κ-induced side-force CVs (sim.tire.cv_kappa_induced) against the MF model itself.

The references are :func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden
outputs in tests/tire/test_magic_formula*.py): odd parts of F_y in κ read off dense
evaluations, and S_Vyκ isolated as ``F_y(tire) - F_y(tire with RVY1 = RVY2 = RVY3 = 0)``
(``G_yκ F_y0`` does not contain them). ISO-W axes, SI units.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sim.tire import cv_catalogue as cat
from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir

TIRES = Path(__file__).resolve().parents[2].parent / "shared" / "tires"
FILES = {
    "mf61": TIRES / "MagicFormula61_Paramerters.tir",
    "mf62": TIRES / "MagicFormula62_Paramerters.tir",
    "mf52": TIRES / "MagicFormula52_Paramerters.tir",
}
TRUCK = TIRES / "335_65R22_5_G275MSA_40psi.tir"
NAMES = (
    "fy_kappa_induced", "fy_kappa_induced_camber", "fy_kappa_induced_load",
    "kappa_induced_slip_ratio", "kappa_induced_alpha_ratio",
)  # fmt: skip
DEG = math.pi / 180


@pytest.fixture(scope="module")
def tires() -> dict[str, MFParameterBatch]:
    return {k: read_tir(p).to_batch() for k, p in FILES.items()}


def _fy(b: MFParameterBatch, Fz, kappa, alpha, gamma=0.0) -> np.ndarray:
    p = b.values
    return evaluate(b, Fz, kappa, alpha, gamma, p["LONGVL"][0], p["NOMPRES"][0], limits=False,
                    extras=False).Fy[0]  # fmt: skip


def _without_rvy123(b: MFParameterBatch) -> MFParameterBatch:
    values = {k: float(v[0]) for k, v in b.values.items()}
    values.update(RVY1=0.0, RVY2=0.0, RVY3=0.0)
    return MFParameterBatch.from_dict(values)


def _cvs(b: MFParameterBatch) -> dict[str, float]:
    return dict(zip(NAMES, mf_to_cv(b, NAMES)[0], strict=True))


@pytest.mark.parametrize("key", list(FILES))
def test_force_cvs_are_odd_parts_of_fy(tires, key) -> None:
    """Value, camber secant and load change equal the odd parts of evaluate's F_y."""
    b = tires[key]
    c = _cvs(b)
    F0 = b["FNOMIN"][0]
    F2 = cat.SECOND_LOAD_FACTOR * F0
    k, a, g = 0.15, 0.0, 1.0 * DEG  # the catalogue's definitions: α = 0, κ = ±0.15, γ = ±1°
    kap = np.array([[k, -k]])

    def odd(Fz: float, gamma: float) -> float:
        fy = _fy(b, Fz, kap, a, gamma)
        return 0.5 * (fy[0] - fy[1])

    assert c["fy_kappa_induced"] == pytest.approx(odd(F0, 0.0), rel=1e-12, abs=1e-9)
    camber = (odd(F0, g) - odd(F0, -g)) / (2 * g)
    assert c["fy_kappa_induced_camber"] == pytest.approx(camber, rel=1e-12, abs=1e-9)
    load = odd(F2, 0.0) / F2 - odd(F0, 0.0) / F0
    assert c["fy_kappa_induced_load"] == pytest.approx(load, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("key", list(FILES))
def test_ratio_cvs_are_ratios_of_the_induced_force(tires, key) -> None:
    """The two ratios equal S_Vyκ's own ratios, isolated from evaluate."""
    b = tires[key]
    c = _cvs(b)
    zero = _without_rvy123(b)
    F0 = b["FNOMIN"][0]
    kd, k2 = cat.KAPPA_DRIVE, cat.COMBINED_KAPPAS[1]
    kap = np.array([[kd, k2]])
    s = _fy(b, F0, kap, cat.COMBINED_ALPHA) - _fy(zero, F0, kap, cat.COMBINED_ALPHA)
    assert abs(s[1]) > 1.0  # the sample tires have an induced force to measure
    assert c["kappa_induced_slip_ratio"] == pytest.approx(s[0] / s[1], rel=1e-9)
    al = np.array([list(cat.INDUCED_ALPHAS)])
    s = _fy(b, F0, k2, al) - _fy(zero, F0, k2, al)
    assert c["kappa_induced_alpha_ratio"] == pytest.approx(s[1] / s[0], rel=1e-9)


def test_real_values_lie_in_the_default_bounds(tires) -> None:
    for key, b in tires.items():
        for name, v in _cvs(b).items():
            cv = cat.get_cv(name)
            assert cv.lb <= v <= cv.ub, (key, name, v)


def test_camber_cv_sets_the_camber_term(tires) -> None:
    """A larger camber CV makes the odd part grow faster with camber (RVY3 ∝ the CV)."""
    base = tires["mf61"]
    X = np.array([[-3000.0], [0.0], [3000.0]])
    res = cv_to_mf(X, base, ["fy_kappa_induced_camber"])
    assert res.feasible.all(), res.reasons
    rvy3 = res.params["RVY3"]
    assert rvy3[0] < rvy3[1] < rvy3[2]
    # linear: equal steps of the CV give equal steps of RVY3
    assert rvy3[2] - rvy3[1] == pytest.approx(rvy3[1] - rvy3[0], rel=1e-9)
    back = mf_to_cv(res.params, NAMES)
    base_cv = mf_to_cv(base, NAMES)[0]
    for j, name in enumerate(NAMES):
        want = X[:, 0] if name == "fy_kappa_induced_camber" else np.full(3, base_cv[j])
        np.testing.assert_allclose(back[:, j], want, rtol=1e-9, atol=1e-9, err_msg=name)


def test_unrealisable_values_are_infeasible_and_named(tires) -> None:
    base = tires["mf61"]
    a1, a2 = cat.INDUCED_ALPHAS
    res = cv_to_mf(np.array([[0.9 * a1 / a2], [0.5]]), base, ["kappa_induced_alpha_ratio"])
    assert res.feasible.tolist() == [False, True]
    assert "kappa_induced_alpha_ratio" in res.reasons[0]
    kd, k2 = cat.KAPPA_DRIVE, cat.COMBINED_KAPPAS[1]
    res = cv_to_mf(np.array([[0.5 * kd / k2], [0.5]]), base, ["kappa_induced_slip_ratio"])
    assert res.feasible.tolist() == [False, True]
    assert "kappa_induced_slip_ratio" in res.reasons[0]
    truck = read_tir(TRUCK).to_batch()  # RVY1-6 = 0: no induced force can be made
    res = cv_to_mf(np.array([[100.0], [0.0]]), truck, ["fy_kappa_induced"])
    assert not res.feasible[0] and "fy_kappa_induced" in res.reasons[0]
    assert "RVY5" in res.reasons[0]
    assert res.feasible[1], res.reasons[1]


def test_a_linear_slip_shape_still_carries_the_force_cvs(tires) -> None:
    """The slip-shape ratio at its linear limit κ_d/κ₂ (RVY6 -> 0, Chrono's PAC2002 tires)
    with a non-zero induced force: realised (not refused), and the realised tire's S_Vyκ is
    linear in κ (S(κ_d)/S(κ₂) = κ_d/κ₂ read off F_y itself) with the asked odd part."""
    base = tires["mf61"]
    kd, k2 = cat.KAPPA_DRIVE, cat.COMBINED_KAPPAS[1]
    x = np.array([[40.0, 500.0, 0.001, kd / k2, 0.8]])
    res = cv_to_mf(x, base, list(NAMES))
    assert res.feasible[0], res.reasons[0]
    b = res.params
    fz = float(b.values["FNOMIN"][0])
    k = np.array([[kd, k2]])
    svy = _fy(b, fz, k, 0.0) - _fy(_without_rvy123(b), fz, k, 0.0)
    assert svy[0] / svy[1] == pytest.approx(kd / k2, rel=1e-6)
    odd = 0.5 * (_fy(b, fz, np.array([[k2]]), 0.0) - _fy(b, fz, np.array([[-k2]]), 0.0))
    assert odd[0] == pytest.approx(40.0, rel=1e-6)
