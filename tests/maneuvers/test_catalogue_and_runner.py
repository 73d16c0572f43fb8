"""Maneuver catalogue (settings, programs, bad input) and the runner (calibration, ends)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.maneuvers.catalogue import (
    DEFAULT_MANEUVERS,
    MANEUVERS,
    maneuver_names,
    maneuver_settings,
)
from sim.maneuvers.runner import STATUS_NOT_CALIBRATED, resolve, run_maneuvers
from sim.omc import extract, omc_names
from sim.omc.catalogue import signals_needed
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from sim.vehicle.dt_kernel import CORE_SIGNALS, SIGNAL_NAMES
from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters
from tests.paths import MF61_TIR

#: The catalogue as documented (docs/maneuvers.md): ramp, single sine, step, sweep, straight
#: braking, braking in a turn, straight running, weave.
DOCUMENTED = (
    "ramp_steer", "single_sine", "step_steer", "frequency_response", "straight_braking",
    "braking_in_turn", "straight_running", "weave",
)  # fmt: skip


@pytest.fixture(scope="module")
def mf61() -> MFParameterBatch:
    return read_tir(MF61_TIR).to_batch()


# ------------------------------------------------------------------------------ catalogue
def test_catalogue_lists_the_documented_maneuvers_each_with_criteria():
    assert tuple(maneuver_names()) == DOCUMENTED
    assert set(DEFAULT_MANEUVERS) <= set(DOCUMENTED) and len(DEFAULT_MANEUVERS) == 5
    for name in DOCUMENTED:
        settings = maneuver_settings(name)
        assert settings.name == name and isinstance(settings, MANEUVERS[name])
        assert omc_names([name]), name


def test_programs_follow_their_definitions():
    """The inputs are the textbook signals, sampled on the half-step grid t = j dt/2."""
    ramp = maneuver_settings("ramp_steer", {"rate_deg_s": 4.0, "delta_h_max_deg": 20.0})
    p = ramp.program()
    t = np.arange(p.delta_h.shape[1]) * p.dt / 2
    assert p.delta_h.shape[1] % 2 == 1 and p.dt == ramp.dt_s
    assert t[-1] == pytest.approx(ramp.t_start_s + 20.0 / 4.0)
    expected = np.radians(4.0) * np.clip(t - ramp.t_start_s, 0.0, None)
    np.testing.assert_allclose(p.delta_h[0], expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.v_ref, 80.0 / 3.6)
    assert ramp.program(dt_scale=0.5).dt == pytest.approx(ramp.dt_s / 2)

    step = maneuver_settings("step_steer", {"delta_h_deg": 20.0})
    p = step.program()
    t = p.input_times()
    assert p.steps is not None and np.all(p.steps[t[:-1:2] >= step.t_start_s][:10] == p.dt)
    assert p.delta_h[0, -1] == pytest.approx(math.radians(20.0))
    assert np.interp(p.meta["t_event"], t, p.delta_h[0]) == pytest.approx(math.radians(10.0))
    assert np.all(p.delta_h[0, t < step.t_start_s] == 0.0)

    sine = maneuver_settings("single_sine", {"delta_h_deg": 30.0, "frequency_hz": 0.5})
    p = sine.program()
    t = p.input_times()
    tau = t - sine.t_start_s
    inside = (tau >= 0) & (tau <= 2.0)
    expected = np.where(inside, np.radians(30.0) * np.sin(np.pi * tau), 0.0)
    np.testing.assert_allclose(p.delta_h[0], expected, rtol=0, atol=1e-12)

    brake = maneuver_settings("straight_braking").program()
    assert brake.brake_decel.max() == pytest.approx(15.0) and brake.stop_speed > 0
    assert np.isnan(brake.v_ref[-1]), "speed control is off while braking"


def test_calibrated_maneuvers_need_an_amplitude():
    with pytest.raises(ValueError, match="step_steer: needs a calibrated amplitude"):
        maneuver_settings("step_steer").program()
    assert maneuver_settings("step_steer").calibration() == pytest.approx((80 / 3.6, 4.0))
    assert maneuver_settings("step_steer", {"delta_h_deg": 10}).calibration() is None


def test_unknown_maneuver_is_rejected_with_the_known_names():
    with pytest.raises(ValueError, match="unknown maneuver 'foo'") as info:
        maneuver_settings("foo")
    for name in DOCUMENTED:
        assert name in str(info.value)
    with pytest.raises(ValueError, match="unknown maneuver 'foo'"):
        resolve(["ramp_steer", "foo"])


@pytest.mark.parametrize(
    ("name", "settings", "field"),
    [
        ("ramp_steer", {"rate_deg_s": -1.0}, "rate_deg_s"),
        ("ramp_steer", {"speed_kmh": 0.0}, "speed_kmh"),
        ("step_steer", {"dt_s": 0.0}, "dt_s"),
        ("ramp_steer", {"dt_s": 1e-12}, "dt_s"),  # would allocate petabytes
        ("single_sine", {"ay_target": 20.0}, "ay_target"),
        ("weave", {"cycles": "many"}, "cycles"),
        ("ramp_steer", {"rate": 2.0}, "rate"),  # unknown field
    ],
)
def test_invalid_setting_names_the_field(name, settings, field):
    with pytest.raises(ValueError, match=rf"maneuver {name}: field {field}\b"):
        maneuver_settings(name, settings)
    with pytest.raises(ValueError, match=rf"field {field}\b"):
        resolve([(name, settings)])


def test_a_maneuver_listed_twice_is_rejected():
    with pytest.raises(ValueError, match="more than once: ramp_steer"):
        resolve(["ramp_steer", ("ramp_steer", {"speed_kmh": 60})])


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mass": -1500.0}, "mass"),
        ({"cog_height": 0.0}, "cog_height"),
        ({"cog_height": -0.3}, "cog_height"),
        ({"lf": 1.2, "lr": 1.5, "wheelbase": 2.9}, "wheelbase"),
    ],
)
def test_unphysical_vehicle_is_rejected_by_field_name(change, field):
    with pytest.raises(ValueError, match=rf"field {field}\b") as info:
        VehicleParameters.validated(DEFAULT_VEHICLE.model_dump() | change)
    assert "\n" not in str(info.value)


# ------------------------------------------------------------------------------ runner
def test_step_steer_calibration_hits_its_target_within_the_ramp_lag(mf61):
    """Step steer alone (calibrated by the runner's own ramp): a_y,ss ≈ 4 m/s².

    The amplitude is δ_H where the 2 deg/s calibration ramp first reaches 4 m/s². Along a
    ramp, a_y follows δ_H with the lag τ of the car's a_y response (for a linear system
    τ = ∫ (δ_H/δ_H,ss - a_y/a_y,ss) dt of the step response), so that δ_H is too large by
    rate·τ and the step settles at 4 (1 + rate τ / (δ_amp - rate τ)) m/s². The tolerance is
    that excess, measured from the step itself: above 0 and at most 1.1x it (the tire's
    falling gain at 4 m/s² makes the real excess smaller, ~0.8x).
    """
    runs = run_maneuvers(mf61, DEFAULT_VEHICLE, ["step_steer"])
    assert list(runs) == ["step_steer"]
    step = runs["step_steer"]
    assert step.status.tolist() == [0]
    amp = float(step.meta["delta_h_amplitude"][0])
    t, dh, ay = step.t, step.signals["delta_h"][0], step.signals["ay"][0]
    ay_ss = float(np.mean(ay[t >= t[-1] - 1.0]))
    assert dh[-1] == pytest.approx(amp)
    lag = float(np.trapezoid(dh / amp - ay / ay_ss, t))
    assert 0.05 < lag < 0.5
    rate = math.radians(maneuver_settings("ramp_steer").rate_deg_s)
    excess = 4.0 * rate * lag / (amp - rate * lag)
    assert 0.5 * excess < ay_ss - 4.0 < 1.1 * excess


def test_individual_that_cannot_reach_the_target_is_not_calibrated_others_run(mf61):
    """Single sine for 11 m/s²: the sample tire (a_y,max ≈ 9.5) is not run, LMUY 1.8 is."""
    pair = mf61.tile(2).replace(LMUY=np.array([1.0, 1.8]))
    spec = [("single_sine", {"ay_target": 11.0})]
    sine = run_maneuvers(pair, DEFAULT_VEHICLE, spec)["single_sine"]
    assert sine.status.tolist() == [STATUS_NOT_CALIBRATED, 0]
    assert sine.reasons[0].startswith("not run: ") and "11 m/s^2" in sine.reasons[0]
    assert sine.reasons[1] == ""
    amp = sine.meta["delta_h_amplitude"]
    assert np.isnan(amp[0]) and math.radians(20) < amp[1] < math.radians(180)
    assert np.all(np.isnan(sine.signals["r"][0])) and np.all(np.isfinite(sine.signals["r"][1]))
    values = extract(sine)
    assert np.all(np.isnan(values.values[0])) and np.all(np.isfinite(values.values[1]))
    alone = extract(run_maneuvers(pair.take([1]), DEFAULT_VEHICLE, spec)["single_sine"])
    np.testing.assert_array_equal(values.values[1], alone.values[0])
    # the sample tire really has no 11 m/s²: its own ramp steer saturates below
    ramp = extract(run_maneuvers(mf61, DEFAULT_VEHICLE, ["ramp_steer"])["ramp_steer"], ["ay_max"])
    assert 8.0 < ramp.values[0, 0] < 11.0


def test_ramp_steer_ended_by_a_spin_out_is_a_normal_end(mf61):
    """Rear tires with LMUY 0.5 (per-axle tires) make the car oversteer; with the a_y-drop end
    switched off the ramp runs into the spin-out, which ends it normally (status 0)."""
    front = mf61.tile(2)
    rear = front.replace(LMUY=np.array([1.0, 0.5]))
    ramp_spec = ("ramp_steer", {"end_drop": 0.0, "delta_h_max_deg": 90.0})
    ramp = run_maneuvers((front, rear), DEFAULT_VEHICLE, [ramp_spec])["ramp_steer"]
    assert ramp.status.tolist() == [0, 0] and ramp.reasons == ["", ""]
    assert np.asarray(ramp.meta["ended_by_spin"]).tolist() == [False, True]
    beta = ramp.signals["beta"]
    assert np.all(np.isfinite(beta[0]))
    assert np.isnan(beta[1, -1]), "frozen after the spin-out"
    assert 0.3 < np.nanmax(np.abs(beta[1])) <= 0.5  # up to the spin threshold |β| = 0.5 rad
    o = extract(ramp, ["understeer_gradient", "critical_speed", "ay_max"])
    eg = o.column("understeer_gradient")
    assert eg[0] > 0 > eg[1], "the low-grip rear axle makes the car oversteer"
    assert np.isfinite(o.column("critical_speed")[1]) and np.isfinite(o.column("ay_max")[1])


def test_core_signals_are_the_body_signals_of_the_full_record(mf61):
    spec = [("step_steer", {"delta_h_deg": 10.0})]
    full = run_maneuvers(mf61, DEFAULT_VEHICLE, spec)["step_steer"]
    core = run_maneuvers(mf61, DEFAULT_VEHICLE, spec, signals="core")["step_steer"]
    assert set(full.signals) == set(SIGNAL_NAMES) and set(core.signals) == set(CORE_SIGNALS)
    for name in CORE_SIGNALS:
        np.testing.assert_array_equal(core.signals[name], full.signals[name], err_msg=name)
    with pytest.raises(ValueError, match="signals"):
        run_maneuvers(mf61, DEFAULT_VEHICLE, spec, signals="some")


def test_omc_signals_are_what_the_criteria_read_and_give_the_same_criteria(mf61):
    """``signals="omc"`` (what an evaluation records) keeps, per maneuver, exactly the signals
    its extractor reads -- equal to the full record's -- and the criteria are unchanged."""
    spec = ["ramp_steer", "step_steer", "frequency_response", "straight_braking"]
    core = run_maneuvers(mf61, DEFAULT_VEHICLE, spec, signals="core")
    lean = run_maneuvers(mf61, DEFAULT_VEHICLE, spec, signals="omc")
    for name, run in lean.items():
        assert set(run.signals) == set(signals_needed(name)) | (
            {"ay", "delta_h"} if name == "ramp_steer" else set()
        )
        assert len(run.signals) < len(CORE_SIGNALS)
        for sig, v in run.signals.items():
            np.testing.assert_array_equal(v, core[name].signals[sig], err_msg=f"{name}/{sig}")
        a, b = extract(run), extract(core[name])
        assert a.names == b.names
        np.testing.assert_array_equal(a.values, b.values)
