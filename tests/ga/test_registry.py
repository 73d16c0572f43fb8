"""The strategy registry (ga.factory.REGISTRY) is the one list of strategies: the job spec's
enumeration, the API catalogue, the meta-model assistance rule and the cost model come from
each registered class, and every entry is complete."""

from __future__ import annotations

import pydantic
import pytest

from ga.base import Optimizer, SettingsError
from ga.factory import REGISTRY, STRATEGIES, strategy_class, surrogate_assist
from services.spec import OptimizerSpec, default_max_generations, strategy_catalogue


@pytest.mark.parametrize("name", list(REGISTRY))
def test_every_entry_is_a_complete_optimizer(name):
    cls = strategy_class(name)
    assert issubclass(cls, Optimizer) and cls.strategy == name
    assert cls.title and cls.summary and cls.use_when and cls.stop_rules
    assert issubclass(cls.settings_type, pydantic.BaseModel)
    settings = cls.settings_type.validated({})
    assert cls.largest_generation(settings, 7) >= 1
    assert cls.surrogate_assist in ("ranking", "jacobian", None)
    assert default_max_generations(name) == settings.max_generations


def test_the_spec_and_the_catalogue_follow_the_registry():
    """The job spec accepts exactly the registered strategies (the first is its default),
    and the catalogue lists them in the registry's order."""
    field = OptimizerSpec.model_json_schema()["properties"]["strategy"]
    assert tuple(field["enum"]) == STRATEGIES and field["default"] == STRATEGIES[0]
    assert OptimizerSpec().strategy == STRATEGIES[0]
    with pytest.raises(pydantic.ValidationError, match="strategy"):
        OptimizerSpec(strategy="simplex")
    assert [s for s, _, _ in strategy_catalogue()] == list(STRATEGIES)
    with pytest.raises(SettingsError, match="unknown 'simplex'; known: auto"):
        strategy_class("simplex")


def test_meta_model_assistance_is_the_classes_own():
    """lsq takes Jacobian rows, the population searches a ranking, the composites none (a
    job asking for a surrogate with them is refused naming the strategies that can)."""
    assert surrogate_assist("lsq") == "jacobian"
    assert {s for s in STRATEGIES if surrogate_assist(s) == "ranking"} >= {"ga", "cmaes", "de"}
    assert surrogate_assist("auto") is None and surrogate_assist("ga+lsq") is None


def test_a_surrogate_job_with_a_strategy_that_cannot_use_it_is_refused_naming_those_that_can():
    from services.spec import JobSpec
    from tests.services.surrogate_case import SPEC

    spec = {**SPEC, "optimizer": {**SPEC["optimizer"], "strategy": "auto", "settings": {}}}
    able = [s for s in STRATEGIES if surrogate_assist(s) is not None]
    with pytest.raises(pydantic.ValidationError, match="not with strategy 'auto'; choose one "
                       f"of {', '.join(able)}"):  # fmt: skip
        JobSpec.model_validate(spec).check_optimizer()


@pytest.mark.parametrize("name", list(REGISTRY))
def test_a_callers_clock_counts_for_max_wall_s(name):
    """``set_elapsed``: a caller whose evaluations run elsewhere sets the run's clock (the
    coordinator counts the job's whole time); the next tell stops on ``max_wall_s``."""
    import numpy as np

    from ga.base import DesignSpace, Objective
    from ga.factory import make_optimizer

    space = DesignSpace.from_bounds(["a", "b"], [0.0, 0.0], [1.0, 1.0])
    opt = make_optimizer(name, space, Objective.create([2.0, 2.0]),
                         {"target_error": 0.0, "max_wall_s": 50.0}, 0)  # fmt: skip
    x = opt.ask()
    opt.set_elapsed(49.0)
    assert 49.0 <= opt.elapsed() < 50.0
    opt.set_elapsed(60.0)
    opt.tell(omc=np.asarray(x) ** 2)
    assert opt.stop_reason == "max_wall_s", opt.stop_reason
