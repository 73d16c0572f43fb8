from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.design_variable_axle import DesignVariableAxle
from ..types import UNSET, Unset

T = TypeVar("T", bound="DesignVariable")


@_attrs_define
class DesignVariable:
    """A CV varied within ``[lb, ub]`` (catalogue units; default bounds if omitted), on the
    tire of all four wheels (``axle="both"``) or of one axle only (:mod:`sim.axle_designs`).

        Attributes:
            cv (str):
            axle (DesignVariableAxle | Unset): Which tire the CV belongs to: 'both' (all four wheels) or one axle's. A job
                with any 'front'/'rear' variable mounts a front and a rear tire. Default: DesignVariableAxle.BOTH.
            lb (float | None | Unset):
            ub (float | None | Unset):
    """

    cv: str
    axle: DesignVariableAxle | Unset = DesignVariableAxle.BOTH
    lb: float | None | Unset = UNSET
    ub: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        cv = self.cv

        axle: str | Unset = UNSET
        if not isinstance(self.axle, Unset):
            axle = self.axle.value

        lb: float | None | Unset
        if isinstance(self.lb, Unset):
            lb = UNSET
        else:
            lb = self.lb

        ub: float | None | Unset
        if isinstance(self.ub, Unset):
            ub = UNSET
        else:
            ub = self.ub

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "cv": cv,
            }
        )
        if axle is not UNSET:
            field_dict["axle"] = axle
        if lb is not UNSET:
            field_dict["lb"] = lb
        if ub is not UNSET:
            field_dict["ub"] = ub

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        cv = d.pop("cv")

        _axle = d.pop("axle", UNSET)
        axle: DesignVariableAxle | Unset
        if isinstance(_axle, Unset):
            axle = UNSET
        else:
            axle = DesignVariableAxle(_axle)

        def _parse_lb(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        lb = _parse_lb(d.pop("lb", UNSET))

        def _parse_ub(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        ub = _parse_ub(d.pop("ub", UNSET))

        design_variable = cls(
            cv=cv,
            axle=axle,
            lb=lb,
            ub=ub,
        )

        return design_variable
