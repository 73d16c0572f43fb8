"""The load change of the drive/brake peak asymmetry (``fx_peak_asym_load`` → PVX2) against
the MF model itself: peaks read off dense pure-slip F_x(κ) curves of
:func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden outputs elsewhere),
at FNOMIN and 0.5 FNOMIN. ISO-W, SI units."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

KAPPA = np.linspace(-0.4, 0.4, 40001)  # step 2e-5: the peaks to ~1e-8 relative


def _pasym(tire: MFParameterBatch, fz: float) -> float:
    """(|F_drive,max| − |F_brake,max|)/(|F_drive,max| + |F_brake,max|) of evaluate's F_x(κ)."""
    p = tire.values
    fx = evaluate(tire, fz, KAPPA[None, :], 0.0, 0.0, p["LONGVL"][0], p["NOMPRES"][0],
                  limits=False, extras=False).Fx[0]  # fmt: skip
    drive, brake = np.max(fx), -np.min(fx)
    return (drive - brake) / (drive + brake)


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_the_cv_is_the_change_of_the_peak_asymmetry_read_off_the_curves(path):
    """``fx_peak_asym_load`` = asymmetry at 0.5 FNOMIN − at FNOMIN, both read off evaluate's
    curves; the MF 5.2 sample's PVX2 = 0.0265 makes it clearly non-zero."""
    tire = read_tir(path).to_batch()
    fnom = float(tire["FNOMIN"][0])
    expect = _pasym(tire, 0.5 * fnom) - _pasym(tire, fnom)
    got = float(mf_to_cv(tire, ["fx_peak_asym_load"])[0, 0])
    assert got == pytest.approx(expect, abs=2e-6)
    if path == MF52_TIR:
        assert got < -0.01


def test_setting_it_moves_the_vertical_shift_and_keeps_the_other_fx_cvs():
    """A new value is realised (read back off the curves) by PVX2, with the second load's
    peak and curvature terms adjusted so that μ_x and the peak slip there stay; the other
    longitudinal CVs keep their values."""
    tire = read_tir(MF61_TIR).to_batch()
    others = ["fx_peak_asym_nom", "mu_x_nom", "mu_x_load_ratio", "kx_nom", "kappa_peak_norm",
              "fx_limit_ratio_nom", "kx_load_ratio", "kappa_peak_load_ratio"]  # fmt: skip
    before = mf_to_cv(tire, others)[0]
    res = cv_to_mf(np.array([[-0.02]]), tire, ["fx_peak_asym_load"])
    assert res.feasible[0], res.reasons
    new = res.params
    fnom = float(tire["FNOMIN"][0])
    assert _pasym(new, 0.5 * fnom) - _pasym(new, fnom) == pytest.approx(-0.02, abs=2e-6)
    np.testing.assert_allclose(mf_to_cv(new, others)[0], before, rtol=1e-9)
    # changed beyond the aligning-torque fixed point's tolerance (QHZ1 is re-solved, ~1e-9)
    changed = {k for k in tire.values
               if not np.allclose(new.values[k], tire.values[k], rtol=1e-8, atol=0.0)}  # fmt: skip
    # the shift's load term, and at the second load the peak factor and curvature that keep
    # μ_x and the peak slip there (FNOMIN's PVX1 stays: dfz = 0 at FNOMIN)
    assert changed == {"PVX2", "PDX2", "PEX2"}, changed
