"""Validation of a :class:`~sim.maneuvers.run.ManeuverRun` before OMC extraction."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sim.maneuvers.run import ManeuverRun
from sim.omc.signal_ops import uniform_step


def check_run(run: ManeuverRun, maneuver: str, signals: Sequence[str], meta: Sequence[str]) -> None:
    """Raise ``ValueError`` naming the problem unless ``run`` can be evaluated.

    Checks the maneuver name, a uniform time vector, the presence and ``(B, n)``
    shape of the required ``signals``, the presence of the required ``meta``
    keys, and ``status``/``reasons`` of length ``B``.
    """
    if run.maneuver != maneuver:
        raise ValueError(
            f"OMC of maneuver {maneuver!r} cannot be taken from a {run.maneuver!r} run"
        )
    t = np.asarray(run.t)
    try:
        uniform_step(t)
    except ValueError as exc:
        raise ValueError(f"{maneuver} run: {exc}") from None
    status = np.asarray(run.status)
    if status.ndim != 1:
        raise ValueError(f"{maneuver} run: status must be 1-D (B,), got shape {status.shape}")
    b, n = status.shape[0], t.shape[0]
    if len(run.reasons) != b:
        raise ValueError(f"{maneuver} run: {len(run.reasons)} reasons for {b} individuals")
    missing = [s for s in signals if s not in run.signals]
    if missing:
        raise ValueError(f"{maneuver} run: missing signal(s) {', '.join(repr(s) for s in missing)}")
    for s in signals:
        shape = np.shape(run.signals[s])
        if shape != (b, n):
            raise ValueError(f"{maneuver} run: signal {s!r} has shape {shape}, expected {(b, n)}")
    missing = [k for k in meta if k not in run.meta]
    if missing:
        raise ValueError(
            f"{maneuver} run: missing meta key(s) {', '.join(repr(k) for k in missing)}"
        )


def per_row(run: ManeuverRun, key: str) -> np.ndarray:
    """``run.meta[key]`` as a ``(B,)`` float array (a scalar is broadcast)."""
    b = run.size
    a = np.asarray(run.meta[key], dtype=float)
    if a.ndim == 0:
        return np.full(b, float(a))
    if a.shape != (b,):
        raise ValueError(
            f"{run.maneuver} run: meta {key!r} must be a scalar or shape ({b},), got {a.shape}"
        )
    return a.copy()


def scalar(run: ManeuverRun, key: str) -> float:
    """``run.meta[key]`` as one finite float (a ``(B,)`` array must be constant)."""
    a = np.asarray(run.meta[key], dtype=float).ravel()
    if a.size == 0 or not np.all(np.isfinite(a)) or np.any(a != a[0]):
        raise ValueError(
            f"{run.maneuver} run: meta {key!r} must be one finite value for all individuals"
        )
    return float(a[0])


def setting(run: ManeuverRun, key: str, default: float) -> float:
    """``run.settings[key]`` as a float, ``default`` if absent."""
    return float(run.settings.get(key, default))
