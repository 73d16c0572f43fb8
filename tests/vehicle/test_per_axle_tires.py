"""Per-axle designs (sim.axle_designs): labels, translation onto one base per axle, and the
vehicle physics a front/rear split must show (references: the CVs read back off each tire,
the one-tire evaluation, and the linear single-track model's understeer gradient)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.axle_designs import axle_columns, axle_label, design_tires, split_label
from sim.evaluation import evaluate
from sim.tire.cv_translate import mf_to_cv
from sim.tire.magic_formula import evaluate as mf_evaluate
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE
from tests.paths import MF61_TIR

TIRE = read_tir(MF61_TIR).to_batch()
NAMES = ["ky_nom", "sigma_y_nom"]
OWN = mf_to_cv(TIRE, NAMES)[0]


def test_labels_and_their_errors():
    """A label is the CV or ``<cv>@front|rear``; an unknown axle and a CV given twice for one
    axle are errors naming the label and the axle."""
    assert split_label("ky_nom") == ("ky_nom", None)
    assert split_label("ky_nom@rear") == ("ky_nom", "rear")
    assert (
        axle_label("ky_nom", "both") == "ky_nom" and axle_label("ky_nom", "front") == "ky_nom@front"
    )
    with pytest.raises(ValueError, match="'ky_nom@middle': unknown axle 'middle'"):
        split_label("ky_nom@middle")
    with pytest.raises(ValueError, match="CV 'ky_nom' given twice for the rear axle"):
        axle_columns(["ky_nom", "ky_nom@rear"])
    cols = axle_columns(["mu_y_nom", "ky_nom@rear", "ky_nom@front"])
    assert cols == {
        "front": ([0, 2], ["mu_y_nom", "ky_nom"]),
        "rear": ([0, 1], ["mu_y_nom", "ky_nom"]),
    }


def test_each_axle_tire_carries_its_own_cvs():
    """Read back off each tire: the front tire has the plain and the @front values, the rear
    tire the plain and the @rear values (equal and unequal CV sets per axle)."""
    x = np.array([[OWN[0] * 0.9, OWN[0] * 1.1, OWN[1] * 0.8]])
    (front, rear), ok, why = design_tires(x, TIRE, ["ky_nom@front", "ky_nom@rear", "sigma_y_nom"])
    assert ok.all() and why == [""]
    np.testing.assert_allclose(mf_to_cv(front, NAMES)[0], [OWN[0] * 0.9, OWN[1] * 0.8], rtol=1e-9)
    np.testing.assert_allclose(mf_to_cv(rear, NAMES)[0], [OWN[0] * 1.1, OWN[1] * 0.8], rtol=1e-9)
    x2 = np.array([[OWN[0] * 0.9, OWN[1] * 0.8]])
    (front, rear), ok, _ = design_tires(x2, TIRE, ["ky_nom@front", "sigma_y_nom@rear"])
    assert ok.all()
    np.testing.assert_allclose(mf_to_cv(front, NAMES)[0], [OWN[0] * 0.9, OWN[1]], rtol=1e-9)
    np.testing.assert_allclose(mf_to_cv(rear, NAMES)[0], [OWN[0], OWN[1] * 0.8], rtol=1e-9)
    # one axle only: the other axle's tire is the base tire
    (front, rear), ok, _ = design_tires(x[:, 1:2], TIRE, ["ky_nom@rear"])
    assert ok.all()
    np.testing.assert_allclose(mf_to_cv(front, NAMES)[0], OWN, rtol=1e-12)
    np.testing.assert_allclose(mf_to_cv(rear, NAMES)[0], [OWN[0] * 1.1, OWN[1]], rtol=1e-9)


def test_an_unrealisable_axle_value_is_infeasible_and_named():
    """A non-positive cornering stiffness on the rear only: infeasible, the reason names the
    rear tire and the CV; the front is fine."""
    x = np.array([[OWN[0], -1.0]])
    _tires, ok, why = design_tires(x, TIRE, ["ky_nom@front", "ky_nom@rear"])
    assert not ok[0] and why[0].startswith("rear tire: ") and "ky_nom" in why[0], why


def test_the_same_cvs_on_both_axles_equal_the_one_tire_design():
    """A per-axle design with equal values on both axles is the one-tire design: same OMC
    (the same arithmetic, up to round-off)."""
    x1 = np.array([[OWN[0] * 1.05, OWN[1] * 0.9]])
    x2 = np.hstack([x1, x1])
    labels = ["ky_nom@front", "sigma_y_nom@front", "ky_nom@rear", "sigma_y_nom@rear"]
    maneuvers = ["ramp_steer", "step_steer"]
    one = evaluate(x1, TIRE, DEFAULT_VEHICLE, maneuvers, cv_names=NAMES)
    two = evaluate(x2, TIRE, DEFAULT_VEHICLE, maneuvers, cv_names=labels)
    assert one.names == two.names and np.isfinite(one.omc).sum() >= 15
    np.testing.assert_allclose(two.omc, one.omc, rtol=1e-9, atol=1e-12, equal_nan=True)


def test_front_and_rear_cornering_stiffness_move_the_understeer_gradient_as_the_linear_model():
    """Linear single-track model (Mitschke & Wallentowitz, eq. of the understeer gradient):
    EG = (F_zf/C_f − F_zr/C_r)/g with the axle cornering stiffnesses C at the static axle
    loads and static cambers. Scaling the front tire's K_yα by s (at every load: ky_nom with
    ky_load_ratio held) changes EG by F_zf/(g C_f) (1/s − 1), the rear's by
    −F_zr/(g C_r) (1/s − 1): more rear stiffness, more understeer, more front stiffness,
    less. The double-track model follows within 10 % at the rear and 20 % at the front,
    whose lateral load transfer (57 % of the roll stiffness) lowers the effective axle
    stiffness in the fit band more."""
    s = 1.1
    k0 = OWN[0]
    x = np.array([[k0, k0], [k0 * s, k0], [k0, k0 * s]])
    ev = evaluate(x, TIRE, DEFAULT_VEHICLE, ["ramp_steer"], ["understeer_gradient"],
                  cv_names=["ky_nom@front", "ky_nom@rear"])  # fmt: skip
    eg = ev.omc[:, 0]
    d_front, d_rear = eg[1] - eg[0], eg[2] - eg[0]
    assert d_front < 0 < d_rear, eg
    fzf, fzr = DEFAULT_VEHICLE.static_axle_loads
    v = float(TIRE["LONGVL"][0])
    gf = np.radians(DEFAULT_VEHICLE.static_camber_front_deg)
    gr = np.radians(DEFAULT_VEHICLE.static_camber_rear_deg)
    cf = 2 * abs(float(mf_evaluate(TIRE, fzf / 2, 0.0, 0.0, gf, v).Kya[0]))
    cr = 2 * abs(float(mf_evaluate(TIRE, fzr / 2, 0.0, 0.0, gr, v).Kya[0]))
    g = 9.81
    expect_front = fzf / (g * cf) * (1 / s - 1)
    expect_rear = -fzr / (g * cr) * (1 / s - 1)
    assert d_front == pytest.approx(expect_front, rel=0.20), (d_front, expect_front)
    assert d_rear == pytest.approx(expect_rear, rel=0.10), (d_rear, expect_rear)
