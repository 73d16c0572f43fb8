"""Catalogue of the open-loop test maneuvers with their ISO-like default settings.

Every maneuver is a pydantic settings model (fields carry their unit in the
name: ``_kmh``, ``_deg``, ``_s``, ``_hz``; accelerations in m/s²) that builds a
:class:`Program` — the inputs of :func:`sim.vehicle.double_track.simulate` on
the time grid ``t = k dt``. Conventions: ISO 8855, a positive steering-wheel
angle δ_H turns left. Definitions and defaults are documented in
``docs/maneuvers.md``.

Maneuvers whose steering amplitude is set for a target lateral acceleration
(ISO 7401: "a_y,ss ≈ 4 m/s²") declare it by :meth:`ManeuverSettings.calibration`;
the runner (:mod:`sim.maneuvers.runner`) then takes each individual's own
steady-state δ_H(a_y) from a ramp steer at the same speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

KMH = 1.0 / 3.6
DEG = math.pi / 180.0

#: Longest simulated time of one maneuver run [s] (the default ramp steer lasts 91 s; ISO
#: 4138's slowest continuous steer, 180° at 0.5 °/s, 361 s).
MAX_DURATION_S = 900.0
#: Most integration steps of one maneuver run (duration / dt): what memory and time scale with.
MAX_STEPS = 100_000
#: Default time after the last steering change that a step schedule still integrates at the
#: fine step ``dt_s`` [s] (ADR 0022; docs/vehicle-convergence.md).
SETTLE_S = 1.5
#: Largest steering-wheel amplitude a setting may give [deg] (three turns).
MAX_DELTA_H_DEG = 1080.0


@dataclass(frozen=True)
class Program:
    """Inputs of one maneuver at the steps' starts, middles and ends (SI): ``t = j dt/2``,
    ``j = 0 .. 2n``, or those of a step schedule ``steps`` (:meth:`input_times`).

    The integrator (:mod:`sim.vehicle.dt_kernel`) evaluates the inputs at the step
    and at its middle, so they are sampled there rather than interpolated.
    """

    dt: float  #: output step [s]; the integration step where ``steps`` is None
    delta_h: np.ndarray  #: (1 or B, 2n+1) [rad]
    v0: float  #: initial speed [m/s]
    v_ref: np.ndarray  #: (2n+1,) speed target [m/s], NaN = speed control off
    brake_decel: np.ndarray  #: (2n+1,) demanded deceleration [m/s²]
    stop_speed: float = 0.0
    end_ay_above: float = 0.0
    end_ay_drop: float = 0.0
    meta: dict[str, object] = field(default_factory=dict)
    #: (n,) step sizes [s], whole multiples of ``dt`` (:meth:`ManeuverSettings.schedule`);
    #: the inputs are then sampled at the steps' starts, middles and ends. None: uniform ``dt``.
    steps: np.ndarray | None = None

    def input_times(self) -> np.ndarray:
        """Times [s] of the input samples (2n+1): the steps' starts, middles and ends."""
        if self.steps is None:
            return np.arange(self.v_ref.size) * (0.5 * self.dt)
        return _stage_times(np.concatenate([[0.0], np.cumsum(self.steps)]))


def _stage_times(ends: np.ndarray) -> np.ndarray:
    """Step starts, middles and ends [s] from the ``n + 1`` step ends (starting at 0)."""
    t = np.empty(2 * ends.size - 1)
    t[0::2] = ends
    t[1::2] = 0.5 * (ends[:-1] + ends[1:])
    return t


