from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="TireCurvesOut")


@_attrs_define
class TireCurvesOut:
    """Pure-slip curves (γ = 0, ISO-W) at each load; ``fy``/``fx``/``mz`` one row per load.

    Attributes:
        alpha (list[float | None]): Slip angles [rad]
        alpha_deg (list[float | None]): The same slip angles [deg]
        fx (list[list[float | None]]): Longitudinal force F_x(κ) [N]
        fy (list[list[float | None]]): Lateral force F_y(α) [N]
        kappa (list[float | None]): Slip ratios [-]
        loads (list[float]): Vertical loads [N]
        mz (list[list[float | None]]): Aligning torque M_z(α) [N m]
    """

    alpha: list[float | None]
    alpha_deg: list[float | None]
    fx: list[list[float | None]]
    fy: list[list[float | None]]
    kappa: list[float | None]
    loads: list[float]
    mz: list[list[float | None]]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        alpha = []
        for alpha_item_data in self.alpha:
            alpha_item: float | None
            alpha_item = alpha_item_data
            alpha.append(alpha_item)

        alpha_deg = []
        for alpha_deg_item_data in self.alpha_deg:
            alpha_deg_item: float | None
            alpha_deg_item = alpha_deg_item_data
            alpha_deg.append(alpha_deg_item)

        fx = []
        for fx_item_data in self.fx:
            fx_item = []
            for fx_item_item_data in fx_item_data:
                fx_item_item: float | None
                fx_item_item = fx_item_item_data
                fx_item.append(fx_item_item)

            fx.append(fx_item)

        fy = []
        for fy_item_data in self.fy:
            fy_item = []
            for fy_item_item_data in fy_item_data:
                fy_item_item: float | None
                fy_item_item = fy_item_item_data
                fy_item.append(fy_item_item)

            fy.append(fy_item)

        kappa = []
        for kappa_item_data in self.kappa:
            kappa_item: float | None
            kappa_item = kappa_item_data
            kappa.append(kappa_item)

        loads = self.loads

        mz = []
        for mz_item_data in self.mz:
            mz_item = []
            for mz_item_item_data in mz_item_data:
                mz_item_item: float | None
                mz_item_item = mz_item_item_data
                mz_item.append(mz_item_item)

            mz.append(mz_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "alpha": alpha,
                "alpha_deg": alpha_deg,
                "fx": fx,
                "fy": fy,
                "kappa": kappa,
                "loads": loads,
                "mz": mz,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        alpha = []
        _alpha = d.pop("alpha")
        for alpha_item_data in _alpha:

            def _parse_alpha_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            alpha_item = _parse_alpha_item(alpha_item_data)

            alpha.append(alpha_item)

        alpha_deg = []
        _alpha_deg = d.pop("alpha_deg")
        for alpha_deg_item_data in _alpha_deg:

            def _parse_alpha_deg_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            alpha_deg_item = _parse_alpha_deg_item(alpha_deg_item_data)

            alpha_deg.append(alpha_deg_item)

        fx = []
        _fx = d.pop("fx")
        for fx_item_data in _fx:
            fx_item = []
            _fx_item = fx_item_data
            for fx_item_item_data in _fx_item:

                def _parse_fx_item_item(data: object) -> float | None:
                    if data is None:
                        return data
                    return cast(float | None, data)

                fx_item_item = _parse_fx_item_item(fx_item_item_data)

                fx_item.append(fx_item_item)

            fx.append(fx_item)

        fy = []
        _fy = d.pop("fy")
        for fy_item_data in _fy:
            fy_item = []
            _fy_item = fy_item_data
            for fy_item_item_data in _fy_item:

                def _parse_fy_item_item(data: object) -> float | None:
                    if data is None:
                        return data
                    return cast(float | None, data)

                fy_item_item = _parse_fy_item_item(fy_item_item_data)

                fy_item.append(fy_item_item)

            fy.append(fy_item)

        kappa = []
        _kappa = d.pop("kappa")
        for kappa_item_data in _kappa:

            def _parse_kappa_item(data: object) -> float | None:
                if data is None:
                    return data
                return cast(float | None, data)

            kappa_item = _parse_kappa_item(kappa_item_data)

            kappa.append(kappa_item)

        loads = cast(list[float], d.pop("loads"))

        mz = []
        _mz = d.pop("mz")
        for mz_item_data in _mz:
            mz_item = []
            _mz_item = mz_item_data
            for mz_item_item_data in _mz_item:

                def _parse_mz_item_item(data: object) -> float | None:
                    if data is None:
                        return data
                    return cast(float | None, data)

                mz_item_item = _parse_mz_item_item(mz_item_item_data)

                mz_item.append(mz_item_item)

            mz.append(mz_item)

        tire_curves_out = cls(
            alpha=alpha,
            alpha_deg=alpha_deg,
            fx=fx,
            fy=fy,
            kappa=kappa,
            loads=loads,
            mz=mz,
        )

        tire_curves_out.additional_properties = d
        return tire_curves_out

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
