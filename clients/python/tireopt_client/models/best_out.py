from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.individual_out import IndividualOut
    from ..models.omc_row import OMCRow


T = TypeVar("T", bound="BestOut")


@_attrs_define
class BestOut:
    """
    Attributes:
        individual (IndividualOut | None): Lowest Err so far (null: none yet)
        omc_table (list[OMCRow]):
    """

    individual: IndividualOut | None
    omc_table: list[OMCRow]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.individual_out import IndividualOut  # noqa: PLC0415

        individual: dict[str, Any] | None
        if isinstance(self.individual, IndividualOut):
            individual = self.individual.to_dict()
        else:
            individual = self.individual

        omc_table = []
        for omc_table_item_data in self.omc_table:
            omc_table_item = omc_table_item_data.to_dict()
            omc_table.append(omc_table_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "individual": individual,
                "omc_table": omc_table,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.individual_out import IndividualOut  # noqa: PLC0415
        from ..models.omc_row import OMCRow  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_individual(data: object) -> IndividualOut | None:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                individual_type_0 = IndividualOut.from_dict(data)

                return individual_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(IndividualOut | None, data)

        individual = _parse_individual(d.pop("individual"))

        omc_table = []
        _omc_table = d.pop("omc_table")
        for omc_table_item_data in _omc_table:
            omc_table_item = OMCRow.from_dict(omc_table_item_data)

            omc_table.append(omc_table_item)

        best_out = cls(
            individual=individual,
            omc_table=omc_table,
        )

        best_out.additional_properties = d
        return best_out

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
