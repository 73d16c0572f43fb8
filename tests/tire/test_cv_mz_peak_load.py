"""The load change of the aligning torque's peak slip (``alpha_mz_peak_load_ratio`` → QBZ2, the
trail's stiffness factor over load; the MF term that sets the Chrono van's corpus floor on
every car, ``docs/corpus-floor.md``) against the MF model itself: the slip angle of the
M_z(α > 0) peak is read off dense pure-slip M_z(α) curves of
:func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden outputs elsewhere) at
FNOMIN and 0.5 FNOMIN. ISO-W, SI units (rad)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

ALPHA = np.linspace(1e-5, 0.3, 30000)  # alpha > 0 branch, step 1e-5 rad
KEPT = ["trail_nom", "alpha_mz_zero_nom", "alpha_mz_zero_asym", "alpha_mz_peak_ratio",
        "alpha_trail_max_nom", "trail_reversal_nom", "mz_residual_nom", "mz_fx_lever_nom",
        "trail_load_ratio", "ky_nom", "ky_load_ratio", "mu_y_load_ratio"]  # fmt: skip


def _mz_peak_slip(tire: MFParameterBatch, load_factor: float) -> float:
    """α of the aligning peak on the α > 0 branch: the largest M_z of the sign it has at small
    slip (beyond its sign change M_z reverses; that part is not the peak)."""
    p = tire.values
    mz = evaluate(tire, load_factor * p["FNOMIN"][0], 0.0, ALPHA[None, :], 0.0, p["LONGVL"][0],
                  p["NOMPRES"][0], limits=False, extras=False).Mz[0]  # fmt: skip
    return float(ALPHA[int(np.argmax(mz * np.sign(mz[0])))])


def _ratio_from_curves(tire: MFParameterBatch) -> float:
    return _mz_peak_slip(tire, 0.5) / _mz_peak_slip(tire, 1.0)


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_the_cv_is_the_peak_slip_ratio_read_off_the_curves(path):
    """The brush model puts the peak at 0.75 μ F_z/K_yα: below 1 at half load (K_yα falls
    more slowly than F_z); both samples' CVs agree with their curves."""
    tire = read_tir(path).to_batch()
    got = float(mf_to_cv(tire, ["alpha_mz_peak_load_ratio"])[0, 0])
    assert got == pytest.approx(_ratio_from_curves(tire), abs=1e-3)
    assert 0.5 < got < 1.0


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
@pytest.mark.parametrize("target", [0.8, 1.0])
def test_setting_it_moves_the_second_loads_peak_only(path, target):
    """A new ratio is read back off the curves; the FNOMIN aligning CVs and the trail's load
    ratio keep their values; QBZ1/QBZ2 carry it (QDZ1/QDZ2 keep the trail at α = 0)."""
    tire = read_tir(path).to_batch()
    res = cv_to_mf(np.array([[target]]), tire, ["alpha_mz_peak_load_ratio"])
    assert res.feasible[0], res.reasons
    new = res.params
    assert _ratio_from_curves(new) == pytest.approx(target, abs=1e-3)
    np.testing.assert_allclose(mf_to_cv(new, KEPT)[0], mf_to_cv(tire, KEPT)[0], rtol=1e-8,
                               atol=1e-12)  # fmt: skip
    changed = {k for k in new.values if not np.array_equal(new.values[k], tire.values[k])}
    assert "QBZ2" in changed
    assert changed <= {"QBZ1", "QBZ2", "QDZ1", "QDZ2", "QEZ1", "QEZ4", "QHZ1", "QBZ9", "QDZ6",
                       "SSZ1", "QCZ1", "QDZ8", "RVY3"}  # fmt: skip
