"""The spec stored is exactly the spec validated (issue 21).

A spec that sets every field — every vehicle parameter, every setting of every maneuver,
every setting of each strategy, targets with ranges, bounds, axles, the surrogate and its
gate — is validated, stored as ``model_dump(mode="json")`` (what :func:`services.jobs.
create_job` writes), read back and validated again: the second dump equals the first, every
number in it is finite, and numbers sent as strings are stored as numbers. Before, a stored
``Infinity`` became ``null`` and the stored spec no longer validated when the job started.
"""

from __future__ import annotations

import json
import math

import pytest

from ga.factory import STRATEGIES, strategy_class
from services.spec import JobSpec
from sim.maneuvers.catalogue import MANEUVERS
from sim.vehicle.parameters import VehicleParameters
from tests.paths import MF61_TIR, MF62_TIR


def _every_vehicle_field() -> dict:
    out = {}
    for name, f in VehicleParameters.model_fields.items():
        if name == "wheelbase":
            continue  # must equal lf + lr: set below
        out[name] = f.default if not isinstance(f.default, float) else str(f.default)
    out["wheelbase"] = VehicleParameters.model_fields["lf"].default + \
        VehicleParameters.model_fields["lr"].default  # fmt: skip
    return out


def _every_setting(cls) -> dict:
    """Every field of a settings model at its default (numbers as strings), None left out."""
    out = {}
    for name, f in cls.model_fields.items():
        if f.default is None or name in ("x0",):
            continue
        v = f.default
        out[name] = str(v) if isinstance(v, int | float) and not isinstance(v, bool) else v
    return out


def _full_spec(strategy: str) -> dict:
    maneuvers = [{"name": n, "settings": _every_setting(cls)} for n, cls in MANEUVERS.items()]
    settings = _every_setting(strategy_class(strategy).settings_type)
    settings["max_generations"] = "3"
    spec = {
        "name": "every field", "base_tire": {"tir": MF62_TIR.read_text()},
        "vehicle": _every_vehicle_field(), "maneuvers": maneuvers,
        "targets": [{"omc": "ay_max", "value": "9.1", "weight": "2", "range": "0.5"},
                    {"omc": "step_yaw_gain", "value": 0.46, "weight": 1.0}],
        "design_variables": [{"cv": "ky_nom", "lb": "60000", "ub": 150000.0, "axle": "front"},
                             {"cv": "ky_nom", "axle": "rear"}, {"cv": "mu_y_nom"}],
        "optimizer": {"strategy": strategy, "settings": settings},
        "seed": "17",
    }  # fmt: skip
    if strategy in ("cmaes", "lsq"):
        spec["optimizer"]["surrogate"] = {
            "model": "gp", "doe_size": 32, "folds": 3, "top_k_frac": 0.5, "min_top_k": 4,
            "tau_min": 0.8, "gate": {"min_r": 0.9, "min_r2": 0.8, "max_nrmse": 0.1,
                                     "slope_min": 0.9, "slope_max": 1.1,
                                     "max_abs_intercept_frac": 0.1, "min_samples": 8,
                                     "max_missing_frac": 0.2}}  # fmt: skip
    return spec


def _numbers(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _numbers(v, f"{path}[{i}]")
    elif isinstance(x, int | float) and not isinstance(x, bool):
        yield path, x


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_a_spec_with_every_field_round_trips(strategy, monkeypatch):
    from services import config

    monkeypatch.setattr(config, "get_settings", lambda: config.Settings(
        max_job_cost=10**9, max_job_steps=10**12))  # fmt: skip
    spec = JobSpec.model_validate(_full_spec(strategy))
    stored = json.loads(json.dumps(spec.model_dump(mode="json"), allow_nan=False))
    again = JobSpec.model_validate(stored).model_dump(mode="json")
    assert again == stored
    assert all(math.isfinite(v) for _p, v in _numbers(stored))
    # strings became numbers, and what was given is what is stored
    assert stored["seed"] == 17 and stored["targets"][0]["range"] == 0.5
    assert stored["optimizer"]["settings"]["max_generations"] == 3
    assert stored["design_variables"][0]["lb"] == 60000.0
    for m in stored["maneuvers"]:
        given = _every_setting(MANEUVERS[m["name"]])
        assert set(m["settings"]) == set(given), m["name"]
        for k, v in given.items():
            if isinstance(v, str) and not isinstance(m["settings"][k], str):
                assert m["settings"][k] == pytest.approx(float(v)), (m["name"], k)
    vehicle = stored["vehicle"]
    assert set(vehicle) == set(VehicleParameters.model_fields)
    assert all(not isinstance(v, str) for k, v in vehicle.items() if k != "name")
    assert stored["base_tire"] == {"tir": MF62_TIR.read_text()}  # one key: still valid


@pytest.mark.parametrize(
    "change",
    [
        {"vehicle": {"mass": 1e308}}, {"vehicle": {"mass": math.inf}},
        {"vehicle": {"static_camber_front_deg": math.nan}},
        {"maneuvers": [{"name": "ramp_steer", "settings": {"ay_fit_hi": math.inf}}]},
        {"maneuvers": [{"name": "ramp_steer", "settings": {"rate_deg_s": 1e-9,
                                                            "delta_h_max_deg": 720}}]},
        {"maneuvers": [{"name": "step_steer", "settings": {"steady_window_s": 1e308}}]},
        {"targets": [{"omc": "ay_max", "value": math.nan}]},
        {"design_variables": [{"cv": "ky_nom", "lb": -math.inf}]},
    ],
    ids=["mass 1e308", "mass inf", "camber nan", "ay_fit_hi inf", "ramp 1e-9 deg/s",
         "window 1e308", "target nan", "lb -inf"],
)  # fmt: skip
def test_the_issue_s_poisoned_specs_are_refused(change):
    spec = {"base_tire": {"tir": MF61_TIR.read_text()},
            "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
            "targets": [{"omc": "ay_max", "value": 9.0}],
            "design_variables": [{"cv": "ky_nom"}],
            "optimizer": {"strategy": "ga", "settings": {"pop0": 6, "pop_min": 4,
                                                         "max_generations": 2}}}  # fmt: skip
    spec.update(change)
    with pytest.raises(ValueError):
        JobSpec.model_validate(spec)
