from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.job_curves_out_ramp_steer import JobCurvesOutRampSteer
    from ..models.job_curves_out_tires import JobCurvesOutTires


T = TypeVar("T", bound="JobCurvesOut")


@_attrs_define
class JobCurvesOut:
    """
    Attributes:
        individual_id (int | None): The best individual the curves are of
        ramp_steer (JobCurvesOutRampSteer):
        tires (JobCurvesOutTires): base, target (if any), best (if any; a per-axle design: 'best front' and 'best rear')
    """

    individual_id: int | None
    ramp_steer: JobCurvesOutRampSteer
    tires: JobCurvesOutTires
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        individual_id: int | None
        individual_id = self.individual_id

        ramp_steer = self.ramp_steer.to_dict()

        tires = self.tires.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "individual_id": individual_id,
                "ramp_steer": ramp_steer,
                "tires": tires,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.job_curves_out_ramp_steer import JobCurvesOutRampSteer  # noqa: PLC0415
        from ..models.job_curves_out_tires import JobCurvesOutTires  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_individual_id(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        individual_id = _parse_individual_id(d.pop("individual_id"))

        ramp_steer = JobCurvesOutRampSteer.from_dict(d.pop("ramp_steer"))

        tires = JobCurvesOutTires.from_dict(d.pop("tires"))

        job_curves_out = cls(
            individual_id=individual_id,
            ramp_steer=ramp_steer,
            tires=tires,
        )

        job_curves_out.additional_properties = d
        return job_curves_out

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
