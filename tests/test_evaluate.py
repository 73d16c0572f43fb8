"""``sim.evaluate`` (`sim.evaluation.evaluate`): designs in, OMC and per-individual status out.

Contract checks: CV designs and MF batches give the same criteria for the same tire, an
infeasible or failed individual is reported without disturbing the others (their values equal
their single-individual evaluation), missing criteria are NaN with a reason, bad input is
rejected naming what is wrong.
"""

from __future__ import annotations

import numpy as np
import pytest

from sim.evaluation import (
    STATUS_FAILED,
    STATUS_INCOMPLETE,
    STATUS_INFEASIBLE,
    STATUS_OK,
    Evaluation,
    evaluate,
)
from sim.maneuvers.catalogue import maneuver_names
from sim.omc import OMC_CATALOGUE, UnknownOMCError, omc_names
from sim.tire.cv_catalogue import cv_names
from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF61_TIR

#: A small set: a shortened ramp steer (reaches 4 m/s² at ~22 deg) and the step steer it calibrates.
MANEUVERS = [("ramp_steer", {"delta_h_max_deg": 40.0}), "step_steer"]
#: Criteria every normal car has in these two maneuvers (no critical speed, ay_max, ...).
OMC = ["understeer_gradient", "yaw_gain_ramp", "beta_delta_4", "step_yaw_gain",
       "step_ay_response_time", "step_beta_gain"]  # fmt: skip


@pytest.fixture(scope="module")
def base() -> MFParameterBatch:
    return read_tir(MF61_TIR).to_batch()


@pytest.fixture(scope="module")
def base_result(base) -> Evaluation:
    return evaluate(base, maneuvers=MANEUVERS, omc=OMC)


def test_result_unpacks_as_omc_and_status(base, base_result):
    omc, status = evaluate(base, maneuvers=MANEUVERS, omc=OMC)
    assert omc.shape == (1, len(OMC)) and status.tolist() == [STATUS_OK]
    np.testing.assert_array_equal(omc, base_result.omc)
    assert base_result.names == tuple(OMC)
    assert base_result.maneuvers == ("ramp_steer", "step_steer")
    assert base_result.reasons == [""] and base_result.missing.tolist() == [[""] * len(OMC)]
    row = base_result.row(0)
    assert list(row) == OMC and all(isinstance(v, float) for v in row.values())


def test_cv_designs_equal_to_the_base_reproduce_the_base_tire(base, base_result):
    """A CV vector equal to the base's own CVs (every CV of MF 6.1) is the base tire again."""
    own = mf_to_cv(base)
    assert own.shape == (1, len(cv_names("6.1"))) and np.all(np.isfinite(own))
    res = evaluate(own, base, maneuvers=MANEUVERS, omc=OMC)
    assert res.status.tolist() == [STATUS_OK], res.reasons
    np.testing.assert_allclose(res.omc, base_result.omc, rtol=1e-9, atol=0)


def test_infeasible_cv_row_is_reported_and_does_not_disturb_the_others(base, base_result):
    names = ["alpha_peak_norm", "fy_limit_ratio_nom", "ky_nom"]
    own = mf_to_cv(base, names)[0]
    stiffer = own * np.array([1.0, 1.0, 1.15])
    # a late lateral peak cannot fall to 60 % at 2.5x the peak slip (needs C >= 2 or E > 1)
    infeasible = np.array([2.9, 0.60, own[2]])
    X = np.stack([own, infeasible, stiffer])
    res = evaluate(X, base, maneuvers=MANEUVERS, omc=OMC, cv_names=names)
    assert res.status.tolist() == [STATUS_OK, STATUS_INFEASIBLE, STATUS_OK], res.reasons
    assert "fy_limit_ratio_nom" in res.reasons[1]
    assert np.all(np.isnan(res.omc[1])) and set(res.missing[1]) == {"infeasible CVs"}
    assert res.reasons[0] == res.reasons[2] == ""
    np.testing.assert_allclose(res.omc[0], base_result.omc[0], rtol=1e-9, atol=0)
    alone = evaluate(cv_to_mf(stiffer, base, names).params, maneuvers=MANEUVERS, omc=OMC)
    np.testing.assert_allclose(res.omc[2], alone.omc[0], rtol=1e-9, atol=0)
    # a 15 % stiffer tire (both axles) is a quicker car: shorter a_y response, more yaw gain
    t_ay, gain = OMC.index("step_ay_response_time"), OMC.index("yaw_gain_ramp")
    assert res.omc[2, t_ay] < res.omc[0, t_ay] and res.omc[2, gain] > res.omc[0, gain]


