"""Synthetic maneuver runs built from closed-form signals (test references)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc import OMCValues, extract
from sim.vehicle.parameters import VehicleParameters

WHEELS = ("fl", "fr", "rl", "rr")
SIGNAL_NAMES = (
    "delta_h", "vx", "vy", "r", "ax", "ay", "beta", "roll", "roll_rate", "X", "Y", "psi", "s",
    "brake_demand",
    *(f"{q}_{w}" for q in ("Fz", "alpha", "kappa", "Fx", "Fy", "Mz", "omega", "Tb")
      for w in WHEELS),
)  # fmt: skip

VEHICLE = VehicleParameters()


def make_run(
    maneuver: str,
    t: np.ndarray,
    signals: Mapping[str, np.ndarray],
    meta: Mapping[str, object],
    settings: Mapping[str, float] | None = None,
    status: np.ndarray | None = None,
    reasons: list[str] | None = None,
) -> ManeuverRun:
    """A run of ``B`` individuals (B from the 2-D signals); absent signals are zero."""
    n = t.size
    b = max(np.shape(v)[0] if np.ndim(v) == 2 else 1 for v in signals.values())
    sig = {}
    for name in SIGNAL_NAMES:
        v = np.asarray(signals.get(name, np.zeros(n)), dtype=float)
        sig[name] = np.array(np.broadcast_to(v, (b, n)))
    status = np.zeros(b, dtype=int) if status is None else np.asarray(status)
    reasons = [""] * b if reasons is None else reasons
    return ManeuverRun(maneuver, t, sig, status, reasons, VEHICLE, dict(settings or {}), dict(meta))


def pick(run: ManeuverRun, i: int) -> ManeuverRun:
    """Individual ``i`` of ``run`` as a run of one."""
    meta = {
        k: (np.asarray(v)[i : i + 1] if np.ndim(v) == 1 and np.size(v) == run.size else v)
        for k, v in run.meta.items()
    }
    return ManeuverRun(
        run.maneuver,
        run.t,
        {k: v[i : i + 1] for k, v in run.signals.items()},
        run.status[i : i + 1],
        [run.reasons[i]],
        run.vehicle,
        run.settings,
        meta,
    )


def assert_rows_match_single(run: ManeuverRun, values: OMCValues) -> None:
    """Each individual's batch result equals its result extracted alone."""
    for i in range(run.size):
        one = extract(pick(run, i), list(values.names))
        np.testing.assert_allclose(one.values[0], values.values[i], rtol=1e-12, atol=0)
        assert one.reasons[0].tolist() == values.reasons[i].tolist()


def mirrored(run: ManeuverRun) -> ManeuverRun:
    """The same run mirrored to the other turn direction (ISO 8855 lateral signs flipped)."""
    flip = {"delta_h", "vy", "r", "ay", "beta", "roll", "roll_rate", "Y", "psi"}
    sig = {k: (-v if k in flip else v) for k, v in run.signals.items()}
    meta = dict(run.meta)
    if "delta_h_amplitude" in meta:
        meta["delta_h_amplitude"] = -np.asarray(meta["delta_h_amplitude"])
    return ManeuverRun(
        run.maneuver, run.t, sig, run.status, run.reasons, run.vehicle, run.settings, meta
    )


def fail(run: ManeuverRun, i: int, t_fail: float, reason: str = "spin-out") -> ManeuverRun:
    """Copy of ``run`` with individual ``i`` failed at ``t_fail`` (NaN afterwards, status 1)."""
    sig = {k: v.copy() for k, v in run.signals.items()}
    for v in sig.values():
        v[i, run.t > t_fail] = np.nan
    status = run.status.copy()
    status[i] = 1
    reasons = list(run.reasons)
    reasons[i] = reason
    return ManeuverRun(
        run.maneuver, run.t, sig, status, reasons, run.vehicle, run.settings, run.meta
    )
