from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="TireRef")


@_attrs_define
class TireRef:
    """A tire: an uploaded one (``tire_id``) or the text of a ``.tir`` file (``tir``).

    Attributes:
        tir (None | str | Unset):
        tire_id (None | str | Unset):
    """

    tir: None | str | Unset = UNSET
    tire_id: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        tir: None | str | Unset
        if isinstance(self.tir, Unset):
            tir = UNSET
        else:
            tir = self.tir

        tire_id: None | str | Unset
        if isinstance(self.tire_id, Unset):
            tire_id = UNSET
        else:
            tire_id = self.tire_id

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if tir is not UNSET:
            field_dict["tir"] = tir
        if tire_id is not UNSET:
            field_dict["tire_id"] = tire_id

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)

        def _parse_tir(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        tir = _parse_tir(d.pop("tir", UNSET))

        def _parse_tire_id(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        tire_id = _parse_tire_id(d.pop("tire_id", UNSET))

        tire_ref = cls(
            tir=tir,
            tire_id=tire_id,
        )

        return tire_ref
