"""Run a set of maneuvers for ``B`` tires at once, with per-individual calibration.

Amplitudes set for a target lateral acceleration (step steer, single sine,
frequency response, braking in a turn, weave) come from each individual's own
quasi-steady δ_H(a_y) curve: the ramp steer at the same speed (the one in the
requested set, or a calibration ramp that ends once a_y passes the largest
target). An individual that never reaches a target is not run in that maneuver
and gets :data:`STATUS_NOT_CALIBRATED` with a reason.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sim.maneuvers.catalogue import ManeuverSettings, RampSteer, maneuver_settings
from sim.maneuvers.run import ManeuverRun
from sim.omc.catalogue import signals_needed
from sim.vehicle.double_track import STATUS_OK, STATUS_SPIN, TireSet, simulate
from sim.vehicle.dt_kernel import CORE_SIGNALS, SIGNAL_NAMES
from sim.vehicle.parameters import VehicleParameters

#: Status of an individual that was not run because its amplitude could not be set.
STATUS_NOT_CALIBRATED = 10

ManeuverSpec = str | ManeuverSettings | tuple[str, Mapping]


def resolve(maneuvers: Sequence[ManeuverSpec]) -> list[ManeuverSettings]:
    """Settings objects for names, ``(name, settings)`` pairs or settings objects."""
    out: list[ManeuverSettings] = []
    for m in maneuvers:
        if isinstance(m, ManeuverSettings):
            out.append(m)
        elif isinstance(m, str):
            out.append(maneuver_settings(m))
        else:
            name, settings = m
            out.append(maneuver_settings(name, dict(settings)))
    names = [m.name for m in out]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ValueError(f"maneuvers: listed more than once: {', '.join(sorted(dup))}")
    return out


def maneuvers_for(
    specs: Sequence[ManeuverSettings], groups: set[str] | Sequence[str]
) -> list[ManeuverSettings]:
    """The settings of ``specs`` a request for the maneuvers ``groups`` runs, in set order.

    Maneuvers whose amplitude is calibrated on a ramp steer (step steer, single sine,
    frequency response) bring the set's ramp steer at their speed with them: without it
    :func:`run_maneuvers` would calibrate on a default ramp and give other values, so a subset
    gives the same OMC as the whole set.

    Raises
    ------
    ValueError
        A requested maneuver is not in ``specs``.
    """
    wanted = set(groups)
    missing = wanted - {s.name for s in specs}
    if missing:
        raise ValueError(f"OMC need maneuver(s) not in the set: {', '.join(sorted(missing))}")
    speeds = set()
    for s in specs:
        cal = s.calibration() if s.name in wanted else None
        if cal is not None:
            speeds.add(round(cal[0] * 3.6, 6))
    return [s for s in specs if s.name in wanted
            or (isinstance(s, RampSteer) and round(s.speed_kmh, 6) in speeds)]  # fmt: skip


def _simulate(tires: TireSet, vehicle: VehicleParameters, m: ManeuverSettings, dt_scale: float,
              amplitude: np.ndarray | None = None,
              record: tuple[str, ...] = SIGNAL_NAMES) -> ManeuverRun:  # fmt: skip
    p = m.program(amplitude, dt_scale)
    res = simulate(tires, vehicle, p.delta_h, p.v0, dt=p.dt, v_ref=p.v_ref, half_steps=True,
                   brake_decel=p.brake_decel, stop_speed=p.stop_speed,
                   end_ay_above=p.end_ay_above, end_ay_drop=p.end_ay_drop,
                   record=record, steps=p.steps)  # fmt: skip
    status = res.status.copy()
    reasons = list(res.reasons)
    meta = dict(p.meta)
    meta["t_end"] = res.t_end
    if isinstance(m, RampSteer):
        # a spin-out is how an oversteering vehicle ends the ramp at its limit
        spun = status == STATUS_SPIN
        meta["ended_by_spin"] = spun
        status[spun] = STATUS_OK
        for b in np.flatnonzero(spun):
            reasons[b] = ""
    return ManeuverRun(m.name, res.t, res.signals, status, reasons, vehicle, m.si_settings(), meta)


def steer_for_ay(ramp: ManeuverRun, ay_target: float) -> tuple[np.ndarray, list[str]]:
    """δ_H [rad] at the first crossing of ``a_y = ay_target`` in a ramp steer, per individual.

    Linear interpolation between samples; NaN with a reason where a_y never
    reaches the target.
    """
    ay = np.nan_to_num(ramp.signals["ay"], nan=-1e300)  # NaN tails never cross
    dh = ramp.signals["delta_h"]
    above = ay >= ay_target
    hit = above.any(axis=1) & (ramp.status == STATUS_OK)
    k = np.argmax(above, axis=1)
    kp = np.maximum(k - 1, 0)
    rows = np.arange(ay.shape[0])
    y0, y1 = ay[rows, kp], ay[rows, k]
    rising = (y1 > y0) & hit
    w = np.ones_like(y0)
    w[rising] = (ay_target - y0[rising]) / (y1[rising] - y0[rising])
    w = np.clip(w, 0.0, 1.0)
    out = np.where(hit, dh[rows, kp] + w * (dh[rows, k] - dh[rows, kp]), np.nan)
    speed_kmh = float(ramp.meta.get("speed", np.nan)) * 3.6
    reasons = [
        ""
        if h
        else (
            f"a_y never reached {ay_target:g} m/s^2 in the ramp steer at {speed_kmh:.0f} km/h"
            + (f" ({ramp.reasons[b]})" if ramp.reasons[b] else "")
        )
        for b, h in enumerate(hit)
    ]
    return out, reasons


def run_maneuvers(
    tires: TireSet,
    vehicle: VehicleParameters,
    maneuvers: Sequence[ManeuverSpec],
    dt_scale: float = 1.0,
    signals: str = "all",
) -> dict[str, ManeuverRun]:
    """Simulate every maneuver for all ``B`` individuals; ``name -> ManeuverRun``.

    Each maneuver integrates with its own step ``dt_s`` (from the convergence study)
    times ``dt_scale``.

    ``signals="core"`` records only the body-level signals (:data:`CORE_SIGNALS`:
    enough for every OMC, a third of the memory); ``"all"`` also the per-wheel ones;
    ``"omc"`` in each maneuver only the signals its criteria read
    (:func:`sim.omc.catalogue.signals_needed`: 3–8 of the 14 body signals), what an
    evaluation needs -- less memory to write, resample and read per simulated second.
    """
    if signals not in ("all", "core", "omc"):
        raise ValueError(f"signals: expected 'all', 'core' or 'omc', got {signals!r}")
    fixed = SIGNAL_NAMES if signals == "all" else CORE_SIGNALS

    def record_of(m: ManeuverSettings) -> tuple[str, ...]:
        if signals != "omc":
            return fixed
        needed = set(signals_needed(m.name))
        if isinstance(m, RampSteer):
            needed |= {"ay", "delta_h"}  # it may calibrate the others (steer_for_ay)
        return tuple(n for n in CORE_SIGNALS if n in needed) or ("vx",)

    specs = resolve(maneuvers)
    runs: dict[str, ManeuverRun] = {}
    ramps: dict[float, ManeuverRun] = {}
    for m in specs:  # the requested ramp steers first: they calibrate the others
        if isinstance(m, RampSteer):
            runs[m.name] = ramps[round(m.speed_kmh, 6)] = _simulate(
                tires, vehicle, m, dt_scale, record=record_of(m)
            )
    targets: dict[float, float] = {}
    for m in specs:
        cal = m.calibration()
        if cal is not None:
            key = round(cal[0] * 3.6, 6)
            targets[key] = max(targets.get(key, 0.0), cal[1])
    for key, ay_max in targets.items():
        if key not in ramps:
            cal_ramp = RampSteer(speed_kmh=key, end_drop=0.0)
            p_run = _simulate_calibration(tires, vehicle, cal_ramp, dt_scale, ay_max)
            ramps[key] = p_run
    for m in specs:
        if isinstance(m, RampSteer):
            continue
        cal = m.calibration()
        if cal is None:
            runs[m.name] = _simulate(tires, vehicle, m, dt_scale, record=record_of(m))
            continue
        amp, why = steer_for_ay(ramps[round(cal[0] * 3.6, 6)], cal[1])
        ok = np.isfinite(amp)
        run = _simulate(tires, vehicle, m, dt_scale, np.where(ok, amp, 0.0), record_of(m))
        status = np.where(ok, run.status, STATUS_NOT_CALIBRATED)
        reasons = [
            r if o else f"not run: {w}" for r, o, w in zip(run.reasons, ok, why, strict=True)
        ]
        kept = (
            run.signals
            if ok.all()  # nothing to blank (a copy of every signal costs)
            else {k: np.where(ok[:, None], v, np.nan) for k, v in run.signals.items()}
        )
        meta = dict(run.meta)
        meta["delta_h_amplitude"] = amp
        runs[m.name] = ManeuverRun(m.name, run.t, kept, status, reasons, vehicle,
                                   run.settings, meta)  # fmt: skip
    return {m.name: runs[m.name] for m in specs}


def _simulate_calibration(tires: TireSet, vehicle: VehicleParameters, ramp: RampSteer,
                          dt_scale: float, ay_max: float) -> ManeuverRun:  # fmt: skip
    """A ramp steer that ends once |a_y| passes ``ay_max`` + 0.5 m/s²."""
    p = ramp.program(None, dt_scale)
    res = simulate(tires, vehicle, p.delta_h, p.v0, dt=p.dt, v_ref=p.v_ref, half_steps=True,
                   end_ay_above=ay_max + 0.5, record=("ay", "delta_h"))  # fmt: skip
    return ManeuverRun(ramp.name, res.t, res.signals, res.status, list(res.reasons), vehicle,
                       ramp.si_settings(), dict(p.meta))  # fmt: skip