def test_failed_individual_is_reported_with_the_maneuver_others_unchanged(base):
    """A NaN coefficient makes the state non-finite in the first maneuver (the ramp steer)."""
    grippy = base.replace(LMUY=1.2)
    batch = MFParameterBatch(
        base.version,
        {k: np.concatenate([base[k], base[k], grippy[k]]) for k in base.names()},
    ).replace(PCY1=np.array([base["PCY1"][0], np.nan, base["PCY1"][0]]))
    res = evaluate(batch, maneuvers=MANEUVERS, omc=OMC)
    assert res.status.tolist() == [STATUS_OK, STATUS_FAILED, STATUS_OK]
    assert res.reasons[1].startswith("ramp_steer: ") and "non-finite" in res.reasons[1]
    assert np.all(np.isnan(res.omc[1])) and all(res.missing[1])
    for b, tire in ((0, base), (2, grippy)):
        alone = evaluate(tire, maneuvers=MANEUVERS, omc=OMC)
        np.testing.assert_array_equal(res.omc[b], alone.omc[0])


def test_missing_criteria_are_nan_with_a_reason(base):
    """An understeering car has no critical speed; the short ramp never reaches its limit."""
    res = evaluate(base, maneuvers=MANEUVERS)
    assert res.names == tuple(omc_names(["ramp_steer", "step_steer"]))
    assert res.status.tolist() == [STATUS_INCOMPLETE]
    row = res.row(0)
    crit = res.names.index("critical_speed")
    assert row["critical_speed"] is None and np.isnan(res.omc[0, crit])
    assert res.missing[0, crit].startswith("critical_speed: ")
    assert row["understeer_gradient"] > 0  # the cause of the missing critical speed
    assert row["ay_max"] is None and "rising" in res.missing[0, res.names.index("ay_max")]
    present = ~np.isnan(res.omc[0])
    assert all(m == "" for m in res.missing[0, present])
    assert all(m != "" for m in res.missing[0, ~present])
    absent = {n for n, p in zip(res.names, present, strict=True) if not p}
    assert res.reasons[0].split(":")[0] in absent


def test_default_maneuvers_follow_the_requested_criteria(base):
    res = evaluate(base, omc=["step_yaw_gain", "understeer_gradient"])
    assert res.maneuvers == ("step_steer", "ramp_steer")
    assert res.status.tolist() == [STATUS_OK]


# ------------------------------------------------------------------------------ bad input
def test_unknown_maneuver_is_rejected_with_the_known_names(base):
    with pytest.raises(ValueError, match="unknown maneuver 'foo'") as info:
        evaluate(base, maneuvers=["ramp_steer", "foo"])
    assert all(name in str(info.value) for name in maneuver_names())


def test_unknown_omc_is_rejected_with_the_known_names(base):
    with pytest.raises(UnknownOMCError, match="unknown OMC 'foo'") as info:
        evaluate(base, omc=["foo"])
    assert isinstance(info.value, ValueError)
    assert all(name in str(info.value) for name in OMC_CATALOGUE)


def test_omc_of_a_maneuver_outside_the_set_is_rejected(base):
    with pytest.raises(ValueError, match="'step_yaw_gain' needs maneuver 'step_steer'"):
        evaluate(base, maneuvers=["ramp_steer"], omc=["step_yaw_gain"])


def test_invalid_setting_is_rejected_naming_the_field(base):
    with pytest.raises(ValueError, match=r"maneuver ramp_steer: field rate_deg_s\b"):
        evaluate(base, maneuvers=[("ramp_steer", {"rate_deg_s": -1})])


def test_cv_designs_need_a_base_tire():
    with pytest.raises(ValueError, match="base_tire"):
        evaluate(np.ones((1, 3)), maneuvers=MANEUVERS, cv_names=["ky_nom", "mu_y_nom", "cz_nom"])
