from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.job_status import JobStatus
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.job_out_spec_type_0 import JobOutSpecType0


T = TypeVar("T", bound="JobOut")


@_attrs_define
class JobOut:
    """
    Attributes:
        best_error (float | None): Best Err so far [%]
        created_at (datetime.datetime):
        design_variables (list[str]):
        error_message (None | str):
        evaluations (int):
        finished_at (datetime.datetime | None):
        generations (int): Generations told so far
        id (str):
        max_generations (int): Generation cap of the job (its progress scale)
        name (None | str):
        omc (list[str]): OMC names of the objective, in order
        seed (int):
        started_at (datetime.datetime | None):
        status (JobStatus): QUEUED → RUNNING → COMPLETED | FAILED; QUEUED/RUNNING → CANCELLING → CANCELLED.
        version (int):
        spec (JobOutSpecType0 | None | Unset): The submitted spec as validated: only with ?include=spec (it holds the
            tires' .tir texts), and in the response of POST /v1/jobs
    """

    best_error: float | None
    created_at: datetime.datetime
    design_variables: list[str]
    error_message: None | str
    evaluations: int
    finished_at: datetime.datetime | None
    generations: int
    id: str
    max_generations: int
    name: None | str
    omc: list[str]
    seed: int
    started_at: datetime.datetime | None
    status: JobStatus
    version: int
    spec: JobOutSpecType0 | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.job_out_spec_type_0 import JobOutSpecType0  # noqa: PLC0415

        best_error: float | None
        best_error = self.best_error

        created_at = self.created_at.isoformat()

        design_variables = self.design_variables

        error_message: None | str
        error_message = self.error_message

        evaluations = self.evaluations

        finished_at: None | str
        if isinstance(self.finished_at, datetime.datetime):
            finished_at = self.finished_at.isoformat()
        else:
            finished_at = self.finished_at

        generations = self.generations

        id = self.id

        max_generations = self.max_generations

        name: None | str
        name = self.name

        omc = self.omc

        seed = self.seed

        started_at: None | str
        if isinstance(self.started_at, datetime.datetime):
            started_at = self.started_at.isoformat()
        else:
            started_at = self.started_at

        status = self.status.value

        version = self.version

        spec: dict[str, Any] | None | Unset
        if isinstance(self.spec, Unset):
            spec = UNSET
        elif isinstance(self.spec, JobOutSpecType0):
            spec = self.spec.to_dict()
        else:
            spec = self.spec

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "best_error": best_error,
                "created_at": created_at,
                "design_variables": design_variables,
                "error_message": error_message,
                "evaluations": evaluations,
                "finished_at": finished_at,
                "generations": generations,
                "id": id,
                "max_generations": max_generations,
                "name": name,
                "omc": omc,
                "seed": seed,
                "started_at": started_at,
                "status": status,
                "version": version,
            }
        )
        if spec is not UNSET:
            field_dict["spec"] = spec

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.job_out_spec_type_0 import JobOutSpecType0  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_best_error(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        best_error = _parse_best_error(d.pop("best_error"))

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        design_variables = cast(list[str], d.pop("design_variables"))

        def _parse_error_message(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        error_message = _parse_error_message(d.pop("error_message"))

        evaluations = d.pop("evaluations")

        def _parse_finished_at(data: object) -> datetime.datetime | None:
            if data is None:
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                finished_at_type_0 = datetime.datetime.fromisoformat(data)

                return finished_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None, data)

        finished_at = _parse_finished_at(d.pop("finished_at"))

        generations = d.pop("generations")

        id = d.pop("id")

        max_generations = d.pop("max_generations")

        def _parse_name(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        name = _parse_name(d.pop("name"))

        omc = cast(list[str], d.pop("omc"))

        seed = d.pop("seed")

        def _parse_started_at(data: object) -> datetime.datetime | None:
            if data is None:
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                started_at_type_0 = datetime.datetime.fromisoformat(data)

                return started_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None, data)

        started_at = _parse_started_at(d.pop("started_at"))

        status = JobStatus(d.pop("status"))

        version = d.pop("version")

        def _parse_spec(data: object) -> JobOutSpecType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                spec_type_0 = JobOutSpecType0.from_dict(data)

                return spec_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(JobOutSpecType0 | None | Unset, data)

        spec = _parse_spec(d.pop("spec", UNSET))

        job_out = cls(
            best_error=best_error,
            created_at=created_at,
            design_variables=design_variables,
            error_message=error_message,
            evaluations=evaluations,
            finished_at=finished_at,
            generations=generations,
            id=id,
            max_generations=max_generations,
            name=name,
            omc=omc,
            seed=seed,
            started_at=started_at,
            status=status,
            version=version,
            spec=spec,
        )

        job_out.additional_properties = d
        return job_out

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
