from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.targets_from_tire_weights_type_0 import TargetsFromTireWeightsType0


T = TypeVar("T", bound="TargetsFromTire")


@_attrs_define
class TargetsFromTire:
    """Targets = the simulated OMC of ``tire`` (the validation workflow).

    Attributes:
        tire (Any): A tire: an uploaded one (``tire_id``) or the text of a ``.tir`` file (``tir``):
            exactly one of the two keys (an explicit null counts as given).
        omc (list[str] | None | Unset):
        weights (None | TargetsFromTireWeightsType0 | Unset):
    """

    tire: Any
    omc: list[str] | None | Unset = UNSET
    weights: None | TargetsFromTireWeightsType0 | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.targets_from_tire_weights_type_0 import TargetsFromTireWeightsType0  # noqa: PLC0415

        tire: Any
        tire = self.tire

        omc: list[str] | None | Unset
        if isinstance(self.omc, Unset):
            omc = UNSET
        elif isinstance(self.omc, list):
            omc = self.omc

        else:
            omc = self.omc

        weights: dict[str, Any] | None | Unset
        if isinstance(self.weights, Unset):
            weights = UNSET
        elif isinstance(self.weights, TargetsFromTireWeightsType0):
            weights = self.weights.to_dict()
        else:
            weights = self.weights

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "tire": tire,
            }
        )
        if omc is not UNSET:
            field_dict["omc"] = omc
        if weights is not UNSET:
            field_dict["weights"] = weights

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.targets_from_tire_weights_type_0 import TargetsFromTireWeightsType0  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_tire(data: object) -> Any:
            return cast(Any, data)

        tire = _parse_tire(d.pop("tire"))

        def _parse_omc(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                omc_type_0 = cast(list[str], data)

                return omc_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        omc = _parse_omc(d.pop("omc", UNSET))

        def _parse_weights(data: object) -> None | TargetsFromTireWeightsType0 | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                weights_type_0 = TargetsFromTireWeightsType0.from_dict(data)

                return weights_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | TargetsFromTireWeightsType0 | Unset, data)

        weights = _parse_weights(d.pop("weights", UNSET))

        targets_from_tire = cls(
            tire=tire,
            omc=omc,
            weights=weights,
        )

        return targets_from_tire
