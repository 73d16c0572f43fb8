from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define

from ..models.surrogate_spec_model import SurrogateSpecModel
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.gate_spec import GateSpec


T = TypeVar("T", bound="SurrogateSpec")


@_attrs_define
class SurrogateSpec:
    """Surrogate-assisted optimization (:mod:`analysis.drivers.surrogate`).

    Generation 0 simulates a Sobol' DoE of ``doe_size`` designs; one ``model`` per OMC is
    trained on it and ``folds``-fold cross-validated, and the quality gate
    (:class:`analysis.metamodel.QualityGate`) picks the OMC it may stand in for. Every later
    generation is ranked with the model; its best ``max(min_top_k, ⌈top_k_frac·n⌉)`` are
    simulated, and if Kendall's τ between their model and real errors is below ``tau_min`` the
    whole generation is simulated (fallback).

        Attributes:
            doe_size (int | Unset): designs of the training DoE Default: 128.
            folds (int | Unset): cross-validation folds of the gate Default: 5.
            gate (GateSpec | Unset): Thresholds of the meta-model's quality gate (:class:`analysis.metamodel.QualityGate`;
                its docstring justifies the defaults). All must hold for an OMC to be modelled.
            min_top_k (int | Unset): at least this many re-simulated Default: 6.
            model (SurrogateSpecModel | Unset): the regressor per OMC Default: SurrogateSpecModel.GP.
            tau_min (float | Unset): Kendall-τ fallback threshold Default: 0.85.
            top_k_frac (float | Unset): share of each generation re-simulated Default: 0.25.
    """

    doe_size: int | Unset = 128
    folds: int | Unset = 5
    gate: GateSpec | Unset = UNSET
    min_top_k: int | Unset = 6
    model: SurrogateSpecModel | Unset = SurrogateSpecModel.GP
    tau_min: float | Unset = 0.85
    top_k_frac: float | Unset = 0.25

    def to_dict(self) -> dict[str, Any]:
        doe_size = self.doe_size

        folds = self.folds

        gate: dict[str, Any] | Unset = UNSET
        if not isinstance(self.gate, Unset):
            gate = self.gate.to_dict()

        min_top_k = self.min_top_k

        model: str | Unset = UNSET
        if not isinstance(self.model, Unset):
            model = self.model.value

        tau_min = self.tau_min

        top_k_frac = self.top_k_frac

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if doe_size is not UNSET:
            field_dict["doe_size"] = doe_size
        if folds is not UNSET:
            field_dict["folds"] = folds
        if gate is not UNSET:
            field_dict["gate"] = gate
        if min_top_k is not UNSET:
            field_dict["min_top_k"] = min_top_k
        if model is not UNSET:
            field_dict["model"] = model
        if tau_min is not UNSET:
            field_dict["tau_min"] = tau_min
        if top_k_frac is not UNSET:
            field_dict["top_k_frac"] = top_k_frac

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.gate_spec import GateSpec  # noqa: PLC0415

        d = dict(src_dict)
        doe_size = d.pop("doe_size", UNSET)

        folds = d.pop("folds", UNSET)

        _gate = d.pop("gate", UNSET)
        gate: GateSpec | Unset
        if isinstance(_gate, Unset):
            gate = UNSET
        else:
            gate = GateSpec.from_dict(_gate)

        min_top_k = d.pop("min_top_k", UNSET)

        _model = d.pop("model", UNSET)
        model: SurrogateSpecModel | Unset
        if isinstance(_model, Unset):
            model = UNSET
        else:
            model = SurrogateSpecModel(_model)

        tau_min = d.pop("tau_min", UNSET)

        top_k_frac = d.pop("top_k_frac", UNSET)

        surrogate_spec = cls(
            doe_size=doe_size,
            folds=folds,
            gate=gate,
            min_top_k=min_top_k,
            model=model,
            tau_min=tau_min,
            top_k_frac=top_k_frac,
        )

        return surrogate_spec
