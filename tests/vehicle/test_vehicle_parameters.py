"""Vehicle parameters: defaults from the design notes, validation by field name, JSON."""

from __future__ import annotations

import json
import math

import pytest

from sim.vehicle.parameters import DEFAULT_VEHICLE, G, VehicleParameters


def test_default_car_matches_the_brief():
    v = DEFAULT_VEHICLE
    assert (v.mass, v.yaw_inertia, v.lf, v.lr, v.cog_height) == (1500, 2900, 1.15, 1.55, 0.55)
    assert v.track_front == v.track_rear == 1.55 and v.steering_ratio == 15.5
    assert 0.55 <= v.roll_stiffness_front_share <= 0.60
    # 2000 N m/deg in N m/rad, split front/rear
    total = v.roll_stiffness_front + v.roll_stiffness_rear
    assert total == pytest.approx(2000 * 180 / math.pi)
    # static axle loads: moment balance about the CoG and total weight
    f, r = v.static_axle_loads
    assert f + r == pytest.approx(v.mass * G)
    assert f * v.lf == pytest.approx(r * v.lr)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mass": -1500.0}, "mass"),
        ({"cog_height": 0.0}, "cog_height"),
        ({"cog_height": -0.2}, "cog_height"),
        ({"lf": 1.2, "lr": 1.5, "wheelbase": 2.9}, "wheelbase"),
        ({"roll_stiffness_front_share": 1.2}, "roll_stiffness_front_share"),
        ({"roll_centre_rear": 0.7}, "roll_centre_rear"),
        ({"steering_ratio": 0}, "steering_ratio"),
        ({"unknown_field": 1.0}, "unknown_field"),
    ],
)
def test_unphysical_parameters_are_rejected_by_field_name(change, field):
    with pytest.raises(ValueError, match=rf"field {field}\b"):
        VehicleParameters.validated(DEFAULT_VEHICLE.model_dump() | change)


def test_consistent_wheelbase_is_accepted():
    v = VehicleParameters.validated({"lf": 1.2, "lr": 1.5, "wheelbase": 2.7})
    assert v.length == pytest.approx(2.7)


def test_json_round_trip_and_errors(tmp_path):
    path = tmp_path / "car.json"
    path.write_text(json.dumps({"name": "light car", "mass": 1100.0, "yaw_inertia": 1800.0}))
    v = VehicleParameters.from_json(path)
    assert (v.mass, v.yaw_inertia, v.lf) == (1100.0, 1800.0, DEFAULT_VEHICLE.lf)
    dumped = tmp_path / "dump.json"
    dumped.write_text(v.model_dump_json())
    assert VehicleParameters.from_json(dumped) == v
    bad = tmp_path / "bad.json"
    bad.write_text('{"mass": 1100.0,\n "lf": }')
    with pytest.raises(ValueError, match=r"bad.json:2: invalid JSON"):
        VehicleParameters.from_json(bad)
    neg = tmp_path / "neg.json"
    neg.write_text('{"mass": -5}')
    with pytest.raises(ValueError, match=r"neg.json: field mass"):
        VehicleParameters.from_json(neg)
