"""Job spec validation: every bad input is rejected with a message naming the field or value."""

from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from services.spec import JobSpec, SpecError, objective_from_spec, resolve_spec
from tests.paths import MF52_TIR, MF61_TIR

MF61 = MF61_TIR.read_text()


def _spec(**over) -> dict:
    spec = {
        "base_tire": {"tir": MF61},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
        "targets": [
            {"omc": "dbeta_day", "value": -0.0012, "weight": 1.0},
            {"omc": "step_yaw_response_time", "value": 0.2, "weight": 2.0, "range": 0.1},
        ],
        "design_variables": [{"cv": "ky_nom", "lb": 6e4, "ub": 1.5e5}, {"cv": "mu_y_nom"}],
        "optimizer": {"strategy": "ga", "settings": {"pop0": 20, "pop_min": 10}},
        "seed": 4,
    }
    spec.update(over)
    return spec


def _message(data: dict) -> str:
    with pytest.raises(ValidationError) as info:
        JobSpec.model_validate(data)
    err = info.value.errors()[0]
    return ".".join(str(x) for x in err["loc"]) + ": " + err["msg"]


def test_valid_spec_fills_catalogue_bounds_and_objective():
    """Omitted bounds come from the catalogue, scaled to the base tire's size once it is
    known; the objective keeps the given range only."""
    from sim.tire.cv_catalogue import FNOMIN_REF, get_cv

    spec = JobSpec.model_validate(_spec())
    mu, ky = spec.design_variables[1], get_cv("ky_nom")
    assert (mu.lb, mu.ub) == (None, None)
    assert mu.bounds_for(None) == (get_cv("mu_y_nom").lb, get_cv("mu_y_nom").ub)
    assert mu.bounds_for({"FNOMIN": 2 * FNOMIN_REF, "UNLOADED_RADIUS": 1.0}) == mu.bounds_for(None)
    half = JobSpec.model_validate(_spec(design_variables=[{"cv": "ky_nom"}])).design_variables[0]
    lo, hi = half.bounds_for({"FNOMIN": FNOMIN_REF / 2, "UNLOADED_RADIUS": 0.3})
    assert (lo, hi) == pytest.approx((ky.lb / 2, ky.ub / 2), rel=1e-15)  # a force per radian
    obj = objective_from_spec(spec)
    assert obj["names"] == ["dbeta_day", "step_yaw_response_time"]
    assert obj["ranges"] is None and obj["given_ranges"] == [None, 0.1]
    assert obj["weights"] == [1.0, 2.0]


