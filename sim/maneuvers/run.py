"""The result of one maneuver for ``B`` individuals: what OMC extraction reads.

Signals follow ISO 8855 (x forward, y left, z up; a left turn has δ_H > 0,
r > 0, a_y > 0 and, for the body leaning outwards, roll φ > 0) and are in SI
units (rad, rad/s, m/s, m/s², N, m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim.vehicle.parameters import VehicleParameters


@dataclass(frozen=True)
class ManeuverRun:
    """Time signals of one maneuver for ``B`` individuals.

    Attributes
    ----------
    maneuver:
        Catalogue name (``"ramp_steer"``, ``"step_steer"``, ...).
    t:
        Time [s], shape ``(n,)``, uniformly spaced, starting at 0.
    signals:
        ``name -> (B, n)`` arrays; see :data:`sim.vehicle.double_track.SIGNAL_NAMES`.
        After a failed individual's first bad step its signals are NaN.
    status:
        ``(B,)`` int: 0 completed, otherwise a failure code (see ``reasons``).
    reasons:
        ``B`` strings, empty for a completed individual.
    vehicle:
        The vehicle parameters (same for every individual).
    settings:
        The maneuver's settings (defaults merged with the caller's), SI units.
    meta:
        Derived per-run facts, e.g. ``t_event`` [s] (start of the event: 50 % of
        the steering step, brake onset), ``delta_h_amplitude`` ``(B,)`` [rad],
        ``speed`` [m/s].
    """

    maneuver: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    status: np.ndarray
    reasons: list[str]
    vehicle: VehicleParameters
    settings: dict[str, float] = field(default_factory=dict)
    meta: dict[str, object] = field(default_factory=dict)

    @property
    def size(self) -> int:
        """Number of individuals B."""
        return int(self.status.shape[0])
