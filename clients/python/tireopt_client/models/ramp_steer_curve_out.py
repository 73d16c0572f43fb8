from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="RampSteerCurveOut")


@_attrs_define
class RampSteerCurveOut:
    """Rising branch of the ramp steer (ISO 8855), resampled in a_y.

    Attributes:
        ay (list[float | None]): Lateral acceleration [m/s²]
        beta (list[float | None]): Side-slip angle β [rad]
        delta_h (list[float | None]): Steering-wheel angle δ_H [rad]
    """

    ay: list[float | None]
    beta: list[float | None]
    delta_h: list[float | None]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        ay = []
        for ay_item_data in self.ay:
            ay_item: float | None
            ay_item = ay_item_data
            ay.append(ay_item)

        beta = []
        for beta_item_data in self.beta:
            beta_item: float | None
            beta_item = beta_item_data
            beta.append(beta_item)

        delta_h = []
        for delta_h_item_data in self.delta_h:
            delta_h_item: float | None
            delta_h_item = delta_h_item_data
            delta_h.append(delta_h_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "ay": ay,
                "beta": beta,
                "delta_h": delta_h,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        ay = []
        _ay = d.pop("ay")
        for ay_item_data in _ay:

            def _parse_ay_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            ay_item = _parse_ay_item(ay_item_data)

            ay.append(ay_item)

        beta = []
        _beta = d.pop("beta")
        for beta_item_data in _beta:

            def _parse_beta_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            beta_item = _parse_beta_item(beta_item_data)

            beta.append(beta_item)

        delta_h = []
        _delta_h = d.pop("delta_h")
        for delta_h_item_data in _delta_h:

            def _parse_delta_h_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            delta_h_item = _parse_delta_h_item(delta_h_item_data)

            delta_h.append(delta_h_item)

        ramp_steer_curve_out = cls(
            ay=ay,
            beta=beta,
            delta_h=delta_h,
        )

        ramp_steer_curve_out.additional_properties = d
        return ramp_steer_curve_out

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
