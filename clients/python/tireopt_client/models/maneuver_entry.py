from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.maneuver_entry_settings import ManeuverEntrySettings


T = TypeVar("T", bound="ManeuverEntry")


@_attrs_define
class ManeuverEntry:
    """
    Attributes:
        name (str):
        omc (list[str]):
        settings (ManeuverEntrySettings): Default settings (units in the names)
        standard (str):
        title (str):
    """

    name: str
    omc: list[str]
    settings: ManeuverEntrySettings
    standard: str
    title: str
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        name = self.name

        omc = self.omc

        settings = self.settings.to_dict()

        standard = self.standard

        title = self.title

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "name": name,
                "omc": omc,
                "settings": settings,
                "standard": standard,
                "title": title,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.maneuver_entry_settings import ManeuverEntrySettings  # noqa: PLC0415

        d = dict(src_dict)
        name = d.pop("name")

        omc = cast(list[str], d.pop("omc"))

        settings = ManeuverEntrySettings.from_dict(d.pop("settings"))

        standard = d.pop("standard")

        title = d.pop("title")

        maneuver_entry = cls(
            name=name,
            omc=omc,
            settings=settings,
            standard=standard,
            title=title,
        )

        maneuver_entry.additional_properties = d
        return maneuver_entry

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
