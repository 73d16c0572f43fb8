from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.generation_out_surrogate_type_0 import GenerationOutSurrogateType0


T = TypeVar("T", bound="GenerationOut")


@_attrs_define
class GenerationOut:
    """
    Attributes:
        best_error (float | None):
        created_at (datetime.datetime):
        evaluated_at (datetime.datetime | None):
        median_error (float | None):
        mutation_rate (float | None):
        number (int):
        size (int):
        status (str):
        lsq_start (int | None | Unset): Local phase: the least-squares start (0 = the best earlier design)
        phase (None | str | Unset): Composite strategies (auto, ga+lsq): the phase that asked the generation: start
            (Sobol' sample), global (CMA-ES or the GA) or local (least squares)
        surrogate (GenerationOutSurrogateType0 | None | Unset): Surrogate-assisted jobs: the generation's phase (doe,
            partial, check, fallback, real), its mode once told (surrogate or fallback), Kendall τ, designs simulated in
            full/partially and only modelled, and the re-simulated rows' indices
    """

    best_error: float | None
    created_at: datetime.datetime
    evaluated_at: datetime.datetime | None
    median_error: float | None
    mutation_rate: float | None
    number: int
    size: int
    status: str
    lsq_start: int | None | Unset = UNSET
    phase: None | str | Unset = UNSET
    surrogate: GenerationOutSurrogateType0 | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.generation_out_surrogate_type_0 import GenerationOutSurrogateType0  # noqa: PLC0415

        best_error: float | None
        best_error = self.best_error

        created_at = self.created_at.isoformat()

        evaluated_at: None | str
        if isinstance(self.evaluated_at, datetime.datetime):
            evaluated_at = self.evaluated_at.isoformat()
        else:
            evaluated_at = self.evaluated_at

        median_error: float | None
        median_error = self.median_error

        mutation_rate: float | None
        mutation_rate = self.mutation_rate

        number = self.number

        size = self.size

        status = self.status

        lsq_start: int | None | Unset
        if isinstance(self.lsq_start, Unset):
            lsq_start = UNSET
        else:
            lsq_start = self.lsq_start

        phase: None | str | Unset
        if isinstance(self.phase, Unset):
            phase = UNSET
        else:
            phase = self.phase

        surrogate: dict[str, Any] | None | Unset
        if isinstance(self.surrogate, Unset):
            surrogate = UNSET
        elif isinstance(self.surrogate, GenerationOutSurrogateType0):
            surrogate = self.surrogate.to_dict()
        else:
            surrogate = self.surrogate

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "best_error": best_error,
                "created_at": created_at,
                "evaluated_at": evaluated_at,
                "median_error": median_error,
                "mutation_rate": mutation_rate,
                "number": number,
                "size": size,
                "status": status,
            }
        )
        if lsq_start is not UNSET:
            field_dict["lsq_start"] = lsq_start
        if phase is not UNSET:
            field_dict["phase"] = phase
        if surrogate is not UNSET:
            field_dict["surrogate"] = surrogate

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.generation_out_surrogate_type_0 import GenerationOutSurrogateType0  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_best_error(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        best_error = _parse_best_error(d.pop("best_error"))

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        def _parse_evaluated_at(data: object) -> datetime.datetime | None:
            if data is None:
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                evaluated_at_type_0 = datetime.datetime.fromisoformat(data)

                return evaluated_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None, data)

        evaluated_at = _parse_evaluated_at(d.pop("evaluated_at"))

        def _parse_median_error(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        median_error = _parse_median_error(d.pop("median_error"))

        def _parse_mutation_rate(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        mutation_rate = _parse_mutation_rate(d.pop("mutation_rate"))

        number = d.pop("number")

        size = d.pop("size")

        status = d.pop("status")

        def _parse_lsq_start(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        lsq_start = _parse_lsq_start(d.pop("lsq_start", UNSET))

        def _parse_phase(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        phase = _parse_phase(d.pop("phase", UNSET))

        def _parse_surrogate(data: object) -> GenerationOutSurrogateType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                surrogate_type_0 = GenerationOutSurrogateType0.from_dict(data)

                return surrogate_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(GenerationOutSurrogateType0 | None | Unset, data)

        surrogate = _parse_surrogate(d.pop("surrogate", UNSET))

        generation_out = cls(
            best_error=best_error,
            created_at=created_at,
            evaluated_at=evaluated_at,
            median_error=median_error,
            mutation_rate=mutation_rate,
            number=number,
            size=size,
            status=status,
            lsq_start=lsq_start,
            phase=phase,
            surrogate=surrogate,
        )

        generation_out.additional_properties = d
        return generation_out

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
