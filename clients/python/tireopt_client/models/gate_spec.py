from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="GateSpec")


@_attrs_define
class GateSpec:
    """Thresholds of the meta-model's quality gate (:class:`analysis.metamodel.QualityGate`;
    its docstring justifies the defaults). All must hold for an OMC to be modelled.

        Attributes:
            max_abs_intercept_frac (float | Unset):  Default: 0.03.
            max_missing_frac (float | Unset):  Default: 0.1.
            max_nrmse (float | Unset): RMSE / the OMC's range Default: 0.03.
            min_r (float | Unset): Pearson R of predicted vs actual Default: 0.99.
            min_r2 (float | Unset): R² of the predictions as they are Default: 0.98.
            min_samples (int | Unset):  Default: 16.
            slope_max (float | Unset):  Default: 1.05.
            slope_min (float | Unset):  Default: 0.95.
    """

    max_abs_intercept_frac: float | Unset = 0.03
    max_missing_frac: float | Unset = 0.1
    max_nrmse: float | Unset = 0.03
    min_r: float | Unset = 0.99
    min_r2: float | Unset = 0.98
    min_samples: int | Unset = 16
    slope_max: float | Unset = 1.05
    slope_min: float | Unset = 0.95

    def to_dict(self) -> dict[str, Any]:
        max_abs_intercept_frac = self.max_abs_intercept_frac

        max_missing_frac = self.max_missing_frac

        max_nrmse = self.max_nrmse

        min_r = self.min_r

        min_r2 = self.min_r2

        min_samples = self.min_samples

        slope_max = self.slope_max

        slope_min = self.slope_min

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if max_abs_intercept_frac is not UNSET:
            field_dict["max_abs_intercept_frac"] = max_abs_intercept_frac
        if max_missing_frac is not UNSET:
            field_dict["max_missing_frac"] = max_missing_frac
        if max_nrmse is not UNSET:
            field_dict["max_nrmse"] = max_nrmse
        if min_r is not UNSET:
            field_dict["min_r"] = min_r
        if min_r2 is not UNSET:
            field_dict["min_r2"] = min_r2
        if min_samples is not UNSET:
            field_dict["min_samples"] = min_samples
        if slope_max is not UNSET:
            field_dict["slope_max"] = slope_max
        if slope_min is not UNSET:
            field_dict["slope_min"] = slope_min

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        max_abs_intercept_frac = d.pop("max_abs_intercept_frac", UNSET)

        max_missing_frac = d.pop("max_missing_frac", UNSET)

        max_nrmse = d.pop("max_nrmse", UNSET)

        min_r = d.pop("min_r", UNSET)

        min_r2 = d.pop("min_r2", UNSET)

        min_samples = d.pop("min_samples", UNSET)

        slope_max = d.pop("slope_max", UNSET)

        slope_min = d.pop("slope_min", UNSET)

        gate_spec = cls(
            max_abs_intercept_frac=max_abs_intercept_frac,
            max_missing_frac=max_missing_frac,
            max_nrmse=max_nrmse,
            min_r=min_r,
            min_r2=min_r2,
            min_samples=min_samples,
            slope_max=slope_max,
            slope_min=slope_min,
        )

        return gate_spec
