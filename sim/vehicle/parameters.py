"""Vehicle parameters of the double-track handling model, validated (pydantic).

Axes ISO 8855: x forward, y left, z up, yaw positive counter-clockwise. SI units
inside (m, kg, N, s, rad); roll stiffness and steering angles may be *given* in
the units named by the field (``..._deg``) and are converted by properties.

The default is a mid-size passenger car (see
``../shared/design/vehicle-and-maneuvers-notes.md`` §3): m = 1500 kg,
I_z = 2900 kg m² (yaw dynamic index 1.09 · m · l_f · l_r), l_f/l_r = 1.15/1.55 m,
h = 0.55 m, track 1.55 m, steering ratio 15.5, total roll stiffness 2000 N m/deg
with 57 % at the front, roll-centre heights 0.08/0.12 m.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

#: Standard gravity [m/s^2].
G = 9.80665

Fraction = Annotated[float, Field(gt=0, lt=1)]


def _between(lo: float, hi: float, *, lo_open: bool = True):
    """A float in ``(lo, hi]`` (``[lo, hi]`` if not ``lo_open``): a generous physical range
    of the road vehicles the double-track model is meant for, from a small city car to a
    light truck (not fitted to any car: it keeps absurd values such as 1e308 kg out)."""
    return Annotated[float, Field(gt=lo, le=hi) if lo_open else Field(ge=lo, le=hi)]


class VehicleParameters(BaseModel):
    """Parameters of one vehicle (SI unless the field name says otherwise)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    name: str = Field("default mid-size passenger car", max_length=200, description="Label")
    mass: _between(100.0, 10_000.0) = Field(1500.0, description="Total mass m [kg]")
    yaw_inertia: _between(10.0, 50_000.0) = Field(
        2900.0, description="Yaw moment of inertia I_z [kg m^2]"
    )
    roll_inertia: _between(1.0, 20_000.0) = Field(
        550.0, description="Sprung-mass roll inertia I_xx [kg m^2]"
    )
    lf: _between(0.1, 5.0) = Field(1.15, description="CoG to front axle l_f [m]")
    lr: _between(0.1, 5.0) = Field(1.55, description="CoG to rear axle l_r [m]")
    wheelbase: _between(0.2, 10.0) | None = Field(
        None, description="Wheelbase L [m]; if given it must equal l_f + l_r within 1 mm"
    )
    cog_height: _between(0.05, 3.0) = Field(0.55, description="CoG height above ground h [m]")
    track_front: _between(0.3, 3.0) = Field(1.55, description="Front track t_f [m]")
    track_rear: _between(0.3, 3.0) = Field(1.55, description="Rear track t_r [m]")
    steering_ratio: _between(0.5, 50.0) = Field(
        15.5,
        description="Steering-wheel to road-wheel ratio i_s [-] (1: the road-wheel angle "
        "is the input, as in CommonRoad's models)",
    )
    roll_stiffness_total_nm_per_deg: _between(10.0, 200_000.0) = Field(
        2000.0, description="Total roll stiffness K_phi [N m/deg]"
    )
    roll_stiffness_front_share: Fraction = Field(
        0.57, description="Front share of the roll stiffness K_phi,f/K_phi [-]"
    )
    roll_damping_total: _between(0.0, 1e6, lo_open=False) = Field(
        4000.0, description="Total roll damping D_phi [N m s/rad]"
    )
    roll_centre_front: _between(0.0, 3.0, lo_open=False) = Field(
        0.08, description="Front roll-centre height [m]"
    )
    roll_centre_rear: _between(0.0, 3.0, lo_open=False) = Field(
        0.12, description="Rear roll-centre height [m]"
    )
    static_camber_front_deg: _between(-10.0, 10.0, lo_open=False) = Field(
        -1.0, description="Static camber front [deg]"
    )
    static_camber_rear_deg: _between(-10.0, 10.0, lo_open=False) = Field(
        -1.5, description="Static camber rear [deg]"
    )
    static_toe_front_deg: _between(-5.0, 5.0, lo_open=False) = Field(
        0.0, description="Static toe-in front [deg] (+ = toe-in)"
    )
    static_toe_rear_deg: _between(-5.0, 5.0, lo_open=False) = Field(
        0.15, description="Static toe-in rear [deg] (+ = toe-in)"
    )
    camber_per_roll_front: _between(-3.0, 3.0, lo_open=False) = Field(
        0.8, description="Camber change per body roll, front (dγ/dφ) [-]"
    )
    camber_per_roll_rear: _between(-3.0, 3.0, lo_open=False) = Field(
        0.6, description="Camber change per body roll, rear (dγ/dφ) [-]"
    )
    wheel_inertia: _between(0.05, 50.0) = Field(
        1.2, description="Spin inertia of one wheel I_w [kg m^2]"
    )
    drag_area: _between(0.0, 20.0, lo_open=False) = Field(
        0.68, description="Drag coefficient x frontal area c_w A [m^2]"
    )
    air_density: _between(0.5, 2.0) = Field(1.2, description="Air density rho [kg/m^3]")
    drive_share_front: Annotated[float, Field(ge=0, le=1)] = Field(
        0.0, description="Front share of the drive torque (0 = RWD, 1 = FWD) [-]"
    )
    brake_share_front: Annotated[float, Field(ge=0, le=1)] = Field(
        0.65, description="Front share of the brake torque [-]"
    )

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if self.wheelbase is not None and abs(self.wheelbase - (self.lf + self.lr)) > 1e-3:
            raise ValueError(
                f"wheelbase: {self.wheelbase} m is inconsistent with lf + lr = "
                f"{self.lf + self.lr:.4f} m"
            )
        for field, rc in (
            ("roll_centre_front", self.roll_centre_front),
            ("roll_centre_rear", self.roll_centre_rear),
        ):
            if rc >= self.cog_height:
                raise ValueError(
                    f"{field}: roll centre {rc} m must lie below the CoG height {self.cog_height} m"
                )
        return self

    # ------------------------------------------------------------------ derived (SI)
    @property
    def length(self) -> float:
        """Wheelbase L = l_f + l_r [m]."""
        return self.lf + self.lr

    @property
    def roll_stiffness_front(self) -> float:
        """Front roll stiffness K_phi,f [N m/rad]."""
        return (
            self.roll_stiffness_total_nm_per_deg * 180 / math.pi * self.roll_stiffness_front_share
        )

    @property
    def roll_stiffness_rear(self) -> float:
        """Rear roll stiffness K_phi,r [N m/rad]."""
        k = self.roll_stiffness_total_nm_per_deg * 180 / math.pi
        return k * (1 - self.roll_stiffness_front_share)

    @property
    def static_axle_loads(self) -> tuple[float, float]:
        """Static front and rear axle loads [N]: m g l_r / L, m g l_f / L."""
        w = self.mass * G
        return w * self.lr / self.length, w * self.lf / self.length

    # ------------------------------------------------------------------ I/O
    @classmethod
    def from_json(cls, path: str | Path) -> VehicleParameters:
        """Load from a JSON object of field values (unknown fields are an error).

        Raises
        ------
        ValueError
            One line naming the file and the first invalid field.
        """
        p = Path(path)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{p}:{exc.lineno}: invalid JSON ({exc.msg})") from None
        return cls.validated(data, source=str(p))

    @classmethod
    def validated(cls, data: object, source: str = "vehicle") -> VehicleParameters:
        """Validate a mapping; errors become one ``ValueError`` line naming the field."""
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            err = exc.errors()[0]
            msg = err["msg"].removeprefix("Value error, ")
            if err["loc"]:  # field validators; model validators name the field in msg
                msg = f"{'.'.join(str(x) for x in err['loc'])}: {msg}"
            raise ValueError(f"{source}: field {msg}") from None


DEFAULT_VEHICLE = VehicleParameters()


def vehicle_parameters(data: dict | str | None) -> VehicleParameters:
    """The vehicle of a job spec's ``vehicle`` field: the default car (``None`` or
    ``"default"``) or validated inline parameters; ``ValueError`` naming the field
    (``vehicle.<field>: …``)."""
    if data is None or data == "default":
        return DEFAULT_VEHICLE
    try:
        return VehicleParameters.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"]) or "vehicle"
        raise ValueError(f"vehicle.{loc}: {err['msg']}") from None
