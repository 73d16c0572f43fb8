"""Our double-track model against an independent peer: CommonRoad's multi-body (MB) model.

Both models get the same car (CommonRoad's BMW 320i set, converted field by field), the same
PAC2002 tire (converted to a .tir, checked against their formulas in
``test_commonroad_conversion.py``) and the same road-wheel angle histories (ramp steer 0.5 deg/s
and a 2 deg, 0.5 Hz single sine at 80 km/h). The issue asks for β/δ at 4 m/s², dβ/da_y and the
peak yaw rate within 10 %. β/δ at 4 m/s² does not (ours −0.251, theirs −0.223: 12.7 %); the
controlled experiment below shows which model difference explains it. Their MB model writes the
yaw equation about the *sprung-mass* CoG and leaves out the unsprung masses' share of it, while
its axle loads come from the whole car's CoG (15.6 mm behind the sprung one); our rigid-body
model has one CoG. Removing the unsprung masses from *both* (m_uf = m_ur = 1 kg, same total mass,
converted the same way) makes the two CoGs coincide, and β/δ@4 then agrees within 2.1 %,
dβ/da_y within 1.2 % and dδ/da_y within 0.01 %; removing in addition their sign(γ)-switched
tire offsets (which no single .tir can represent) leaves 0.7 %, 0.1 % and 0.1 %.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sim.tire.tir_io import read_tir
from sim.vehicle.double_track import simulate
from sim.vehicle.parameters import VehicleParameters
from tests.peer import commonroad_mb as cr

V0 = 80 / 3.6
DT = 0.01


def _ours(tmp_path_factory, t: np.ndarray, delta: np.ndarray, camber_sign: int,
          params=None) -> dict:  # fmt: skip
    path = tmp_path_factory.mktemp("peer") / f"pac2002_{camber_sign}.tir"
    path.write_text(cr.pac2002_tir_text(params, camber_sign=camber_sign), encoding="utf-8")
    tire = read_tir(path).to_batch()
    car = VehicleParameters.validated(cr.vehicle_parameters_json(params))
    dt = float(t[1] - t[0])
    res = simulate(tire, car, delta, V0, dt=dt)
    assert res.status.tolist() == [0], res.reasons
    s = {k: v[0] for k, v in res.signals.items()}
    s["t"], s["delta"] = res.t, s["delta_h"]  # steering_ratio = 1: δ_H is the road-wheel angle
    return s


@pytest.fixture(scope="module")
def ramp(tmp_path_factory):
    t, delta = cr.ramp_steer_input(rate_deg_s=0.5, t_end=7.0, dt=DT)
    return cr.run_mb(t, delta, V0), _ours(tmp_path_factory, t, delta, camber_sign=1)


@pytest.fixture(scope="module")
def sine(tmp_path_factory):
    t, delta = cr.single_sine_input(amplitude_deg=2.0, f=0.5, dt=DT)
    return cr.run_mb(t, delta, V0), _ours(tmp_path_factory, t, delta, camber_sign=1)


def test_beta_over_delta_at_4_and_the_experiment_that_explains_the_gap(ramp, tmp_path_factory):
    peer, ours = ramp
    gap = cr.beta_delta_at(ours) / cr.beta_delta_at(peer) - 1.0
    assert 0.10 < gap < 0.15, "as documented: 12.7 % as converted"
    t, delta = cr.ramp_steer_input(rate_deg_s=0.5, t_end=7.0, dt=DT)
    p = cr.commonroad_parameters()
    one_cog = dataclasses.replace(p, m_uf=1.0, m_ur=1.0, m_s=p.m - 2.0)
    no_offsets = cr.with_tire(one_cog, p_hy1=0.0, p_hy3=0.0, p_vy1=0.0, p_vy3=0.0)
    for params, camber_sign, tol in ((one_cog, 1, (0.03, 0.02, 0.002)),
                                     (no_offsets, 0, (0.01, 0.005, 0.002))):  # fmt: skip
        theirs = cr.run_mb(t, delta, V0, params=params)
        mine = _ours(tmp_path_factory, t, delta, camber_sign, params)
        assert cr.beta_delta_at(mine) == pytest.approx(cr.beta_delta_at(theirs), rel=tol[0])
        assert cr.dbeta_day(mine) == pytest.approx(cr.dbeta_day(theirs), rel=tol[1])
        assert cr.ddelta_day(mine) == pytest.approx(cr.ddelta_day(theirs), rel=tol[2])


def test_sideslip_gradient_within_10_percent(ramp):
    peer, ours = ramp
    assert cr.dbeta_day(ours) == pytest.approx(cr.dbeta_day(peer), rel=0.10)


def test_peak_yaw_rate_in_the_single_sine_within_10_percent(sine):
    peer, ours = sine
    assert cr.peak_yaw_rate(ours) == pytest.approx(cr.peak_yaw_rate(peer), rel=0.10)
    # and the time histories agree, not only the peak: normalised RMS of r below 10 %
    nrms = np.sqrt(np.mean((ours["r"] - peer["r"]) ** 2)) / np.max(np.abs(peer["r"]))
    assert nrms < 0.10


def test_steering_gradient_and_roll_agree(ramp):
    """The steering gradient dδ/da_y (understeer + Ackermann) and the roll angle at 4 m/s²."""
    peer, ours = ramp
    assert cr.ddelta_day(ours) == pytest.approx(cr.ddelta_day(peer), rel=0.05)
    assert cr.value_at_ay(ours, "roll") == pytest.approx(cr.value_at_ay(peer, "roll"), rel=0.05)
