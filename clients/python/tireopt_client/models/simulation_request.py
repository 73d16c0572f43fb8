from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.maneuver_ref import ManeuverRef
    from ..models.simulation_request_vehicle_type_0 import SimulationRequestVehicleType0


T = TypeVar("T", bound="SimulationRequest")


@_attrs_define
class SimulationRequest:
    """
    Attributes:
        maneuvers (list[ManeuverRef]):
        tires (list[Any]):
        omc (list[str] | None | Unset):
        vehicle (SimulationRequestVehicleType0 | str | Unset):  Default: 'default'.
    """

    maneuvers: list[ManeuverRef]
    tires: list[Any]
    omc: list[str] | None | Unset = UNSET
    vehicle: SimulationRequestVehicleType0 | str | Unset = "default"

    def to_dict(self) -> dict[str, Any]:
        from ..models.simulation_request_vehicle_type_0 import SimulationRequestVehicleType0  # noqa: PLC0415

        maneuvers = []
        for maneuvers_item_data in self.maneuvers:
            maneuvers_item = maneuvers_item_data.to_dict()
            maneuvers.append(maneuvers_item)

        tires = []
        for tires_item_data in self.tires:
            tires_item: Any
            tires_item = tires_item_data
            tires.append(tires_item)

        omc: list[str] | None | Unset
        if isinstance(self.omc, Unset):
            omc = UNSET
        elif isinstance(self.omc, list):
            omc = self.omc

        else:
            omc = self.omc

        vehicle: dict[str, Any] | str | Unset
        if isinstance(self.vehicle, Unset):
            vehicle = UNSET
        elif isinstance(self.vehicle, SimulationRequestVehicleType0):
            vehicle = self.vehicle.to_dict()
        else:
            vehicle = self.vehicle

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "maneuvers": maneuvers,
                "tires": tires,
            }
        )
        if omc is not UNSET:
            field_dict["omc"] = omc
        if vehicle is not UNSET:
            field_dict["vehicle"] = vehicle

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.maneuver_ref import ManeuverRef  # noqa: PLC0415
        from ..models.simulation_request_vehicle_type_0 import SimulationRequestVehicleType0  # noqa: PLC0415

        d = dict(src_dict)
        maneuvers = []
        _maneuvers = d.pop("maneuvers")
        for maneuvers_item_data in _maneuvers:
            maneuvers_item = ManeuverRef.from_dict(maneuvers_item_data)

            maneuvers.append(maneuvers_item)

        tires = []
        _tires = d.pop("tires")
        for tires_item_data in _tires:

            def _parse_tires_item(data: object) -> Any:
                return cast(Any, data)

            tires_item = _parse_tires_item(tires_item_data)

            tires.append(tires_item)

        def _parse_omc(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                omc_type_0 = cast(list[str], data)

                return omc_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        omc = _parse_omc(d.pop("omc", UNSET))

        def _parse_vehicle(data: object) -> SimulationRequestVehicleType0 | str | Unset:
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                vehicle_type_0 = SimulationRequestVehicleType0.from_dict(data)

                return vehicle_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(SimulationRequestVehicleType0 | str | Unset, data)

        vehicle = _parse_vehicle(d.pop("vehicle", UNSET))

        simulation_request = cls(
            maneuvers=maneuvers,
            tires=tires,
            omc=omc,
            vehicle=vehicle,
        )

        return simulation_request
