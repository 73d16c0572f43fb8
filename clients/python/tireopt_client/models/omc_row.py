from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="OMCRow")


@_attrs_define
class OMCRow:
    """
    Attributes:
        error (float | None): This criterion's term of Err [%]
        omc (str):
        range_ (float):
        target (float):
        value (float | None):
        weight (float):
    """

    error: float | None
    omc: str
    range_: float
    target: float
    value: float | None
    weight: float
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        error: float | None
        error = self.error

        omc = self.omc

        range_ = self.range_

        target = self.target

        value: float | None
        value = self.value

        weight = self.weight

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "error": error,
                "omc": omc,
                "range": range_,
                "target": target,
                "value": value,
                "weight": weight,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)

        def _parse_error(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        error = _parse_error(d.pop("error"))

        omc = d.pop("omc")

        range_ = d.pop("range")

        target = d.pop("target")

        def _parse_value(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        value = _parse_value(d.pop("value"))

        weight = d.pop("weight")

        omc_row = cls(
            error=error,
            omc=omc,
            range_=range_,
            target=target,
            value=value,
            weight=weight,
        )

        omc_row.additional_properties = d
        return omc_row

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
