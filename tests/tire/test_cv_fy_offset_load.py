"""The load changes of the lateral offset and peak asymmetry (``fy_offset_load`` → PHY2,
``fy_peak_asym_load`` → PVY2; issue 22's corpus floors) against the MF model itself: the
zero-slip force and the two peaks read off dense pure-slip F_y(α) curves of
:func:`sim.tire.magic_formula.evaluate` (checked against MFeval's golden outputs elsewhere), at
FNOMIN and 0.5 FNOMIN, γ = 0. ISO-W, SI units."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

ALPHA = np.linspace(-0.5, 0.5, 50001)  # step 2e-5 rad: the peaks to ~1e-8 relative
OTHERS = ["ky_nom", "mu_y_nom", "alpha_peak_norm", "alpha_peak_asym_nom", "fy_peak_asym_nom",
          "fy_limit_ratio_nom", "fy_offset_nom", "ky_load_ratio", "mu_y_load_ratio",
          "alpha_peak_load_ratio"]  # fmt: skip


def _fy(tire: MFParameterBatch, fz: float, alpha: np.ndarray) -> np.ndarray:
    p = tire.values
    return evaluate(tire, fz, 0.0, alpha[None, :], 0.0, p["LONGVL"][0], p["NOMPRES"][0],
                    limits=False, extras=False).Fy[0]  # fmt: skip


def _offset_per_load(tire: MFParameterBatch, fz: float) -> float:
    return float(_fy(tire, fz, np.zeros(1))[0]) / fz


def _pasym(tire: MFParameterBatch, fz: float) -> float:
    """(|F+| − |F−|)/(|F+| + |F−|): F+ the extremum on the α > 0 branch (catalogue text)."""
    fy = _fy(tire, fz, ALPHA)
    pos, neg = np.abs(fy[ALPHA > 0]).max(), np.abs(fy[ALPHA < 0]).max()
    return float((pos - neg) / (pos + neg))


@pytest.mark.parametrize("path", [MF52_TIR, MF61_TIR], ids=["mf52", "mf61"])
def test_the_cvs_are_the_load_changes_read_off_the_curves(path):
    """Both CVs equal their definitions read off evaluate's curves; the samples' PHY2, PVY2
    (0.0026/0.0082 and 0.0017/0.027) make both clearly non-zero."""
    tire = read_tir(path).to_batch()
    fnom = float(tire["FNOMIN"][0])
    got = mf_to_cv(tire, ["fy_offset_load", "fy_peak_asym_load"])[0]
    offset = _offset_per_load(tire, 0.5 * fnom) - _offset_per_load(tire, fnom)
    pasym = _pasym(tire, 0.5 * fnom) - _pasym(tire, fnom)
    assert got[0] == pytest.approx(offset, rel=1e-9, abs=1e-12)
    assert got[1] == pytest.approx(pasym, abs=2e-6)
    assert abs(got[0]) > 1e-3 and abs(got[1]) > 1e-3


@pytest.mark.parametrize(("name", "value", "changed_by"), [
    ("fy_offset_load", -0.01, "PHY2"),
    ("fy_peak_asym_load", 0.015, "PVY2"),
])  # fmt: skip
def test_setting_one_realises_it_and_keeps_the_other_fy_cvs(name, value, changed_by):
    """A new value is read back off the curves; every other pure lateral CV keeps its value
    (at FNOMIN and the second load), and the coefficient it names changes."""
    tire = read_tir(MF61_TIR).to_batch()
    res = cv_to_mf(np.array([[value]]), tire, [name])
    assert res.feasible[0], res.reasons
    new = res.params
    fnom = float(tire["FNOMIN"][0])
    if name == "fy_offset_load":
        read = _offset_per_load(new, 0.5 * fnom) - _offset_per_load(new, fnom)
        assert read == pytest.approx(value, rel=1e-9)
    else:
        assert _pasym(new, 0.5 * fnom) - _pasym(new, fnom) == pytest.approx(value, abs=2e-6)
    np.testing.assert_allclose(mf_to_cv(new, OTHERS)[0], mf_to_cv(tire, OTHERS)[0], rtol=1e-8,
                               atol=1e-9)  # fmt: skip
    assert not np.array_equal(new.values[changed_by], tire.values[changed_by])


def test_an_offset_beyond_the_second_load_peak_is_refused_by_name():
    """A zero-slip force per unit load above μ_y at the second load cannot be a rising-branch
    point: infeasible, the reason naming the CV."""
    tire = read_tir(MF61_TIR).to_batch()
    res = cv_to_mf(np.array([[2.0], [0.0]]), tire, ["fy_offset_load"])
    assert res.feasible.tolist() == [False, True]
    assert "fy_offset_load" in res.reasons[0]
