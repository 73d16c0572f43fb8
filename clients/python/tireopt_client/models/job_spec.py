from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Literal, TypeVar, cast

from attrs import define as _attrs_define

from ..models.job_spec_kind import JobSpecKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.design_variable import DesignVariable
    from ..models.job_spec_vehicle_type_0 import JobSpecVehicleType0
    from ..models.maneuver_ref import ManeuverRef
    from ..models.optimizer_spec import OptimizerSpec
    from ..models.study_spec import StudySpec
    from ..models.target import Target
    from ..models.targets_from_tire import TargetsFromTire


T = TypeVar("T", bound="JobSpec")


@_attrs_define
class JobSpec:
    """A job: base tire, vehicle, maneuvers, targets, design variables, optimizer, seed.

    ``kind`` ``optimize`` (default) searches CVs for the targets; ``sensitivity`` and
    ``correlation`` are studies (:class:`StudySpec`): no targets and no optimizer, one
    generation of sample designs through the same coordinator and executors, the analysis
    in the result's ``analysis``.

        Attributes:
            base_tire (Any): A tire: an uploaded one (``tire_id``) or the text of a ``.tir`` file (``tir``):
                exactly one of the two keys (an explicit null counts as given).
            design_variables (list[DesignVariable]):
            kind (JobSpecKind | Unset):  Default: JobSpecKind.OPTIMIZE.
            maneuvers (list[ManeuverRef] | Unset):
            name (None | str | Unset):
            optimizer (OptimizerSpec | Unset): ``strategy`` and its settings (:mod:`ga.factory`; GA names as in
                ``ga.settings``):
                ``auto`` (the default: a global phase handing over to multi-start least squares,
                :mod:`ga.auto`, ADR 0019), ``ga+lsq`` (the method's GA, then least squares), ``ga`` (the
                method's GA alone), ``cmaes``, ``de``, ``lsq``. ``surrogate`` switches on the
                meta-model-assisted loop (:class:`SurrogateSpec`) of a single strategy: with a
                population strategy the meta-model ranks each generation, with ``lsq`` it supplies the
                Jacobian rows of the criteria it is trusted with (the DoE then starts the run).
            seed (int | Unset):  Default: 0.
            study (None | StudySpec | Unset):
            targets (list[Target] | None | Unset):
            targets_from_tire (None | TargetsFromTire | Unset):
            vehicle (JobSpecVehicleType0 | Literal['default'] | Unset):  Default: 'default'.
    """

    base_tire: Any
    design_variables: list[DesignVariable]
    kind: JobSpecKind | Unset = JobSpecKind.OPTIMIZE
    maneuvers: list[ManeuverRef] | Unset = UNSET
    name: None | str | Unset = UNSET
    optimizer: OptimizerSpec | Unset = UNSET
    seed: int | Unset = 0
    study: None | StudySpec | Unset = UNSET
    targets: list[Target] | None | Unset = UNSET
    targets_from_tire: None | TargetsFromTire | Unset = UNSET
    vehicle: JobSpecVehicleType0 | Literal["default"] | Unset = "default"

    def to_dict(self) -> dict[str, Any]:
        from ..models.job_spec_vehicle_type_0 import JobSpecVehicleType0  # noqa: PLC0415
        from ..models.study_spec import StudySpec  # noqa: PLC0415
        from ..models.targets_from_tire import TargetsFromTire  # noqa: PLC0415

        base_tire: Any
        base_tire = self.base_tire

        design_variables = []
        for design_variables_item_data in self.design_variables:
            design_variables_item = design_variables_item_data.to_dict()
            design_variables.append(design_variables_item)

        kind: str | Unset = UNSET
        if not isinstance(self.kind, Unset):
            kind = self.kind.value

        maneuvers: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.maneuvers, Unset):
            maneuvers = []
            for maneuvers_item_data in self.maneuvers:
                maneuvers_item = maneuvers_item_data.to_dict()
                maneuvers.append(maneuvers_item)

        name: None | str | Unset
        if isinstance(self.name, Unset):
            name = UNSET
        else:
            name = self.name

        optimizer: dict[str, Any] | Unset = UNSET
        if not isinstance(self.optimizer, Unset):
            optimizer = self.optimizer.to_dict()

        seed = self.seed

        study: dict[str, Any] | None | Unset
        if isinstance(self.study, Unset):
            study = UNSET
        elif isinstance(self.study, StudySpec):
            study = self.study.to_dict()
        else:
            study = self.study

        targets: list[dict[str, Any]] | None | Unset
        if isinstance(self.targets, Unset):
            targets = UNSET
        elif isinstance(self.targets, list):
            targets = []
            for targets_type_0_item_data in self.targets:
                targets_type_0_item = targets_type_0_item_data.to_dict()
                targets.append(targets_type_0_item)

        else:
            targets = self.targets

        targets_from_tire: dict[str, Any] | None | Unset
        if isinstance(self.targets_from_tire, Unset):
            targets_from_tire = UNSET
        elif isinstance(self.targets_from_tire, TargetsFromTire):
            targets_from_tire = self.targets_from_tire.to_dict()
        else:
            targets_from_tire = self.targets_from_tire

        vehicle: dict[str, Any] | Literal["default"] | Unset
        if isinstance(self.vehicle, Unset):
            vehicle = UNSET
        elif isinstance(self.vehicle, JobSpecVehicleType0):
            vehicle = self.vehicle.to_dict()
        else:
            vehicle = self.vehicle

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "base_tire": base_tire,
                "design_variables": design_variables,
            }
        )
        if kind is not UNSET:
            field_dict["kind"] = kind
        if maneuvers is not UNSET:
            field_dict["maneuvers"] = maneuvers
        if name is not UNSET:
            field_dict["name"] = name
        if optimizer is not UNSET:
            field_dict["optimizer"] = optimizer
        if seed is not UNSET:
            field_dict["seed"] = seed
        if study is not UNSET:
            field_dict["study"] = study
        if targets is not UNSET:
            field_dict["targets"] = targets
        if targets_from_tire is not UNSET:
            field_dict["targets_from_tire"] = targets_from_tire
        if vehicle is not UNSET:
            field_dict["vehicle"] = vehicle

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.design_variable import DesignVariable  # noqa: PLC0415
        from ..models.job_spec_vehicle_type_0 import JobSpecVehicleType0  # noqa: PLC0415
        from ..models.maneuver_ref import ManeuverRef  # noqa: PLC0415
        from ..models.optimizer_spec import OptimizerSpec  # noqa: PLC0415
        from ..models.study_spec import StudySpec  # noqa: PLC0415
        from ..models.target import Target  # noqa: PLC0415
        from ..models.targets_from_tire import TargetsFromTire  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_base_tire(data: object) -> Any:
            return cast(Any, data)

        base_tire = _parse_base_tire(d.pop("base_tire"))

        design_variables = []
        _design_variables = d.pop("design_variables")
        for design_variables_item_data in _design_variables:
            design_variables_item = DesignVariable.from_dict(design_variables_item_data)

            design_variables.append(design_variables_item)

        _kind = d.pop("kind", UNSET)
        kind: JobSpecKind | Unset
        if isinstance(_kind, Unset):
            kind = UNSET
        else:
            kind = JobSpecKind(_kind)

        _maneuvers = d.pop("maneuvers", UNSET)
        maneuvers: list[ManeuverRef] | Unset = UNSET
        if _maneuvers is not UNSET:
            maneuvers = []
            for maneuvers_item_data in _maneuvers:
                maneuvers_item = ManeuverRef.from_dict(maneuvers_item_data)

                maneuvers.append(maneuvers_item)

        def _parse_name(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        name = _parse_name(d.pop("name", UNSET))

        _optimizer = d.pop("optimizer", UNSET)
        optimizer: OptimizerSpec | Unset
        if isinstance(_optimizer, Unset):
            optimizer = UNSET
        else:
            optimizer = OptimizerSpec.from_dict(_optimizer)

        seed = d.pop("seed", UNSET)

        def _parse_study(data: object) -> None | StudySpec | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                study_type_0 = StudySpec.from_dict(data)

                return study_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | StudySpec | Unset, data)

        study = _parse_study(d.pop("study", UNSET))

        def _parse_targets(data: object) -> list[Target] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                targets_type_0 = []
                _targets_type_0 = data
                for targets_type_0_item_data in _targets_type_0:
                    targets_type_0_item = Target.from_dict(targets_type_0_item_data)

                    targets_type_0.append(targets_type_0_item)

                return targets_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[Target] | None | Unset, data)

        targets = _parse_targets(d.pop("targets", UNSET))

        def _parse_targets_from_tire(data: object) -> None | TargetsFromTire | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                targets_from_tire_type_0 = TargetsFromTire.from_dict(data)

                return targets_from_tire_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | TargetsFromTire | Unset, data)

        targets_from_tire = _parse_targets_from_tire(d.pop("targets_from_tire", UNSET))

        def _parse_vehicle(data: object) -> JobSpecVehicleType0 | Literal["default"] | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                vehicle_type_0 = JobSpecVehicleType0.from_dict(data)

                return vehicle_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            vehicle_type_1 = cast(Literal["default"], data)
            if vehicle_type_1 != "default":
                raise ValueError(f"vehicle_type_1 must match const 'default', got '{vehicle_type_1}'")
            return vehicle_type_1

        vehicle = _parse_vehicle(d.pop("vehicle", UNSET))

        job_spec = cls(
            base_tire=base_tire,
            design_variables=design_variables,
            kind=kind,
            maneuvers=maneuvers,
            name=name,
            optimizer=optimizer,
            seed=seed,
            study=study,
            targets=targets,
            targets_from_tire=targets_from_tire,
            vehicle=vehicle,
        )

        return job_spec
