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

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Fraction = Annotated[float, Field(gt=0, lt=1)]


class VehicleParameters(BaseModel):
    """Parameters of one vehicle (SI unless the field name says otherwise)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field("default mid-size passenger car", description="Label")
    mass: Positive = Field(1500.0, description="Total mass m [kg]")
    yaw_inertia: Positive = Field(2900.0, description="Yaw moment of inertia I_z [kg m^2]")
    roll_inertia: Positive = Field(550.0, description="Sprung-mass roll inertia I_xx [kg m^2]")
    lf: Positive = Field(1.15, description="CoG to front axle l_f [m]")
    lr: Positive = Field(1.55, description="CoG to rear axle l_r [m]")
    wheelbase: Positive | None = Field(
        None, description="Wheelbase L [m]; if given it must equal l_f + l_r within 1 mm"
    )
    cog_height: Positive = Field(0.55, description="CoG height above ground h [m]")
    track_front: Positive = Field(1.55, description="Front track t_f [m]")
    track_rear: Positive = Field(1.55, description="Rear track t_r [m]")
    steering_ratio: Positive = Field(15.5, description="Steering-wheel to road-wheel ratio i_s [-]")
    roll_stiffness_total_nm_per_deg: Positive = Field(
        2000.0, description="Total roll stiffness K_phi [N m/deg]"
    )
    roll_stiffness_front_share: Fraction = Field(
        0.57, description="Front share of the roll stiffness K_phi,f/K_phi [-]"
    )
    roll_damping_total: NonNegative = Field(
        4000.0, description="Total roll damping D_phi [N m s/rad]"
    )
    roll_centre_front: NonNegative = Field(0.08, description="Front roll-centre height [m]")
    roll_centre_rear: NonNegative = Field(0.12, description="Rear roll-centre height [m]")
    static_camber_front_deg: float = Field(-1.0, description="Static camber front [deg]")
    static_camber_rear_deg: float = Field(-1.5, description="Static camber rear [deg]")
    static_toe_front_deg: float = Field(0.0, description="Static toe-in front [deg] (+ = toe-in)")
    static_toe_rear_deg: float = Field(0.15, description="Static toe-in rear [deg] (+ = toe-in)")
    camber_per_roll_front: float = Field(
        0.8, description="Camber change per body roll, front (dγ/dφ) [-]"
    )
    camber_per_roll_rear: float = Field(
        0.6, description="Camber change per body roll, rear (dγ/dφ) [-]"
    )
    wheel_inertia: Positive = Field(1.2, description="Spin inertia of one wheel I_w [kg m^2]")
    drag_area: NonNegative = Field(0.68, description="Drag coefficient x frontal area c_w A [m^2]")
    air_density: Positive = Field(1.2, description="Air density rho [kg/m^3]")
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
