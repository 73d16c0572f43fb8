"""The camber thrust's vertical-shift share (``camber_thrust_peak_share`` → PVY3; issue 22's
corpus floors) against the MF model itself, read off dense pure-slip F_y(α) curves of
:func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden outputs elsewhere) at
FNOMIN: the camber change of an F_y peak is the vertical shift S_Vyγ (the peak factor and the
cornering stiffness change with γ² and |γ| only, the curvature's camber term moves the peak's
slip, not its value), and the camber stiffness is the slope of F_y(α = 0) over γ at γ = 0.
ISO-W, SI units."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

ALPHA = np.linspace(-0.4, 0.4, 40001)  # step 2e-5 rad
GAMMA = math.radians(2.0)
CAMBER = ["camber_stiffness_nom", "camber_stiffness_load_ratio", "mu_y_camber_change",
          "ky_camber_change", "camber_mz_stiffness"]  # fmt: skip


def _fy(tire: MFParameterBatch, alpha: np.ndarray, gamma: float) -> np.ndarray:
    p = tire.values
    return evaluate(tire, p["FNOMIN"][0], 0.0, alpha[None, :], gamma, p["LONGVL"][0],
                    p["NOMPRES"][0], limits=False, extras=False).Fy[0]  # fmt: skip


def _share_from_curves(tire: MFParameterBatch) -> float:
    """(camber change of the α > 0 branch's extremum) / (camber stiffness at α = 0)."""
    peak = [_fy(tire, ALPHA, g)[ALPHA > 0] for g in (GAMMA, -GAMMA)]
    ext = [fy[np.argmax(np.abs(fy))] for fy in peak]
    dpeak = (ext[0] - ext[1]) / (2 * GAMMA)
    h = 1e-5
    slope = (_fy(tire, np.zeros(1), h)[0] - _fy(tire, np.zeros(1), -h)[0]) / (2 * h)
    return float(dpeak / slope)


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_the_cv_is_the_share_read_off_the_curves(path):
    """The samples' PVY3 (-0.336 and MF 5.2's with PHY3) make the share clearly non-zero."""
    tire = read_tir(path).to_batch()
    got = float(mf_to_cv(tire, ["camber_thrust_peak_share"])[0, 0])
    assert got == pytest.approx(_share_from_curves(tire), rel=2e-3)
    assert got > 0.1


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_setting_it_keeps_the_other_camber_cvs(path):
    """A new share is read back off the curves; the camber stiffness at both loads and the
    other camber CVs keep their values."""
    tire = read_tir(path).to_batch()
    res = cv_to_mf(np.array([[0.05]]), tire, ["camber_thrust_peak_share"])
    assert res.feasible[0], res.reasons
    new = res.params
    assert _share_from_curves(new) == pytest.approx(0.05, abs=2e-3)
    np.testing.assert_allclose(mf_to_cv(new, CAMBER)[0], mf_to_cv(tire, CAMBER)[0], rtol=1e-8)
    assert not np.array_equal(new.values["PVY3"], tire.values["PVY3"])
