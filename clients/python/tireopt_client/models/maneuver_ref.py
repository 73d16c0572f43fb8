from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define

from ..models.maneuver_ref_name import ManeuverRefName
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.maneuver_ref_settings import ManeuverRefSettings


T = TypeVar("T", bound="ManeuverRef")


@_attrs_define
class ManeuverRef:
    """A catalogue maneuver with optional settings (field names as in ``docs/maneuvers.md``).

    ``settings`` is stored as validated: the given fields only, with their validated values
    (a number sent as a string is stored as the number).

        Attributes:
            name (ManeuverRefName): A catalogue maneuver (an unknown name is a 422 listing the known ones)
            settings (ManeuverRefSettings | Unset):
    """

    name: ManeuverRefName
    settings: ManeuverRefSettings | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        name = self.name.value

        settings: dict[str, Any] | Unset = UNSET
        if not isinstance(self.settings, Unset):
            settings = self.settings.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "name": name,
            }
        )
        if settings is not UNSET:
            field_dict["settings"] = settings

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.maneuver_ref_settings import ManeuverRefSettings  # noqa: PLC0415

        d = dict(src_dict)
        name = ManeuverRefName(d.pop("name"))

        _settings = d.pop("settings", UNSET)
        settings: ManeuverRefSettings | Unset
        if isinstance(_settings, Unset):
            settings = UNSET
        else:
            settings = ManeuverRefSettings.from_dict(_settings)

        maneuver_ref = cls(
            name=name,
            settings=settings,
        )

        return maneuver_ref
