from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="Target")


@_attrs_define
class Target:
    """One criterion: target value (SI), weight ≥ 0 and optionally its range (> 0, SI).

    Attributes:
        omc (str):
        value (float):
        range_ (float | None | Unset):
        weight (float | Unset):  Default: 1.0.
    """

    omc: str
    value: float
    range_: float | None | Unset = UNSET
    weight: float | Unset = 1.0

    def to_dict(self) -> dict[str, Any]:
        omc = self.omc

        value = self.value

        range_: float | None | Unset
        if isinstance(self.range_, Unset):
            range_ = UNSET
        else:
            range_ = self.range_

        weight = self.weight

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "omc": omc,
                "value": value,
            }
        )
        if range_ is not UNSET:
            field_dict["range"] = range_
        if weight is not UNSET:
            field_dict["weight"] = weight

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        omc = d.pop("omc")

        value = d.pop("value")

        def _parse_range_(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        range_ = _parse_range_(d.pop("range", UNSET))

        weight = d.pop("weight", UNSET)

        target = cls(
            omc=omc,
            value=value,
            range_=range_,
            weight=weight,
        )

        return target
