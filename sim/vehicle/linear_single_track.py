"""Linear single-track ("bicycle") model: steady-state reference values.

Used as the analytic reference for the double-track model's linear range
(issue #3 test: ramp steer vs linear model within 5 %). ISO 8855 signs: a left
turn has δ > 0, r > 0, a_y > 0; β = atan(v_y/v_x) is negative at speed for an
understeering car. Road-wheel angles; multiply by the steering ratio for δ_H.

With axle cornering stiffnesses ``C_f``, ``C_r`` [N/rad] (positive, both wheels
of the axle), wheelbase ``L = l_f + l_r`` and speed ``v`` (Rajamani 2012 §3.2;
Milliken & Milliken 1995 ch. 5):

* understeer gradient ``EG = (m / L)(l_r / C_f - l_f / C_r)`` [rad/(m/s^2)],
  so that ``δ = L/R + EG a_y``;
* yaw-rate gain ``r/δ = v / (L + EG v^2)``;
* side-slip ``β = l_r/R - m l_f a_y / (C_r L)``, i.e.
  ``β/δ = (l_r - m l_f v^2 / (C_r L)) / (L + EG v^2)`` and
  ``dβ/da_y = l_r / v^2 - m l_f / (C_r L)``;
* characteristic speed ``v_ch = sqrt(L / EG)`` (EG > 0), where ``r/δ`` peaks.

Aligning torques: with pneumatic trails ``t_f``, ``t_r`` (``M_z,i = -t_i F_y,i``) the
yaw-moment arms become ``a_f = l_f - t_f`` and ``a_r = l_r + t_r`` and the steady state
gives ``EG = m (a_r / C_f - a_f / C_r) / (a_f + a_r)`` and
``dβ/da_y = l_r / v^2 - m a_f / ((a_f + a_r) C_r)``; the kinematic terms keep ``L``.
With zero trails these are the classic formulas above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LinearSingleTrack:
    """Linear single-track model of mass ``m`` [kg] with axle stiffnesses [N/rad]."""

    m: float
    lf: float
    lr: float
    c_front: float
    c_rear: float
    trail_front: float = 0.0
    trail_rear: float = 0.0

    @property
    def length(self) -> float:
        return self.lf + self.lr

    @property
    def _arms(self) -> tuple[float, float]:
        return self.lf - self.trail_front, self.lr + self.trail_rear

    @property
    def understeer_gradient(self) -> float:
        """EG [rad/(m/s^2)] (road-wheel angle per lateral acceleration)."""
        af, ar = self._arms
        return self.m / (af + ar) * (ar / self.c_front - af / self.c_rear)

    def _rear_term(self) -> float:
        af, ar = self._arms
        return self.m * af / ((af + ar) * self.c_rear)

    def yaw_rate_gain(self, v: float) -> float:
        """Steady-state r/δ [1/s]."""
        return v / (self.length + self.understeer_gradient * v * v)

    def sideslip_gain(self, v: float) -> float:
        """Steady-state β/δ [-]."""
        num = self.lr - self._rear_term() * v * v
        return num / (self.length + self.understeer_gradient * v * v)

    def sideslip_per_ay(self, v: float) -> float:
        """dβ/da_y [rad/(m/s^2)] at constant speed."""
        return self.lr / (v * v) - self._rear_term()

    def steer_for_ay(self, v: float, ay: float) -> float:
        """Road-wheel angle δ [rad] for steady lateral acceleration ``ay`` at speed ``v``."""
        return self.length * ay / (v * v) + self.understeer_gradient * ay

    @property
    def characteristic_speed(self) -> float:
        """v_ch [m/s] (inf for neutral or oversteer)."""
        eg = self.understeer_gradient
        return math.sqrt(self.length / eg) if eg > 0 else math.inf
