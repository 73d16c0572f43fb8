from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define

from ..models.optimizer_spec_strategy import OptimizerSpecStrategy
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.optimizer_spec_settings import OptimizerSpecSettings


T = TypeVar("T", bound="OptimizerSpec")


@_attrs_define
class OptimizerSpec:
    """``strategy`` (ga | cmaes | de) and its settings (GA names as in ``ga.settings``).

    Attributes:
        settings (OptimizerSpecSettings | Unset):
        strategy (OptimizerSpecStrategy | Unset):  Default: OptimizerSpecStrategy.GA.
    """

    settings: OptimizerSpecSettings | Unset = UNSET
    strategy: OptimizerSpecStrategy | Unset = OptimizerSpecStrategy.GA

    def to_dict(self) -> dict[str, Any]:
        settings: dict[str, Any] | Unset = UNSET
        if not isinstance(self.settings, Unset):
            settings = self.settings.to_dict()

        strategy: str | Unset = UNSET
        if not isinstance(self.strategy, Unset):
            strategy = self.strategy.value

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if settings is not UNSET:
            field_dict["settings"] = settings
        if strategy is not UNSET:
            field_dict["strategy"] = strategy

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.optimizer_spec_settings import OptimizerSpecSettings  # noqa: PLC0415

        d = dict(src_dict)
        _settings = d.pop("settings", UNSET)
        settings: OptimizerSpecSettings | Unset
        if isinstance(_settings, Unset):
            settings = UNSET
        else:
            settings = OptimizerSpecSettings.from_dict(_settings)

        _strategy = d.pop("strategy", UNSET)
        strategy: OptimizerSpecStrategy | Unset
        if isinstance(_strategy, Unset):
            strategy = UNSET
        else:
            strategy = OptimizerSpecStrategy(_strategy)

        optimizer_spec = cls(
            settings=settings,
            strategy=strategy,
        )

        return optimizer_spec
