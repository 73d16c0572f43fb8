"""``JobContext`` (services/context.py): the typed form of ``Job.context``. Its stored JSON is
what ``resolve_spec`` froze, key for key (old rows read the same); a driver's scopes are
added without touching the rest; a batch of an unknown scope is refused naming the scope."""

from __future__ import annotations

import json

import pytest

from services.context import JobContext, TireRecord
from services.evaluation import scope_omc, simulation_inputs
from services.spec import JobSpec, resolve_spec
from tests.paths import MF61_TIR, MF62_TIR


def _stored() -> dict:
    spec = JobSpec.model_validate({
        "base_tire": {"tir": MF62_TIR.read_text()},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "straight_braking"}],
        "targets_from_tire": {"tire": {"tir": MF61_TIR.read_text()}},
        "design_variables": [{"cv": "ky_nom", "axle": "front"}, {"cv": "mu_x_nom"}],
        "optimizer": {"strategy": "cmaes", "surrogate": {"doe_size": 32}},
    })  # fmt: skip
    return resolve_spec(spec, lambda _id: None)


def test_the_stored_form_round_trips_key_for_key():
    stored = _stored()
    ctx = JobContext.from_stored(json.loads(json.dumps(stored)))
    assert ctx.stored() == json.loads(json.dumps(stored))
    assert list(ctx.stored()) == list(stored)  # the column's key order too
    assert ctx.cv_names == ["ky_nom@front", "mu_x_nom"] and len(ctx.lb) == len(ctx.ub) == 2
    assert isinstance(ctx.target_tire, TireRecord) and ctx.target_tire.version == "6.1"
    assert ctx.base_tire.version == "6.2" and ctx.surrogate["doe_size"] == 32
    assert [m.name for m in ctx.maneuver_specs()] == ["ramp_steer", "straight_braking"]
    assert ctx.maneuver_settings("ramp_steer") == {} and ctx.maneuver_settings("sine") is None
    assert ctx.vehicle_model().mass == stored["vehicle"]["mass"]
    assert JobContext.of(ctx) is ctx


def test_scopes_are_added_and_named_when_unknown():
    ctx = JobContext.from_stored(_stored())
    braking = [n for n in ctx.omc if n in ("stopping_distance", "mfdd")]
    with_scope = ctx.changed(scopes={"partial": braking})
    stored = with_scope.stored()
    assert stored["scopes"] == {"partial": braking}
    assert {k: v for k, v in stored.items() if k != "scopes"} == ctx.stored()
    assert scope_omc(stored, None) == ctx.omc
    assert scope_omc(stored, "partial") == braking
    with pytest.raises(ValueError, match=r"scope: 'check' is not one of the job's \(partial\)"):
        scope_omc(stored, "check")
    inputs = simulation_inputs("test-context-job", stored)
    assert inputs.omc == ctx.omc and inputs.cv_names == ctx.cv_names