class ManeuverSettings(BaseModel):
    """Common base: a frozen, strictly validated settings model (finite numbers only; one run
    at most :data:`MAX_DURATION_S` simulated seconds and :data:`MAX_STEPS` steps)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    name: ClassVar[str]
    title: ClassVar[str]
    standard: ClassVar[str]
    dt_s: float = Field(0.01, ge=5e-4, le=0.05, description="Integration step [s]")

    def calibration(self) -> tuple[float, float] | None:
        """``(speed [m/s], a_y target [m/s²])`` if the amplitude is per-individual."""
        return None

    def duration_s(self) -> float:
        """Simulated time of one run [s] (the longest: a run may end earlier)."""
        raise NotImplementedError

    def steps(self, dt_scale: float = 1.0) -> int:
        """Integration steps of one run: ``duration / dt``."""
        return round(self.duration_s() / (self.dt_s * dt_scale))

    @model_validator(mode="after")
    def _bounded_run(self) -> ManeuverSettings:
        duration = self.duration_s()
        if not duration <= MAX_DURATION_S:
            raise ValueError(
                f"the run would last {duration:.4g} s of simulated time (at most "
                f"{MAX_DURATION_S:g} s): {self._duration_fields()}"
            )
        if self.steps() > MAX_STEPS:
            raise ValueError(
                f"dt_s: {duration:.4g} s at a step of {self.dt_s:g} s is {self.steps()} steps "
                f"(at most {MAX_STEPS}); take a larger dt_s or a shorter run"
            )
        return self

    def _duration_fields(self) -> str:
        return "shorten it"

    def coarse_multiple(self) -> int:
        """The longest step the schedule takes, in whole steps ``dt_s`` (1 here: uniform
        steps; :class:`ScheduledManeuver` has longer ones)."""
        return 1

    def step_limit(self, t: np.ndarray) -> np.ndarray:
        """Longest step allowed at times ``t`` [s], in whole steps ``dt_s``."""
        return np.full(t.shape, self.coarse_multiple(), dtype=np.int64)

    def schedule(self, dt_scale: float = 1.0) -> np.ndarray:
        """Steps of one run in whole output steps ``dt = dt_s · dt_scale`` (ints summing to
        ``duration / dt``): each step is the longest whose start and end are both allowed by
        :meth:`step_limit` (all ones for a maneuver without a schedule). See ADR 0022."""
        return _schedule(self, self.dt_s * dt_scale)

    def si_settings(self) -> dict[str, float]:
        """Settings the OMC extraction reads, SI units."""
        return {}

    def program(self, amplitude: np.ndarray | None = None, dt_scale: float = 1.0) -> Program:
        """The inputs; ``amplitude`` (B,) [rad] from the calibration, if any.

        The step is the maneuver's ``dt_s`` times ``dt_scale`` (convergence studies).
        """
        dt = self.dt_s * dt_scale
        return self._program(dt, amplitude)

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        raise NotImplementedError

    # helpers
    @staticmethod
    def _grid(duration: float, dt: float) -> np.ndarray:
        """Half-step grid ``j dt/2`` covering ``duration`` with a whole number of steps."""
        return np.arange(2 * round(duration / dt) + 1) * (0.5 * dt)

    def _scheduled_grid(self, dt: float) -> tuple[np.ndarray, np.ndarray | None]:
        """The schedule's step starts, middles and ends [s] and its step sizes [s] (``None``
        if every step is ``dt``: then the grid is :meth:`_grid`'s)."""
        units = self.schedule(dt / self.dt_s)
        if np.all(units == 1):
            return self._grid(self.duration_s(), dt), None
        return _stage_times(np.concatenate([[0], np.cumsum(units)]) * dt), units * dt

    def _amplitude(self, fixed_deg: float | None, amplitude: np.ndarray | None) -> np.ndarray:
        if fixed_deg is not None:
            return np.array([fixed_deg * DEG])
        if amplitude is None:
            raise ValueError(f"{self.name}: needs a calibrated amplitude or delta_h_deg")
        return np.asarray(amplitude, dtype=float)


class ScheduledManeuver(ManeuverSettings):
    """A maneuver with a step schedule: ``dt_s`` while the steering changes and for
    ``settle_s`` after, ``coarse_dt_s`` elsewhere (:meth:`ManeuverSettings.schedule`)."""

    coarse_dt_s: float | None = Field(
        0.03, ge=5e-4, le=0.05,
        description="Integration step outside the transient window [s] (a whole multiple of "
        "dt_s is taken; null: dt_s throughout; docs/vehicle-convergence.md)",
    )  # fmt: skip
    settle_s: float = Field(
        SETTLE_S, ge=0, le=30,
        description="Time after the last steering change still integrated at dt_s [s]",
    )  # fmt: skip

    def coarse_multiple(self) -> int:
        if self.coarse_dt_s is None:
            return 1
        return max(1, math.floor(self.coarse_dt_s / self.dt_s + 1e-9))

    def fine_windows(self) -> list[tuple[float, float]]:
        """Time intervals [s] integrated at ``dt_s``: where the steering changes and the
        response settles."""
        raise NotImplementedError

    def step_limit(self, t: np.ndarray) -> np.ndarray:
        """1 inside a :meth:`fine_windows` interval, :meth:`coarse_multiple` outside."""
        limit = super().step_limit(t)
        for lo, hi in self.fine_windows():
            limit[(t >= lo) & (t <= hi)] = 1
        return limit


