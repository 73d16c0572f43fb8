from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.optimizer_spec_strategy import OptimizerSpecStrategy
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.optimizer_spec_settings import OptimizerSpecSettings
    from ..models.surrogate_spec import SurrogateSpec


T = TypeVar("T", bound="OptimizerSpec")


@_attrs_define
class OptimizerSpec:
    """``strategy`` and its settings (:mod:`ga.factory`; GA names as in ``ga.settings``):
    ``auto`` (the default: a global phase handing over to multi-start least squares,
    :mod:`ga.auto`, ADR 0019), ``ga+lsq`` (the method's GA, then least squares), ``ga`` (the
    method's GA alone), ``cmaes``, ``de``, ``lsq``. ``surrogate`` switches on the
    meta-model-assisted loop (:class:`SurrogateSpec`) of a single strategy: with a
    population strategy the meta-model ranks each generation, with ``lsq`` it supplies the
    Jacobian rows of the criteria it is trusted with (the DoE then starts the run).

        Attributes:
            settings (OptimizerSpecSettings | Unset):
            strategy (OptimizerSpecStrategy | Unset):  Default: OptimizerSpecStrategy.AUTO.
            surrogate (None | SurrogateSpec | Unset):
    """

    settings: OptimizerSpecSettings | Unset = UNSET
    strategy: OptimizerSpecStrategy | Unset = OptimizerSpecStrategy.AUTO
    surrogate: None | SurrogateSpec | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.surrogate_spec import SurrogateSpec  # noqa: PLC0415

        settings: dict[str, Any] | Unset = UNSET
        if not isinstance(self.settings, Unset):
            settings = self.settings.to_dict()

        strategy: str | Unset = UNSET
        if not isinstance(self.strategy, Unset):
            strategy = self.strategy.value

        surrogate: dict[str, Any] | None | Unset
        if isinstance(self.surrogate, Unset):
            surrogate = UNSET
        elif isinstance(self.surrogate, SurrogateSpec):
            surrogate = self.surrogate.to_dict()
        else:
            surrogate = self.surrogate

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if settings is not UNSET:
            field_dict["settings"] = settings
        if strategy is not UNSET:
            field_dict["strategy"] = strategy
        if surrogate is not UNSET:
            field_dict["surrogate"] = surrogate

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.optimizer_spec_settings import OptimizerSpecSettings  # noqa: PLC0415
        from ..models.surrogate_spec import SurrogateSpec  # noqa: PLC0415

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

        def _parse_surrogate(data: object) -> None | SurrogateSpec | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                surrogate_type_0 = SurrogateSpec.from_dict(data)

                return surrogate_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | SurrogateSpec | Unset, data)

        surrogate = _parse_surrogate(d.pop("surrogate", UNSET))

        optimizer_spec = cls(
            settings=settings,
            strategy=strategy,
            surrogate=surrogate,
        )

        return optimizer_spec
