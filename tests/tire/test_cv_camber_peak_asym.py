"""The camber change of the F_y peak-slip asymmetry (``alpha_peak_asym_camber`` → PEY4; the MF
term that sets most of issue 22's corpus floors, ``docs/corpus-floor.md``) against the MF model
itself: the peak slips a+ and a- are read off dense pure-slip F_y(α) curves of
:func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden outputs elsewhere) at
FNOMIN, γ = 0 and γ = 3 deg. ISO-W, SI units (rad)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

ALPHA = np.linspace(-0.5, 0.5, 100001)  # step 1e-5 rad
GAMMA = math.radians(3.0)
KEPT = ["camber_stiffness_nom", "camber_stiffness_load_ratio", "mu_y_camber_change",
        "ky_camber_change", "camber_thrust_peak_share", "ky_nom", "mu_y_nom",
        "alpha_peak_norm", "alpha_peak_asym_nom", "fy_peak_asym_nom", "camber_mz_stiffness",
        "fy_kappa_induced_camber"]  # fmt: skip


def _asymmetry_from_curve(tire: MFParameterBatch, gamma: float) -> float:
    """(a- - a+)/(a- + a+) from the two extrema of F_y over α (a± = |α| at each extremum)."""
    p = tire.values
    fy = evaluate(tire, p["FNOMIN"][0], 0.0, ALPHA[None, :], gamma, p["LONGVL"][0],
                  p["NOMPRES"][0], limits=False, extras=False).Fy[0]  # fmt: skip
    i_max, i_min = int(np.argmax(fy)), int(np.argmin(fy))
    a_pos, a_neg = (abs(ALPHA[i]) for i in sorted((i_max, i_min), key=lambda i: -ALPHA[i]))
    assert ALPHA[i_max] * ALPHA[i_min] < 0  # one extremum on each branch
    return (a_neg - a_pos) / (a_neg + a_pos)


def _change_from_curves(tire: MFParameterBatch) -> float:
    return _asymmetry_from_curve(tire, GAMMA) - _asymmetry_from_curve(tire, 0.0)


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_the_cv_is_the_asymmetry_change_read_off_the_curves(path):
    """Both samples carry a PEY4 (3.96, -49.9) that makes the change clearly non-zero."""
    tire = read_tir(path).to_batch()
    got = float(mf_to_cv(tire, ["alpha_peak_asym_camber"])[0, 0])
    assert got == pytest.approx(_change_from_curves(tire), abs=2e-4)
    assert got > 0.03


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
@pytest.mark.parametrize("target", [0.0, 0.1])
def test_setting_it_moves_only_pey4(path, target):
    """A new change is read back off the curves; the camber CVs and the γ = 0 curve keep
    their values (PEY4 only acts through γ)."""
    tire = read_tir(path).to_batch()
    res = cv_to_mf(np.array([[target]]), tire, ["alpha_peak_asym_camber"])
    assert res.feasible[0], res.reasons
    new = res.params
    assert _change_from_curves(new) == pytest.approx(target, abs=2e-4)
    np.testing.assert_allclose(mf_to_cv(new, KEPT)[0], mf_to_cv(tire, KEPT)[0], rtol=1e-9)
    changed = [k for k in new.values if not np.array_equal(new.values[k], tire.values[k])]
    assert "PEY4" in changed
    # QDZ8 keeps the camber Mz stiffness, RVY3 the camber share of the κ-induced side force
    assert set(changed) <= {"PEY4", "QDZ8", "RVY3"}


def test_a_curvature_of_zero_refuses_a_change_naming_the_cv():
    """E = 0 (PEY1 = PEY2 = 0): the asymmetry factor moves no peak, so only the tire's own
    value is reachable; anything else is refused with the reason."""
    tire = read_tir(MF61_TIR).to_batch()
    p = {k: np.array(v, copy=True) for k, v in tire.values.items()}
    p["PEY1"][:] = 0.0
    p["PEY2"][:] = 0.0
    flat = MFParameterBatch(tire.version, p)
    own = float(mf_to_cv(flat, ["alpha_peak_asym_camber"])[0, 0])
    res = cv_to_mf(np.array([[own], [own + 0.05]]), flat, ["alpha_peak_asym_camber"])
    assert res.feasible.tolist() == [True, False]
    assert "alpha_peak_asym_camber" in res.reasons[1] and "curvature" in res.reasons[1]


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
@pytest.mark.parametrize("gamma_deg", [-3.0, 0.0, 3.0])
def test_the_camber_curve_coefficients_give_the_models_force(path, gamma_deg):
    """``lateral_at_camber`` (the coefficients the CV is read from) reproduces F_y(α) of
    ``evaluate`` at camber, both branches (pure slip, FNOMIN, NOMPRES)."""
    from sim.tire.cv_common import Ref
    from sim.tire.cv_pure_slip import curve, lateral_at_camber

    tire = read_tir(path).to_batch()
    p = {k: np.asarray(v, dtype=float) for k, v in tire.values.items()}
    ref = Ref(p)
    gamma = math.radians(gamma_deg)
    alpha = np.linspace(-0.3, 0.3, 601)
    c = lateral_at_camber(p, ref, ref.F0, gamma, tire.version)
    fy = curve(c, alpha[None, :] * np.ones((1, 1)))[0]
    ref_fy = evaluate(tire, p["FNOMIN"][0], 0.0, alpha[None, :], gamma, p["LONGVL"][0],
                      p["NOMPRES"][0], limits=False, extras=False).Fy[0]  # fmt: skip
    np.testing.assert_allclose(fy, ref_fy, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref_fy)))
