from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="SettingEntry")


@_attrs_define
class SettingEntry:
    """
    Attributes:
        default (Any):
        description (str):
        name (str):
        type_ (str): JSON type: integer, number, boolean or string
        choices (list[Any] | None | Unset): Allowed values (strings)
        exclusive_maximum (float | None | Unset):
        exclusive_minimum (float | None | Unset):
        maximum (float | None | Unset): Inclusive upper limit
        minimum (float | None | Unset): Inclusive lower limit
    """

    default: Any
    description: str
    name: str
    type_: str
    choices: list[Any] | None | Unset = UNSET
    exclusive_maximum: float | None | Unset = UNSET
    exclusive_minimum: float | None | Unset = UNSET
    maximum: float | None | Unset = UNSET
    minimum: float | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        default = self.default

        description = self.description

        name = self.name

        type_ = self.type_

        choices: list[Any] | None | Unset
        if isinstance(self.choices, Unset):
            choices = UNSET
        elif isinstance(self.choices, list):
            choices = self.choices

        else:
            choices = self.choices

        exclusive_maximum: float | None | Unset
        if isinstance(self.exclusive_maximum, Unset):
            exclusive_maximum = UNSET
        else:
            exclusive_maximum = self.exclusive_maximum

        exclusive_minimum: float | None | Unset
        if isinstance(self.exclusive_minimum, Unset):
            exclusive_minimum = UNSET
        else:
            exclusive_minimum = self.exclusive_minimum

        maximum: float | None | Unset
        if isinstance(self.maximum, Unset):
            maximum = UNSET
        else:
            maximum = self.maximum

        minimum: float | None | Unset
        if isinstance(self.minimum, Unset):
            minimum = UNSET
        else:
            minimum = self.minimum

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "default": default,
                "description": description,
                "name": name,
                "type": type_,
            }
        )
        if choices is not UNSET:
            field_dict["choices"] = choices
        if exclusive_maximum is not UNSET:
            field_dict["exclusive_maximum"] = exclusive_maximum
        if exclusive_minimum is not UNSET:
            field_dict["exclusive_minimum"] = exclusive_minimum
        if maximum is not UNSET:
            field_dict["maximum"] = maximum
        if minimum is not UNSET:
            field_dict["minimum"] = minimum

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        default = d.pop("default")

        description = d.pop("description")

        name = d.pop("name")

        type_ = d.pop("type")

        def _parse_choices(data: object) -> list[Any] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                choices_type_0 = cast(list[Any], data)

                return choices_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[Any] | None | Unset, data)

        choices = _parse_choices(d.pop("choices", UNSET))

        def _parse_exclusive_maximum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        exclusive_maximum = _parse_exclusive_maximum(d.pop("exclusive_maximum", UNSET))

        def _parse_exclusive_minimum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        exclusive_minimum = _parse_exclusive_minimum(d.pop("exclusive_minimum", UNSET))

        def _parse_maximum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        maximum = _parse_maximum(d.pop("maximum", UNSET))

        def _parse_minimum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        minimum = _parse_minimum(d.pop("minimum", UNSET))

        setting_entry = cls(
            default=default,
            description=description,
            name=name,
            type_=type_,
            choices=choices,
            exclusive_maximum=exclusive_maximum,
            exclusive_minimum=exclusive_minimum,
            maximum=maximum,
            minimum=minimum,
        )

        setting_entry.additional_properties = d
        return setting_entry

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
