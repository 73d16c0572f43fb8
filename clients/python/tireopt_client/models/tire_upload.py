from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="TireUpload")


@_attrs_define
class TireUpload:
    """
    Attributes:
        name (str):
        tir (str): Text of the .tir file
    """

    name: str
    tir: str

    def to_dict(self) -> dict[str, Any]:
        name = self.name

        tir = self.tir

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "name": name,
                "tir": tir,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        name = d.pop("name")

        tir = d.pop("tir")

        tire_upload = cls(
            name=name,
            tir=tir,
        )

        return tire_upload
