"""OMC catalogue: names, definitions, units and name validation."""

from __future__ import annotations

import math

import pytest

from sim.omc import (
    MANEUVERS,
    OMC_CATALOGUE,
    UnknownOMCError,
    get_omc,
    omc_names,
    validate_omc_names,
)

pytestmark = pytest.mark.filterwarnings("error")

REQUIRED = {
    "ramp_steer": [
        "ay_max", "beta_delta_4", "beta_delta_7", "dbeta_day", "ddeltah_day",
        "understeer_gradient", "roll_gradient", "yaw_gain_ramp", "characteristic_speed",
        "delta_h_4",
    ],
    "step_steer": [
        "step_yaw_gain", "step_yaw_response_time", "step_yaw_peak_time", "step_yaw_overshoot",
        "step_ay_response_time", "tb_value", "step_beta_gain",
    ],
    "single_sine": [
        "sine_yaw_gain", "sine_ay_gain", "sine_yaw_lag", "sine_ay_lag", "sine_yaw_lag2",
        "sine_beta_peak",
    ],
    "frequency_response": [
        "yaw_gain_0hz", "yaw_gain_1hz", "yaw_phase_1hz", "ay_phase_1hz",
        "yaw_resonance_frequency", "yaw_resonance_ratio",
    ],
    "straight_braking": ["stopping_distance", "mfdd", "braking_lateral_drift"],
    "braking_in_turn": ["bit_yaw_ratio", "bit_beta_change", "bit_path_deviation", "bit_mean_decel"],
    "straight_running": ["sr_drift", "sr_yaw_rate"],
    "weave": ["weave_sensitivity", "weave_hysteresis", "weave_yaw_gain", "weave_ay_lag"],
}  # fmt: skip

DEG = 180 / math.pi
# display unit and factor of a few criteria (SI value * factor = display value)
DISPLAY = {
    "dbeta_day": ("deg/(m/s^2)", DEG),
    "understeer_gradient": ("deg/(m/s^2)", DEG),
    "characteristic_speed": ("km/h", 3.6),
    "step_yaw_overshoot": ("%", 100.0),
    "tb_value": ("deg s", DEG),
    "sine_ay_gain": ("(m/s^2)/deg", 1 / DEG),
    "yaw_phase_1hz": ("deg", DEG),
    "sr_drift": ("m/100 m", 100.0),
    "sr_yaw_rate": ("deg/s", DEG),
    "weave_sensitivity": ("(m/s^2)/(100 deg)", 100 / DEG),
}


def test_required_criteria_present_with_their_maneuver():
    assert set(MANEUVERS) == set(REQUIRED)
    for maneuver, names in REQUIRED.items():
        for name in names:
            assert get_omc(name).maneuver == maneuver
        assert set(names) <= set(omc_names(maneuver))


def test_definitions_are_complete_and_consistent():
    for name, d in OMC_CATALOGUE.items():
        assert d.name == name and name.isidentifier() and name == name.lower()
        assert d.symbol and d.unit and d.display_unit and len(d.definition) > 30
        assert d.display_factor > 0 and math.isfinite(d.display_factor)
        assert d.extractor.maneuver == d.maneuver
        assert d.to_display(2.0) == pytest.approx(2.0 * d.display_factor)
        assert d.from_display(d.to_display(3.0)) == pytest.approx(3.0)
    for name, (unit, factor) in DISPLAY.items():
        assert get_omc(name).display_unit == unit
        assert get_omc(name).display_factor == pytest.approx(factor)


def test_stable_order_grouped_by_maneuver():
    names = omc_names()
    assert names == list(OMC_CATALOGUE)
    assert names == [n for m in MANEUVERS for n in omc_names(m)]
    assert omc_names(["weave", "ramp_steer"]) == omc_names("ramp_steer") + omc_names("weave")


def test_unknown_names_are_rejected_with_the_known_list():
    with pytest.raises(KeyError) as k:
        get_omc("foo")
    assert str(k.value).startswith("unknown OMC 'foo'; known: ay_max, beta_delta_4")
    with pytest.raises(ValueError, match=r"unknown OMC 'foo'; known: .*weave_ay_lag"):
        get_omc("foo")
    with pytest.raises(UnknownOMCError, match="unknown OMC 'x', 'y'; known"):
        validate_omc_names(["ay_max", "x", "y"])
    with pytest.raises(ValueError, match="unknown maneuver 'slalom'; known: ramp_steer"):
        omc_names("slalom")


def test_validate_selection():
    assert validate_omc_names(["mfdd", "ay_max"]) == ("mfdd", "ay_max")
    with pytest.raises(ValueError, match="selected twice"):
        validate_omc_names(["mfdd", "mfdd"])
    with pytest.raises(ValueError, match="empty"):
        validate_omc_names([])
    with pytest.raises(ValueError, match="not the string"):
        validate_omc_names("mfdd")