class RampSteer(ManeuverSettings):
    """ISO 4138 constant-speed method, continuous slowly increasing steer to the limit."""

    name: ClassVar[str] = "ramp_steer"
    title: ClassVar[str] = "Ramp steer (steady-state circular driving)"
    standard: ClassVar[str] = "ISO 4138:2021 constant speed, continuous steer increase"
    dt_s: float = Field(
        0.03, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(80.0, gt=5, le=250, description="Constant speed [km/h]")
    rate_deg_s: float = Field(2.0, gt=0, le=50, description="Steering-wheel angle rate [deg/s]")
    delta_h_max_deg: float = Field(180.0, gt=0, le=720, description="Final SWA [deg]")
    t_start_s: float = Field(1.0, ge=0, le=10, description="Straight running before the ramp [s]")
    ay_fit_lo: float = Field(1.0, ge=0, le=15, description="Lower end of the fit band [m/s²]")
    ay_fit_hi: float = Field(4.0, gt=0, le=15, description="Upper end of the fit band [m/s²]")
    end_drop: float = Field(
        0.02, ge=0, lt=1, description="End once a_y fell by this fraction below its maximum [-]"
    )

    def si_settings(self) -> dict[str, float]:
        return {"rate": self.rate_deg_s * DEG, "ay_fit_lo": self.ay_fit_lo,
                "ay_fit_hi": self.ay_fit_hi}  # fmt: skip

    def duration_s(self) -> float:
        return self.t_start_s + self.delta_h_max_deg / self.rate_deg_s

    def _duration_fields(self) -> str:
        return "t_start_s + delta_h_max_deg / rate_deg_s; raise rate_deg_s or lower delta_h_max_deg"

    @model_validator(mode="after")
    def _fit_band(self) -> RampSteer:
        if not self.ay_fit_lo < self.ay_fit_hi:
            raise ValueError(f"ay_fit_lo: {self.ay_fit_lo:g} must be below ay_fit_hi "
                             f"({self.ay_fit_hi:g}) m/s²")  # fmt: skip
        return self

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        t = self._grid(self.duration_s(), dt)
        dh = self.rate_deg_s * DEG * np.clip(t - self.t_start_s, 0.0, None)
        v = self.speed_kmh * KMH
        return Program(dt, dh[None, :], v, np.full(t.size, v), np.zeros(t.size),
                       end_ay_drop=self.end_drop,
                       meta={"t_event": self.t_start_s, "speed": v})  # fmt: skip


class StepSteer(ScheduledManeuver):
    """ISO 7401 step steer: SWA step for a steady a_y of ≈ 4 m/s²."""

    name: ClassVar[str] = "step_steer"
    title: ClassVar[str] = "Step steer"
    standard: ClassVar[str] = "ISO 7401:2011 §10"
    dt_s: float = Field(
        0.005, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(80.0, gt=5, le=250, description="Constant speed [km/h]")
    ay_target: float = Field(4.0, gt=0, le=12, description="Steady-state a_y of the step [m/s²]")
    delta_h_deg: float | None = Field(
        None,
        ge=-MAX_DELTA_H_DEG,
        le=MAX_DELTA_H_DEG,
        description="Fixed SWA step [deg] instead of the a_y target",
    )
    rise_time_s: float = Field(
        0.1, gt=0, le=1, description="0–100 % SWA rise time [s] (ISO 7401: 200–500 deg/s)"
    )
    t_start_s: float = Field(1.0, ge=0.2, le=10, description="Straight running before [s]")
    hold_s: float = Field(4.0, ge=2, le=30, description="Time held after the step [s]")
    steady_window_s: float = Field(
        1.0, gt=0, le=30, description="Window for the steady state, at most hold_s [s]"
    )

    def calibration(self) -> tuple[float, float] | None:
        return None if self.delta_h_deg is not None else (self.speed_kmh * KMH, self.ay_target)

    def si_settings(self) -> dict[str, float]:
        return {"steady_window": self.steady_window_s}

    def duration_s(self) -> float:
        return self.t_start_s + self.rise_time_s + self.hold_s

    def fine_windows(self) -> list[tuple[float, float]]:
        return [(self.t_start_s, self.t_start_s + self.rise_time_s + self.settle_s)]

    @model_validator(mode="after")
    def _window(self) -> StepSteer:
        if self.steady_window_s > self.hold_s:
            raise ValueError(f"steady_window_s: {self.steady_window_s:g} s must not exceed "
                             f"hold_s ({self.hold_s:g} s)")  # fmt: skip
        return self

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        a = self._amplitude(self.delta_h_deg, amplitude)
        t, steps = self._scheduled_grid(dt)
        shape = np.clip((t - self.t_start_s) / self.rise_time_s, 0.0, 1.0)
        v = self.speed_kmh * KMH
        return Program(dt, a[:, None] * shape[None, :], v, np.full(t.size, v), np.zeros(t.size),
                       meta={"t_event": self.t_start_s + 0.5 * self.rise_time_s, "speed": v,
                             "delta_h_amplitude": a}, steps=steps)  # fmt: skip


class SingleSine(ScheduledManeuver):
    """ISO 7401 sinusoidal input, one period, at high lateral acceleration."""

    name: ClassVar[str] = "single_sine"
    title: ClassVar[str] = "Single sine steer"
    standard: ClassVar[str] = "ISO 7401:2011 §11 (one period)"
    dt_s: float = Field(
        0.01, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(80.0, gt=5, le=250, description="Constant speed [km/h]")
    frequency_hz: float = Field(0.5, gt=0.05, le=3, description="Sine frequency [Hz]")
    ay_target: float = Field(
        6.0, gt=0, le=12, description="Steady-state a_y of the amplitude [m/s²]"
    )
    delta_h_deg: float | None = Field(
        None, ge=-MAX_DELTA_H_DEG, le=MAX_DELTA_H_DEG, description="Fixed SWA amplitude [deg]"
    )
    t_start_s: float = Field(1.0, ge=0.2, le=10, description="Straight running before [s]")
    after_s: float = Field(3.0, ge=2, le=30, description="Free running after the period [s]")

    def calibration(self) -> tuple[float, float] | None:
        return None if self.delta_h_deg is not None else (self.speed_kmh * KMH, self.ay_target)

    def duration_s(self) -> float:
        return self.t_start_s + 1.0 / self.frequency_hz + self.after_s

    def fine_windows(self) -> list[tuple[float, float]]:
        return [(self.t_start_s, self.t_start_s + 1.0 / self.frequency_hz + self.settle_s)]

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        a = self._amplitude(self.delta_h_deg, amplitude)
        period = 1.0 / self.frequency_hz
        t, steps = self._scheduled_grid(dt)
        tau = t - self.t_start_s
        shape = np.where((tau >= 0) & (tau <= period), np.sin(2 * np.pi * tau / period), 0.0)
        v = self.speed_kmh * KMH
        return Program(dt, a[:, None] * shape[None, :], v, np.full(t.size, v), np.zeros(t.size),
                       meta={"t_event": self.t_start_s, "speed": v, "frequency": self.frequency_hz,
                             "delta_h_amplitude": a}, steps=steps)  # fmt: skip


class FrequencyResponse(ScheduledManeuver):
    """ISO 7401 continuous sinusoidal input as a logarithmic sweep, 0.1–2 Hz.

    Step schedule: ``coarse_dt_s`` in the straight running before the sweep and while its
    frequency is at most ``coarse_below_hz``, ``dt_s`` from there to the end (the faster part
    of the sweep, where the 1 Hz criteria and the yaw resonance are read, and the decay after
    it). ADR 0022 gives the measurements behind the defaults.
    """

    name: ClassVar[str] = "frequency_response"
    title: ClassVar[str] = "Frequency response (sine sweep)"
    standard: ClassVar[str] = "ISO 7401:2011 §14 (swept continuous sine)"
    dt_s: float = Field(
        0.00625, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(80.0, gt=5, le=250, description="Constant speed [km/h]")
    f_start_hz: float = Field(0.1, gt=0.01, le=1, description="Sweep start frequency [Hz]")
    f_end_hz: float = Field(2.0, gt=0.2, le=5, description="Sweep end frequency [Hz]")
    sweep_s: float = Field(30.0, ge=5, le=300, description="Sweep duration [s]")
    ay_target: float = Field(
        3.0, gt=0, le=8, description="Steady-state a_y of the amplitude (linear range) [m/s²]"
    )
    delta_h_deg: float | None = Field(
        None, ge=-MAX_DELTA_H_DEG, le=MAX_DELTA_H_DEG, description="Fixed SWA amplitude [deg]"
    )
    t_start_s: float = Field(1.0, ge=0.2, le=10, description="Straight running before [s]")
    coarse_dt_s: float | None = Field(
        0.0125, ge=5e-4, le=0.05,
        description="Integration step before the sweep and while its frequency is at most "
        "coarse_below_hz [s] (a whole multiple of dt_s is taken; null: dt_s throughout; "
        "docs/vehicle-convergence.md)",
    )  # fmt: skip
    coarse_below_hz: float = Field(
        0.4, gt=0, le=5, description="Sweep frequency up to which coarse_dt_s is taken [Hz]"
    )

    def calibration(self) -> tuple[float, float] | None:
        return None if self.delta_h_deg is not None else (self.speed_kmh * KMH, self.ay_target)

    def duration_s(self) -> float:
        return self.t_start_s + self.sweep_s + 1.0

    def sweep_time(self, f_hz: float) -> float:
        """Time after the sweep's start [s] at which its frequency is ``f_hz`` (clipped to the
        sweep): ``τ = T ln(f / f_0) / ln(f_1 / f_0)`` for the logarithmic sweep."""
        k = math.log(self.f_end_hz / self.f_start_hz)
        tau = self.sweep_s * math.log(f_hz / self.f_start_hz) / k
        return min(max(tau, 0.0), self.sweep_s)

    def fine_windows(self) -> list[tuple[float, float]]:
        return [(self.t_start_s + self.sweep_time(self.coarse_below_hz),
                 self.t_start_s + self.sweep_s + self.settle_s)]  # fmt: skip

    @model_validator(mode="after")
    def _sweep(self) -> FrequencyResponse:
        if self.f_end_hz <= self.f_start_hz:
            raise ValueError(f"f_end_hz: {self.f_end_hz:g} Hz must exceed f_start_hz "
                             f"({self.f_start_hz:g} Hz)")  # fmt: skip
        return self

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        a = self._amplitude(self.delta_h_deg, amplitude)
        t, steps = self._scheduled_grid(dt)
        tau = np.clip(t - self.t_start_s, 0.0, self.sweep_s)
        k = math.log(self.f_end_hz / self.f_start_hz)
        phase = 2 * np.pi * self.f_start_hz * self.sweep_s / k * np.expm1(k * tau / self.sweep_s)
        shape = np.where(t - self.t_start_s <= self.sweep_s, np.sin(phase), 0.0)
        v = self.speed_kmh * KMH
        return Program(dt, a[:, None] * shape[None, :], v, np.full(t.size, v), np.zeros(t.size),
                       meta={"t_event": self.t_start_s, "speed": v, "f_start": self.f_start_hz,
                             "f_end": self.f_end_hz, "sweep_duration": self.sweep_s,
                             "delta_h_amplitude": a}, steps=steps)  # fmt: skip


class StraightBraking(ManeuverSettings):
    """Straight-line braking from 100 km/h with slip control (ISO 21994-like)."""

    name: ClassVar[str] = "straight_braking"
    title: ClassVar[str] = "Straight-line braking"
    standard: ClassVar[str] = "ISO 21994:2022-like (slip-controlled full braking)"
    dt_s: float = Field(
        0.01, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(100.0, gt=20, le=250, description="Initial speed [km/h]")
    decel_demand: float = Field(
        15.0, gt=0, le=30, description="Demanded deceleration (above μ g: slip control) [m/s²]"
    )
    ramp_s: float = Field(0.15, gt=0, le=1, description="Brake demand rise time [s]")
    t_start_s: float = Field(0.5, ge=0.1, le=5, description="Straight running before [s]")
    stop_speed: float = Field(1.0, gt=0, le=5, description="End of the run [m/s]")

    def si_settings(self) -> dict[str, float]:
        return {"stop_speed": self.stop_speed}

    def duration_s(self) -> float:
        return self.t_start_s + 2.0 * self.speed_kmh * KMH / 7.0  # ample for μ >= 0.35

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        v = self.speed_kmh * KMH
        t = self._grid(self.duration_s(), dt)
        brake = self.decel_demand * np.clip((t - self.t_start_s) / self.ramp_s, 0.0, 1.0)
        v_ref = np.where(t < self.t_start_s, v, np.nan)
        return Program(dt, np.zeros((1, t.size)), v, v_ref, brake, stop_speed=self.stop_speed,
                       meta={"t_event": self.t_start_s, "speed": v})  # fmt: skip


class BrakingInTurn(ManeuverSettings):
    """ISO 7975 braking in a turn: steady circle at a_y ≈ 5 m/s², then brake, SWA held."""

    name: ClassVar[str] = "braking_in_turn"
    title: ClassVar[str] = "Braking in a turn"
    standard: ClassVar[str] = "ISO 7975:2019 (open loop, one deceleration)"
    dt_s: float = Field(
        0.004, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(80.0, gt=20, le=200, description="Initial speed [km/h]")
    ay_initial: float = Field(5.0, gt=0, le=10, description="Initial lateral acceleration [m/s²]")
    delta_h_deg: float | None = Field(
        None,
        ge=-MAX_DELTA_H_DEG,
        le=MAX_DELTA_H_DEG,
        description="Fixed SWA [deg] instead of the a_y",
    )
    decel: float = Field(4.0, gt=0, le=15, description="Demanded deceleration [m/s²]")
    t_brake_s: float = Field(4.0, ge=2, le=20, description="Brake onset (steady circle before)")
    ramp_s: float = Field(0.2, gt=0, le=1, description="Brake demand rise time [s]")
    t_eval_s: float = Field(1.0, gt=0, le=3, description="Evaluation time after onset [s]")

    def calibration(self) -> tuple[float, float] | None:
        return None if self.delta_h_deg is not None else (self.speed_kmh * KMH, self.ay_initial)

    def si_settings(self) -> dict[str, float]:
        return {"ay_initial": self.ay_initial, "decel": self.decel, "t_eval": self.t_eval_s}

    def duration_s(self) -> float:
        return self.t_brake_s + self.t_eval_s + 1.0

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        a = self._amplitude(self.delta_h_deg, amplitude)
        v = self.speed_kmh * KMH
        t = self._grid(self.duration_s(), dt)
        shape = np.clip((t - 0.5) / 1.0, 0.0, 1.0)
        brake = self.decel * np.clip((t - self.t_brake_s) / self.ramp_s, 0.0, 1.0)
        v_ref = np.where(t < self.t_brake_s, v, np.nan)
        return Program(dt, a[:, None] * shape[None, :], v, v_ref, brake, stop_speed=1.0,
                       meta={"t_event": self.t_brake_s, "speed": v,
                             "delta_h_amplitude": a})  # fmt: skip


class StraightRunning(ManeuverSettings):
    """Straight running with the steering wheel fixed at 0: drift from tire offsets."""

    name: ClassVar[str] = "straight_running"
    title: ClassVar[str] = "Straight running (fixed control)"
    standard: ClassVar[str] = "drift/pull test, fixed steering (ply steer and conicity)"
    dt_s: float = Field(
        0.04, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(100.0, gt=10, le=250, description="Constant speed [km/h]")
    t_start_s: float = Field(2.0, ge=0.5, le=10, description="Settling before evaluation [s]")

    def duration_s(self) -> float:
        return self.t_start_s + 100.0 / (self.speed_kmh * KMH) + 2.5

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        v = self.speed_kmh * KMH
        t = self._grid(self.duration_s(), dt)
        return Program(dt, np.zeros((1, t.size)), v, np.full(t.size, v), np.zeros(t.size),
                       meta={"t_event": self.t_start_s, "speed": v})  # fmt: skip


class Weave(ManeuverSettings):
    """On-centre weave (ISO 13674-1-like): 0.2 Hz sine at 100 km/h, a_y peak ≈ 2 m/s²."""

    name: ClassVar[str] = "weave"
    title: ClassVar[str] = "On-centre weave"
    standard: ClassVar[str] = "ISO 13674-1:2023-like (without steering torque)"
    dt_s: float = Field(
        0.01, ge=5e-4, le=0.05, description="Integration step [s] (docs/vehicle-convergence.md)"
    )
    speed_kmh: float = Field(100.0, gt=20, le=250, description="Constant speed [km/h]")
    frequency_hz: float = Field(0.2, gt=0.05, le=2, description="Weave frequency [Hz]")
    ay_target: float = Field(2.0, gt=0, le=6, description="Steady a_y of the amplitude [m/s²]")
    delta_h_deg: float | None = Field(
        None, ge=-MAX_DELTA_H_DEG, le=MAX_DELTA_H_DEG, description="Fixed SWA amplitude [deg]"
    )
    settle_cycles: int = Field(1, ge=1, le=5, description="Cycles before the analysis [-]")
    cycles: int = Field(2, ge=1, le=10, description="Analysed cycles [-]")
    t_start_s: float = Field(1.0, ge=0.2, le=10, description="Straight running before [s]")

    def calibration(self) -> tuple[float, float] | None:
        return None if self.delta_h_deg is not None else (self.speed_kmh * KMH, self.ay_target)

    def duration_s(self) -> float:
        return self.t_start_s + (self.settle_cycles + self.cycles) / self.frequency_hz

    def _program(self, dt: float, amplitude: np.ndarray | None) -> Program:
        a = self._amplitude(self.delta_h_deg, amplitude)
        period = 1.0 / self.frequency_hz
        t = self._grid(self.duration_s(), dt)
        tau = np.clip(t - self.t_start_s, 0.0, None)
        shape = np.sin(2 * np.pi * self.frequency_hz * tau)
        v = self.speed_kmh * KMH
        return Program(dt, a[:, None] * shape[None, :], v, np.full(t.size, v), np.zeros(t.size),
                       meta={"t_event": self.t_start_s + self.settle_cycles * period,
                             "t_event0": self.t_start_s, "speed": v,
                             "frequency": self.frequency_hz, "delta_h_amplitude": a})  # fmt: skip


_SCHEDULES: dict[tuple[str, str, float], np.ndarray] = {}


def _schedule(m: ManeuverSettings, dt: float) -> np.ndarray:
    """:meth:`ManeuverSettings.schedule` (cached per settings and step: a short walk over
    the run, once per maneuver and not per individual)."""
    key = (m.name, m.model_dump_json(), dt)
    hit = _SCHEDULES.get(key)
    if hit is not None:
        return hit
    total = round(m.duration_s() / dt)
    if m.coarse_multiple() == 1:
        units = np.ones(total, dtype=np.int64)
    else:
        limit = m.step_limit(np.arange(total + 1) * dt)
        out = []
        k = 0
        while k < total:
            step = int(min(limit[k], total - k))
            while step > 1 and limit[k : k + step + 1].min() < step:
                step -= 1
            out.append(step)
            k += step
        units = np.array(out, dtype=np.int64)
    units.flags.writeable = False
    if len(_SCHEDULES) < 256:
        _SCHEDULES[key] = units
    return units


_ORDER = (RampSteer, SingleSine, StepSteer, FrequencyResponse, StraightBraking, BrakingInTurn,
          StraightRunning, Weave)  # fmt: skip
MANEUVERS: dict[str, type[ManeuverSettings]] = {cls.name: cls for cls in _ORDER}

#: The default maneuver set (the method's five: static, dynamic, transient, frequency, braking).
DEFAULT_MANEUVERS = ("ramp_steer", "single_sine", "step_steer", "frequency_response",
                     "straight_braking")  # fmt: skip


def steps_per_design(maneuvers: list[ManeuverSettings]) -> int:
    """Integration steps one design takes through ``maneuvers``: each run's steps, plus a
    calibration ramp steer (:mod:`sim.maneuvers.runner`) for every calibrated maneuver — an
    upper bound (the runner shares a ramp steer at the same speed). What a batch's time and
    memory scale with; servers cap it (``services.config.Settings.max_job_steps``)."""
    total = 0
    for m in maneuvers:
        total += m.steps()
        cal = m.calibration()
        if cal is not None:
            total += RampSteer(speed_kmh=cal[0] / KMH, end_drop=0.0).steps()
    return total


def maneuver_names() -> list[str]:
    """Catalogue names in catalogue order."""
    return list(MANEUVERS)


def maneuver_settings(name: str, settings: dict | None = None) -> ManeuverSettings:
    """Validated settings of maneuver ``name``.

    Raises
    ------
    ValueError
        Unknown name (the message lists the known ones) or an invalid setting
        (the message names the field).
    """
    cls = MANEUVERS.get(name)
    if cls is None:
        raise ValueError(f"unknown maneuver '{name}'; known: {', '.join(MANEUVERS)}")
    try:
        return cls.model_validate(settings or {})
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if not loc:  # a check across fields: the message names them
            raise ValueError(f"maneuver {name}: {msg}") from None
        raise ValueError(f"maneuver {name}: field {loc}: {msg}") from None
