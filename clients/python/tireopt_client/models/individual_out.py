from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.individual_out_cvs import IndividualOutCvs


T = TypeVar("T", bound="IndividualOut")


@_attrs_define
class IndividualOut:
    """
    Attributes:
        attempt (int):
        cvs (IndividualOutCvs):
        error (float | None):
        eval_s (float | None):
        generation (int):
        id (int):
        index (int):
        omc (list[float | None] | None):
        reason (None | str):
        status (str):
        meta_error (float | None | Unset): Surrogate jobs: the error the meta-model ranked this design by [%]
        scope (None | str | Unset): The criteria subset the row was last evaluated for, as the job's driver named it (a
            meta-model-assisted job: 'partial' = the real OMC only, 'check'/'fallback' = the rest of them); None: every OMC
    """

    attempt: int
    cvs: IndividualOutCvs
    error: float | None
    eval_s: float | None
    generation: int
    id: int
    index: int
    omc: list[float | None] | None
    reason: None | str
    status: str
    meta_error: float | None | Unset = UNSET
    scope: None | str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        attempt = self.attempt

        cvs = self.cvs.to_dict()

        error: float | None
        error = self.error

        eval_s: float | None
        eval_s = self.eval_s

        generation = self.generation

        id = self.id

        index = self.index

        omc: list[float | None] | None
        if isinstance(self.omc, list):
            omc = []
            for omc_type_0_item_data in self.omc:
                omc_type_0_item: float | None
                omc_type_0_item = omc_type_0_item_data
                omc.append(omc_type_0_item)

        else:
            omc = self.omc

        reason: None | str
        reason = self.reason

        status = self.status

        meta_error: float | None | Unset
        if isinstance(self.meta_error, Unset):
            meta_error = UNSET
        else:
            meta_error = self.meta_error

        scope: None | str | Unset
        if isinstance(self.scope, Unset):
            scope = UNSET
        else:
            scope = self.scope

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "attempt": attempt,
                "cvs": cvs,
                "error": error,
                "eval_s": eval_s,
                "generation": generation,
                "id": id,
                "index": index,
                "omc": omc,
                "reason": reason,
                "status": status,
            }
        )
        if meta_error is not UNSET:
            field_dict["meta_error"] = meta_error
        if scope is not UNSET:
            field_dict["scope"] = scope

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.individual_out_cvs import IndividualOutCvs  # noqa: PLC0415

        d = dict(src_dict)
        attempt = d.pop("attempt")

        cvs = IndividualOutCvs.from_dict(d.pop("cvs"))

        def _parse_error(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        error = _parse_error(d.pop("error"))

        def _parse_eval_s(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        eval_s = _parse_eval_s(d.pop("eval_s"))

        generation = d.pop("generation")

        id = d.pop("id")

        index = d.pop("index")

        def _parse_omc(data: object) -> list[float | None] | None:
            if data is None:
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                omc_type_0 = []
                _omc_type_0 = data
                for omc_type_0_item_data in _omc_type_0:

                    def _parse_omc_type_0_item(data: object) -> float | None:
                        if data is None:
                            return data
                        return cast(float | None, data)

                    omc_type_0_item = _parse_omc_type_0_item(omc_type_0_item_data)

                    omc_type_0.append(omc_type_0_item)

                return omc_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[float | None] | None, data)

        omc = _parse_omc(d.pop("omc"))

        def _parse_reason(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        reason = _parse_reason(d.pop("reason"))

        status = d.pop("status")

        def _parse_meta_error(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        meta_error = _parse_meta_error(d.pop("meta_error", UNSET))

        def _parse_scope(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        scope = _parse_scope(d.pop("scope", UNSET))

        individual_out = cls(
            attempt=attempt,
            cvs=cvs,
            error=error,
            eval_s=eval_s,
            generation=generation,
            id=id,
            index=index,
            omc=omc,
            reason=reason,
            status=status,
            meta_error=meta_error,
            scope=scope,
        )

        individual_out.additional_properties = d
        return individual_out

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
