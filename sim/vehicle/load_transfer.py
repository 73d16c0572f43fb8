"""Quasi-static wheel loads and body roll of a double-track vehicle (ISO 8855 axes).

Wheel order everywhere: FL, FR, RL, RR (y_L = +t/2, y_R = -t/2). Positive a_x
accelerates forwards (load moves to the rear); positive a_y accelerates to the
left (a left turn: load moves to the right, outer, wheels); positive roll φ
about the x axis lowers the right side, so φ > 0 in a left turn.

Equations (``../shared/design/vehicle-and-maneuvers-notes.md`` §1.2.8, after
kktse 2021 "Simplified steady-state lateral load transfer"; Milliken & Milliken
1995 ch. 18):

* static: ``Fz_F = m g l_r / (2L)``, ``Fz_R = m g l_f / (2L)`` per wheel;
* longitudinal: ``ΔFz_x = m a_x h / (2L)`` per wheel, taken from the front and
  given to the rear;
* lateral, axle i (front mass ``m_f = m l_r / L``, rear ``m_r = m l_f / L``):
  ``ΔFz_i = a_y [m_i h_RC,i + k_i (m_f (h - h_RC,f) + m_r (h - h_RC,r))] / t_i``
  with the roll-stiffness share ``k_f = K_φf / K_φ``, ``k_r = 1 - k_f``
  (geometric part through the roll centre + elastic part through the springs);
  the total ``Σ ΔFz_i t_i = m h a_y`` is fixed, only its split changes;
* roll angle: ``φ = (m_f (h - h_RC,f) + m_r (h - h_RC,r)) a_y / K_φ``.

The functions are numba-compiled scalar functions so that the compiled
vehicle time loop calls them directly.
"""

from __future__ import annotations

from numba import njit

from sim import jit_runtime  # noqa: F401  (before the first @njit: the cache folder)
from sim.vehicle.parameters import G


@njit(cache=True)
def wheel_loads(m, lf, lr, h, tf, tr, hrc_f, hrc_r, k_front, ax, ay):
    """Vertical loads ``(FL, FR, RL, RR)`` [N] for accelerations ``ax``, ``ay`` [m/s^2].

    ``k_front`` is the front share of the roll stiffness; lengths in m, mass in kg.
    Loads are not clipped: a negative value means a lifted wheel (the caller decides).
    """
    L = lf + lr
    f_static = m * G * lr / (2.0 * L)
    r_static = m * G * lf / (2.0 * L)
    dx = m * ax * h / (2.0 * L)
    mf = m * lr / L
    mr = m * lf / L
    sprung_arm = mf * (h - hrc_f) + mr * (h - hrc_r)
    dyf = ay * (mf * hrc_f + k_front * sprung_arm) / tf
    dyr = ay * (mr * hrc_r + (1.0 - k_front) * sprung_arm) / tr
    fl = f_static - dx - dyf
    fr = f_static - dx + dyf
    rl = r_static + dx - dyr
    rr = r_static + dx + dyr
    return fl, fr, rl, rr


@njit(cache=True)
def roll_angle(m, lf, lr, h, hrc_f, hrc_r, k_roll_total, ay):
    """Quasi-static body roll φ [rad] for lateral acceleration ``ay`` [m/s^2].

    ``k_roll_total`` is the total roll stiffness K_φ [N m/rad].
    """
    L = lf + lr
    mf = m * lr / L
    mr = m * lf / L
    return (mf * (h - hrc_f) + mr * (h - hrc_r)) * ay / k_roll_total


@njit(cache=True)
def roll_axis_arm(lf, lr, h, hrc_f, hrc_r):
    """Distance h' [m] from the CoG down to the roll axis at the CoG's x position.

    The roll axis joins the front and rear roll centres, so at the CoG its height is
    ``h_ra = (l_r h_RC,f + l_f h_RC,r) / L`` and ``h' = h - h_ra``.
    """
    return h - (lr * hrc_f + lf * hrc_r) / (lf + lr)


@njit(cache=True, forceinline=True)
def wheel_loads_with_roll(m, lf, lr, h, tf, tr, hrc_f, hrc_r, ax, ay, m_el_f, m_el_r):
    """Vertical loads ``(FL, FR, RL, RR)`` [N] with a roll degree of freedom.

    The lateral transfer of axle i is split into the geometric part through its roll
    centre, ``m_i h_RC,i a_y / t_i``, and the elastic part carried by its springs,
    anti-roll bar and dampers, ``M_el,i / t_i`` with ``M_el,i = K_φi φ + D_φi φ̇``
    [N m] (Milliken & Milliken 1995 §18.4; design notes §1.2.8). In the steady
    state ``Σ M_el,i = m h' a_y + m g h' φ`` (roll equation), which reproduces
    :func:`wheel_loads` up to the gravity term ``m g h' φ``.
    """
    L = lf + lr
    f_static = m * G * lr / (2.0 * L)
    r_static = m * G * lf / (2.0 * L)
    dx = m * ax * h / (2.0 * L)
    dyf = (ay * m * lr / L * hrc_f + m_el_f) / tf
    dyr = (ay * m * lf / L * hrc_r + m_el_r) / tr
    return f_static - dx - dyf, f_static - dx + dyf, r_static + dx - dyr, r_static + dx + dyr