@pytest.mark.parametrize(
    ("change", "expect"),
    [
        ({"design_variables": [{"cv": "no_such_cv"}]}, "no_such_cv"),
        ({"design_variables": [{"cv": "ky_nom", "lb": 2e5, "ub": 1e5}]}, "lb must be < ub"),
        ({"design_variables": [{"cv": "ky_nom"}, {"cv": "ky_nom"}]}, "more than once"),
        (
            {
                "design_variables": [
                    {"cv": "ky_nom", "axle": "rear"},
                    {"cv": "ky_nom", "axle": "rear"},
                ]
            },
            "ky_nom@rear",
        ),
        (
            {"design_variables": [{"cv": "ky_nom"}, {"cv": "ky_nom", "axle": "front"}]},
            "CV 'ky_nom' given twice for the front axle",
        ),
        ({"design_variables": [{"cv": "ky_nom", "axle": "middle"}]}, "design_variables.0.axle"),
        ({"targets": [{"omc": "no_such_omc", "value": 1.0}]}, "no_such_omc"),
        ({"targets": [{"omc": "dbeta_day", "value": 1.0, "weight": -1}]}, "weight"),
        ({"targets": [{"omc": "dbeta_day", "value": 1.0, "weight": 0}]}, "at least one weight"),
        ({"targets": [{"omc": "dbeta_day", "value": 1.0, "range": 0}]}, "range"),
        ({"targets": [{"omc": "sine_yaw_gain", "value": 1.0}]}, "needs maneuver 'single_sine'"),
        ({"maneuvers": [{"name": "skidpad"}]}, "skidpad"),
        ({"maneuvers": [{"name": "ramp_steer", "settings": {"speed_kmh": -5}}]}, "speed_kmh"),
        ({"optimizer": {"strategy": "ga", "settings": {"pop0": 10, "pop_min": 20}}}, "pop_min"),
        ({"optimizer": {"strategy": "ga", "settings": {"bits": 0}}}, "bits"),
        ({"optimizer": {"strategy": "ga", "settings": {"popsize": 3}}}, "popsize"),
        ({"optimizer": {"strategy": "simplex"}}, "strategy"),
        ({"optimizer": {"strategy": "lsq", "settings": {"fd_step": 0}}}, "fd_step"),
        ({"optimizer": {"strategy": "lsq", "settings": {"norm": "l3"}}}, "norm"),
        ({"optimizer": {"surrogate": {"doe_size": 8}}}, "optimizer.surrogate.doe_size"),
        ({"optimizer": {"surrogate": {"model": "svm"}}}, "optimizer.surrogate.model"),
        ({"optimizer": {"surrogate": {"tau_min": 2}}}, "optimizer.surrogate.tau_min"),
        ({"optimizer": {"surrogate": {"top_k_frac": 0}}}, "optimizer.surrogate.top_k_frac"),
        ({"optimizer": {"surrogate": {"min_top_k": 1}}}, "optimizer.surrogate.min_top_k"),
        ({"optimizer": {"surrogate": {"refit": True}}}, "optimizer.surrogate.refit"),
        ({"optimizer": {"surrogate": {"gate": {"min_r": 1.5}}}}, "optimizer.surrogate.gate.min_r"),
        ({"base_tire": {}}, "exactly one of 'tire_id' or 'tir'"),
        ({"vehicle": {"mass": -1}}, "vehicle.mass"),
        ({"seed": -1}, "seed"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_specs_name_the_problem(change, expect):
    """Each malformed spec is rejected and the message names the field or value."""
    assert expect in _message(_spec(**change))


def test_per_axle_design_variables_are_labelled_in_the_context():
    """``axle`` front/rear gives the labels ``<cv>@front``/``<cv>@rear`` in the design space
    and the frozen context (what workers translate, :mod:`sim.axle_designs`); ``both`` (the
    default) keeps the plain name. A study refuses per-axle variables, naming the field."""
    dvs = [{"cv": "ky_nom", "axle": "front"}, {"cv": "ky_nom", "axle": "rear"}, {"cv": "mu_y_nom"}]
    spec = JobSpec.model_validate(_spec(design_variables=dvs))
    labels = ["ky_nom@front", "ky_nom@rear", "mu_y_nom"]
    assert spec.design_labels() == labels and list(spec.design_space().names) == labels
    assert resolve_spec(spec, lambda _id: None)["cv_names"] == labels
    study = _spec(kind="sensitivity", targets=None, study={"n": 8}, design_variables=dvs)
    assert "design_variables[0].axle: per-axle designs are for kind 'optimize'" in _message(study)


def test_nan_and_infinity_are_rejected():
    """JSON NaN/Infinity (accepted by Python's json) never reach the optimizer."""
    data = json.loads(json.dumps(_spec()).replace('"value": -0.0012', '"value": NaN'))
    assert "targets.0.value" in _message(data)
    data = _spec(design_variables=[{"cv": "ky_nom", "lb": float("-inf"), "ub": 1e5}])
    assert "design_variables.0.lb" in _message(data)


def test_targets_xor_targets_from_tire():
    """Exactly one target source."""
    msg = _message(_spec(targets_from_tire={"tire": {"tir": MF61}}))
    assert "exactly one of 'targets' or 'targets_from_tire'" in msg


def test_cost_cap(monkeypatch):
    """population × generations × maneuvers above the server's cap is refused, naming it."""
    from services.config import get_settings

    get_settings.cache_clear()
    monkeypatch.setenv("TIREOPT_MAX_JOB_COST", "1000")
    try:
        msg = _message(_spec(optimizer={"strategy": "ga", "settings": {"pop0": 20, "pop_min": 10,
                                                     "max_generations": 30}}))  # fmt: skip
    finally:
        get_settings.cache_clear()
    assert "1200" in msg and "cap of 1000" in msg


def test_surrogate_doe_counts_against_the_cost_cap(monkeypatch):
    """The DoE's simulations are part of the job's cost: a DoE over the cap is refused."""
    from services.config import get_settings

    get_settings.cache_clear()
    monkeypatch.setenv("TIREOPT_MAX_JOB_COST", "1000")
    try:
        opt = {"strategy": "ga", "settings": {"pop0": 20, "pop_min": 10, "max_generations": 20}}
        JobSpec.model_validate(_spec(optimizer=opt))  # 800: fits
        msg = _message(_spec(optimizer={**opt, "surrogate": {"doe_size": 128}}))
    finally:
        get_settings.cache_clear()
    assert "optimizer.surrogate.doe_size" in msg and "1056" in msg and "cap of 1000" in msg


def test_surrogate_is_only_for_optimizations():
    """A study has no optimizer loop for a meta-model to assist."""
    data = _spec(kind="correlation", optimizer={"surrogate": {}})
    data.pop("targets")
    assert "optimizer.surrogate: only for kind 'optimize'" in _message(data)


def test_resolve_rejects_garbage_tir_naming_the_line():
    spec = JobSpec.model_validate(_spec(base_tire={"tir": "[MODEL]\nFITTYP = 61\nthis is not\n"}))
    with pytest.raises(SpecError) as info:
        resolve_spec(spec, lambda _id: None)
    assert info.value.field == "base_tire.tir"
    assert "line" in str(info.value)


def test_resolve_unknown_tire_id():
    spec = JobSpec.model_validate(_spec(base_tire={"tire_id": "abc"}))
    with pytest.raises(SpecError, match=r"base_tire.tire_id: unknown tire 'abc'"):
        resolve_spec(spec, lambda _id: None)


def test_resolve_freezes_the_context():
    """The context holds what the simulation needs, in SI, with the base's MF version."""
    spec = JobSpec.model_validate(_spec(base_tire={"tir": MF52_TIR.read_text()}))
    ctx = resolve_spec(spec, lambda _id: None)
    assert ctx["base_tire"]["version"] == "5.2"
    assert ctx["cv_names"] == ["ky_nom", "mu_y_nom"]
    assert ctx["omc"] == ["dbeta_day", "step_yaw_response_time"]
    assert ctx["maneuvers"] == [["ramp_steer", {}], ["step_steer", {}]]
    assert ctx["vehicle"]["mass"] > 0
    assert ctx["surrogate"] is None  # no meta-model unless asked for
    json.dumps(ctx)  # storable
