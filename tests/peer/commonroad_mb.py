"""Independent peer: the CommonRoad multi-body (MB) vehicle model, converted to tireopt's inputs.

Peer package: PyPI ``commonroad-vehicle-models`` 3.0.2 (module ``vehiclemodels``; TUM CPS, BSD).
Its MB model (``vehicle_dynamics_mb``, 29 states; notes §1.1) is integrated here with
``scipy.integrate.odeint``; its BMW 320i data set (vehicle ID 2) and PAC2002 tire are
converted to a ``.tir`` text for :func:`sim.tire.tir_io.read_tir` and to field values of
:class:`sim.vehicle.parameters.VehicleParameters`. Their code is only *called*; every
formula below is our own and is stated in the docstrings.

Axes and sign mapping (derived from their code, checked by the tests)
--------------------------------------------------------------------
Their MB model works in SAE-like body axes: x forward, **y right, z down** (the "left"
wheel is the outer one for a positive yaw rate, the vertical states grow downwards, a
positive roll lowers the right side). Ours (ISO 8855): x forward, y left, z up. The two
frames differ by a rotation of 180° about x, hence (superscript c = CommonRoad)::

    v_x = v_x^c     v_y = -v_y^c    r = -r^c     a_y = -a_y^c    β = -β^c
    φ (roll) = φ^c  θ (pitch) = -θ^c  ψ = -ψ^c   Y = -Y^c        δ = -δ^c

Wheel level (their wheel axes are the SAE body axes turned by δ^c about z-down; ours are
ISO-W, y left)::

    α = -α^c        (their α^c = atan(v_y^c/v_x) - δ^c; ours α = atan(v_s/|v_l|), v_s to the left)
    κ = -s^c        (their s^c = 1 - R_w ω / u_w, i.e. braking positive; ours (ω R_e - v_l)/v_l)
    γ = γ^c         (both are rotations about the common x axis: top of the wheel to -y / +y^c)
    F_x = F_x^c     F_y = -F_y^c     F_z = F_z^c

so a wheel with the same physical slip gets the same physical force if our MF satisfies
``Fx(κ, α, γ) = Fx^c(s=-κ, α^c=-α, γ)`` and ``Fy(κ, α, γ) = -Fy^c(s=-κ, α^c=-α, γ)``.
Both conventions have a **negative** cornering stiffness (their ``p_ky1 = -21.92``, our
ISO-W ``Kya < 0``), so ``PKY1`` keeps its sign; the odd shifts flip (see
:func:`pac2002_tir_text`).

Their tire formulas (``vehiclemodels/utils/tire_model.py``) are a PAC2002 subset: no load
dependence (``dfz = 0``), all scaling factors 1, turn slip off, no aligning/overturning/rolling
moments, and ``K_y = p_ky1 F_z`` (linear in load). Two details deviate from PAC2002 and
cannot be written as an MF 5.2 coefficient set:

* the longitudinal vertical shift is added **inside** the sine,
  ``Fx0 = D sin(C atan(...) + S_vx)`` with ``S_vx = p_vx1 F_z`` (PAC2002: outside);
* the lateral shifts are multiplied by ``sign(γ)``:
  ``S_hy = sign(γ)(p_hy1 + p_hy3|γ|)``, ``S_vy = sign(γ) F_z (p_vy1 + p_vy3|γ|)``, so at
  ``γ = 0`` there is no offset and the ``p_hy1``/``p_vy1`` offsets switch with the camber
  sign. In the MB model every wheel's γ takes the sign of the body roll once the car rolls
  (a left turn in ISO axes gives γ > 0 on all wheels), so the switch acts like a relay on
  the turn direction.

How :func:`pac2002_tir_text` handles both is documented there.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np
from scipy.integrate import odeint
from vehiclemodels.init_mb import init_mb
from vehiclemodels.parameters_vehicle2 import parameters_vehicle2
from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb

from sim.vehicle.parameters import G

__all__ = [
    "ADAMS_235_60R16",
    "FNOMIN",
    "G_MB",
    "V_80KMH",
    "beta_delta_at",
    "commonroad_parameters",
    "dbeta_day",
    "ddelta_day",
    "mb_rhs_calls_per_second",
    "mb_static_axle_loads",
    "pac2002_tir_text",
    "peak_yaw_rate",
    "ramp_steer_input",
    "roll_stiffness_breakdown",
    "run_mb",
    "single_sine_input",
    "time_mb",
    "value_at_ay",
    "vehicle_parameters_json",
    "with_tire",
]

#: Gravity used inside the MB model and init_mb [m/s^2] (ours is 9.80665).
G_MB = 9.81
#: 80 km/h [m/s].
V_80KMH = 80.0 / 3.6
#: Number of states of the MB model.
N_MB = 29
#: PI speed-hold gains [1/s], [1/s^2]: the values of our double-track controller
#: (``sim.vehicle`` ``KP_SPEED``/``KI_SPEED``), kept here so the peer stays independent.
KP_SPEED, KI_SPEED = 4.0, 1.0

#: The Adams/Tire PAC2002 sample 235/60R16 (``tyre_0001``) that CommonRoad's
#: ``parameters_tire.yaml`` ("tire parameters from ADAMS handbook") was taken from: its
#: ``PCX1 ... RVY6`` equal CommonRoad's ``p_cx1 ... r_vy6`` and its UNLOADED_RADIUS equals
#: CommonRoad's ``R_w`` = 0.344 m. Used for the values CommonRoad does not have.
ADAMS_235_60R16: dict[str, float] = {
    "FNOMIN": 4850.0,  # N
    "UNLOADED_RADIUS": 0.344,  # m
    "WIDTH": 0.235,  # m
    "ASPECT_RATIO": 0.6,
    "RIM_RADIUS": 0.19,  # m
    "RIM_WIDTH": 0.16,  # m
    "PTX1": 2.3657,  # relaxation length SigKap0/Fz at Fznom
    "PTX2": 1.4112,
    "PTX3": 0.56626,
    "PTY1": 2.1439,  # peak relaxation length SigAlp0/R0
    "PTY2": 1.9829,
}
#: Nominal load written to the .tir [N] (Adams sample value; see pac2002_tir_text).
FNOMIN = ADAMS_235_60R16["FNOMIN"]
#: PKY2 of the converted file: makes our load-saturating Kya linear in Fz (see pac2002_tir_text).
PKY2_LINEAR = 1.0e5


# =========================================================================== parameters
def commonroad_parameters() -> Any:
    """Their BMW 320i data set (vehicle ID 2) as the package's own object.

    Returns the ``vehiclemodels.vehicle_parameters.VehicleParameters`` dataclass instance of
    ``parameters_vehicle2()`` (SI units; tire coefficients in ``.tire``).
    """
    return parameters_vehicle2()


def _p(params: Any | None) -> Any:
    return commonroad_parameters() if params is None else params


def mb_static_axle_loads(params: Any | None = None) -> tuple[float, float]:
    """Static front and rear axle loads of the MB model [N] (their g = 9.81 m/s^2).

    As in their ``init_mb``: ``F_zf = m_s g b/(a+b) + m_uf g``, ``F_zr = m_s g a/(a+b) + m_ur g``
    (``m_uf``, ``m_ur`` are per axle; ``a``, ``b`` are measured from the *sprung* CoG).
    """
    p = _p(params)
    L = p.a + p.b
    return (
        p.m_s * G_MB * p.b / L + p.m_uf * G_MB,
        p.m_s * G_MB * p.a / L + p.m_ur * G_MB,
    )


def roll_stiffness_breakdown(params: Any | None = None) -> dict[str, float]:
    """Roll stiffness, damping and camber-from-roll of the MB model, step by step [SI].

    Per axle i (f, r), from their suspension equations (forces at the wheels, wheel rate
    ``K_s``, track ``T``, auxiliary torsion stiffness ``K_ts``, which is *negative* when it
    stiffens: their left spring force contains ``+ (φ - φ_u) K_ts/T``)::

        K_susp,i = ½ K_s,i T_i² - K_ts,i              suspension (body to axle) [N m/rad]
        K_tire,i = ½ K_zt T_i²                        tire vertical springs (axle to road)
        K_ser,i  = K_susp K_tire / (K_susp + K_tire)  body to road (in series)
        D_ser,i  = ½ K_sd,i T_i² (K_tire/(K_susp + K_tire))²   damper seen through the tires

    Their roll axis is on the ground (``h_raf = h_rar = 0``) and the sprung mass rolls as a
    pendulum about it: steady ``φ = m_s h_s a_y / (K_ser,f + K_ser,r - m_s g h_s)``
    (``roll_per_ay_mb``). Our roll equation uses the *total* mass and CoG height
    (``m h`` = 628.5 kg m vs their ``m_s h_s`` = 592.7 kg m); the ratio ``c = m h/(m_s h_s)``
    scales every roll moment, so with ``K'' = c (K_ser - m_s g h_s)``:

    * ``pendulum`` (our roll DOF ``I φ̈ = m h'(a_y + g φ) - K φ - D φ̇``, h' = h):
      ``K_φ = K'' + m g h``, ``D_φ = c ΣD_ser``, ``I = c I_Φs``;
    * ``quasi_static`` (``φ = m h a_y / K_φ``, no gravity term): ``K_φ = K''``;

    both give their steady roll angle per a_y, and the pendulum form also their roll
    frequency and (first-order) damping. Front share ``K_ser,f / (K_ser,f + K_ser,r)``.

    Camber: ``γ = φ ± D z_S`` (``E`` = 0) with the suspension travel ``z_S = ±(T/2)(φ - φ_u)``
    (+ heave/pitch), so per unit body roll (``φ - φ_u = φ K_tire/(K_susp + K_tire)``)::

        dγ/dφ_i = 1 + D_i (T_i/2) K_tire,i / (K_susp,i + K_tire,i)
    """
    p = _p(params)
    out: dict[str, float] = {}
    for ax, ks, kts, t, d, ksd in (
        ("front", p.K_sf, p.K_tsf, p.T_f, p.D_f, p.K_sdf),
        ("rear", p.K_sr, p.K_tsr, p.T_r, p.D_r, p.K_sdr),
    ):
        k_susp = 0.5 * ks * t * t - kts
        k_tire = 0.5 * p.K_zt * t * t
        through = k_tire / (k_susp + k_tire)
        out[f"k_susp_{ax}"] = k_susp
        out[f"k_tire_{ax}"] = k_tire
        out[f"k_series_{ax}"] = k_susp * through
        out[f"camber_per_roll_{ax}"] = 1.0 + d * 0.5 * t * through
        out[f"d_susp_{ax}"] = 0.5 * ksd * t * t
        out[f"d_series_{ax}"] = 0.5 * ksd * t * t * through**2
    k_ser = out["k_series_front"] + out["k_series_rear"]
    pendulum = p.m_s * G_MB * p.h_s
    c = p.m * p.h_cg / (p.m_s * p.h_s)
    out["k_series_total"] = k_ser
    out["pendulum_mb"] = pendulum
    out["moment_ratio"] = c
    out["roll_per_ay_mb"] = p.m_s * p.h_s / (k_ser - pendulum)  # rad per m/s^2
    out["k_quasi_static"] = c * (k_ser - pendulum)
    out["k_pendulum"] = c * (k_ser - pendulum) + p.m * G * p.h_cg
    out["d_pendulum"] = c * (out["d_series_front"] + out["d_series_rear"])
    out["roll_inertia"] = c * p.I_Phi_s
    out["front_share"] = out["k_series_front"] / k_ser
    out["front_share_suspension_only"] = out["k_susp_front"] / (
        out["k_susp_front"] + out["k_susp_rear"]
    )
    return out


def vehicle_parameters_json(
    params: Any | None = None, *, roll_model: Literal["pendulum", "quasi_static"] = "pendulum"
) -> dict[str, float | str]:
    """The MB car as field values of our :class:`~sim.vehicle.parameters.VehicleParameters`.

    Conversions (SI; ``p`` = their parameters):

    * ``mass = p.m`` (sprung + both unsprung masses, 1093.3 kg).
    * ``lf``, ``lr`` from the *total* CoG, so that our static axle loads ``m g l_r/L`` equal
      theirs (:func:`mb_static_axle_loads`): ``lf = L F_zr/(F_zf + F_zr)``, ``lr = L - lf``,
      ``L = a + b``. Their ``a``, ``b`` are from the sprung CoG, which lies
      ``(m_uf a - m_ur b)/m`` = 15.6 mm ahead of the total CoG (and their yaw equation is
      about the sprung CoG; see the README for the effect).
    * ``yaw_inertia = p.I_z`` (their yaw equation uses it for the whole car; I_xz = 0).
    * ``cog_height = p.h_cg`` (total-mass CoG height, given by them for model conversions).
    * ``track_front/rear = p.T_f / p.T_r``; ``steering_ratio = 1`` (their input is the
      road-wheel angle, so our δ_H is the road-wheel angle).
    * roll: ``roll_model`` selects our roll formulation (``pendulum``: the roll DOF with the
      ``m g h' φ`` term; ``quasi_static``: ``φ = m h a_y/K_φ``); stiffness, front share,
      damping, inertia and camber per roll as in :func:`roll_stiffness_breakdown`
      (``quasi_static`` keeps their ``I_Φs`` and ``½ Σ K_sd T²``, which it does not use).
      Roll centres ``p.h_raf = p.h_rar = 0``.
    * static camber and toe 0: their camber is ``φ + D z_S`` with the travel ``z_S`` measured
      from the static position (≈ 0 at rest), and the model has no toe.
    * ``wheel_inertia = p.I_y_w``; ``drag_area = 0`` (no aerodynamic force in the MB model);
      ``drive_share_front = p.T_se`` (0: rear drive), ``brake_share_front = p.T_sb``.
    """
    p = _p(params)
    rs = roll_stiffness_breakdown(p)
    L = p.a + p.b
    f_front, f_rear = mb_static_axle_loads(p)
    lf = L * f_rear / (f_front + f_rear)
    if roll_model == "pendulum":
        k_roll, d_roll, i_roll = rs["k_pendulum"], rs["d_pendulum"], rs["roll_inertia"]
    elif roll_model == "quasi_static":
        k_roll, i_roll = rs["k_quasi_static"], float(p.I_Phi_s)
        d_roll = rs["d_susp_front"] + rs["d_susp_rear"]
    else:
        raise ValueError(f"roll_model must be 'pendulum' or 'quasi_static', got {roll_model!r}")
    return {
        "name": f"CommonRoad vehicle ID 2 (BMW 320i), MB model conversion ({roll_model} roll)",
        "mass": float(p.m),
        "yaw_inertia": float(p.I_z),
        "roll_inertia": i_roll,
        "lf": lf,
        "lr": L - lf,
        "wheelbase": L,
        "cog_height": float(p.h_cg),
        "track_front": float(p.T_f),
        "track_rear": float(p.T_r),
        "steering_ratio": 1.0,
        "roll_stiffness_total_nm_per_deg": k_roll * math.pi / 180.0,
        "roll_stiffness_front_share": rs["front_share"],
        "roll_damping_total": d_roll,
        "roll_centre_front": float(p.h_raf),
        "roll_centre_rear": float(p.h_rar),
        "static_camber_front_deg": 0.0,
        "static_camber_rear_deg": 0.0,
        "static_toe_front_deg": 0.0,
        "static_toe_rear_deg": 0.0,
        "camber_per_roll_front": rs["camber_per_roll_front"],
        "camber_per_roll_rear": rs["camber_per_roll_rear"],
        "wheel_inertia": float(p.I_y_w),
        "drag_area": 0.0,
        "air_density": 1.2,
        "drive_share_front": float(p.T_se),
        "brake_share_front": float(p.T_sb),
    }


# =========================================================================== tire (.tir)
def _fmt(v: float | int | str) -> str:
    if isinstance(v, str):
        return f"'{v}'"
    if float(v).is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(float(v))


def pac2002_tir_text(
    params: Any | None = None,
    *,
    camber_sign: int = 0,
    relaxation_length: float | None = 0.05,
) -> str:
    """Their PAC2002 tire as a FITTYP 6 (MF 5.2 branch) ``.tir`` text for our reader.

    Parameters
    ----------
    params:
        Their vehicle parameters (default :func:`commonroad_parameters`).
    camber_sign:
        Which branch of their ``sign(γ)`` lateral offsets to write: ``+1`` reproduces their
        tire exactly for γ > 0 (an ISO left turn with body roll), ``-1`` for γ < 0, ``0``
        for γ = 0 (no ``p_hy1``/``p_vy1`` offsets; the mean of both branches).
    relaxation_length:
        Their model has no tire lag; ours needs σ > 0. With a value [m] the file gives
        σ_y ≈ σ_x ≈ this length at the mean static wheel load (short = nearly lag-free;
        0.05 m is σ/v = 2.3 ms at 80 km/h). ``None`` writes the Adams 235/60R16 sample's
        ``PTX1..3``, ``PTY1..2`` (σ_y ≈ 0.41 m at static load: a real tire lag the peer lacks).

    Mapping (their coefficient on the right; derivation in the module docstring; all
    load-dependence coefficients ``P?X2``, ``P?Y2`` ... and ``PEY3/4``, ``PKY3`` are 0)::

        PCX1 PDX1 PDX3 PEX1 PKX1 PHX1 = p_cx1 p_dx1 p_dx3 p_ex1 p_kx1 p_hx1
        PVX1 = PVX2 = p_dx1 p_vx1 FNOMIN  (their S_vx sits inside the sine; see below)
        RBX1 RBX2 RCX1 REX1 = r_bx1 r_bx2 r_cx1 r_ex1;   RHX1 = -r_hx1
        PCY1 PDY1 PDY3 PEY1 = p_cy1 p_dy1 p_dy3 p_ey1
        PKY1 = p_ky1 PKY2/2, PKY2 = 1e5, PKY4 = 2   (Kya = p_ky1 Fz, see below)
        PHY1 = -camber_sign p_hy1,  PHY3 = -p_hy3
        PVY1 = -camber_sign p_vy1,  PVY3 = -p_vy3
        RBY1 RBY2 RCY1 REY1 = r_by1 r_by2 r_cy1 r_ey1;   RBY3 = -r_by3;   RHY1 = -r_hy1
        RVY1 RVY3 RVY4 RVY5 RVY6 = r_vy1 r_vy3 r_vy4 r_vy5 r_vy6  (two sign flips cancel)

    * ``Kya``: our MF 5.2 stiffness ``PKY1 Fz0 sin(2 atan(Fz/(PKY2 Fz0)))`` equals
      ``(2 PKY1/PKY2) Fz / (1 + u²)``, ``u = Fz/(PKY2 Fz0)`` (``sin 2x = 2 tan x/(1+tan² x)``),
      so ``PKY2 = 1e5``, ``PKY1 = p_ky1 PKY2/2`` gives their ``p_ky1 Fz`` with a relative error
      ``u² < 1e-9`` for Fz < 15 kN.
    * ``S_vx``: their ``D sin(θ + s)``, ``s = p_vx1 Fz``, is replaced by ``D sin θ + D s``
      (``D = p_dx1 Fz``; written as ``Fz (PVX1 + PVX2 dfz)`` = ``p_dx1 p_vx1 Fz²``). Same
      force at zero slip to O(s³) (s ≈ -0.024 at 2.7 kN), hence the same free-rolling slip;
      the difference ``D (sin θ + s - sin(θ + s))`` grows to ``D |s|`` (2.4 % of D at 2.7 kN,
      3.5 % at 4 kN) at the force peak.
    * ``FNOMIN`` 4850 N, ``UNLOADED_RADIUS`` 0.344 m and the dimensions are the Adams
      sample's (:data:`ADAMS_235_60R16`); with ``dfz`` terms all zero, FNOMIN only scales
      ``PVX*``, ``PTX1`` and the limits. ``VERTICAL_STIFFNESS`` = their ``K_zt``;
      ``BREFF = DREFF = FREFF = Q_V1 = 0``, ``Q_RE0 = 1`` make ``Re = R0 = R_w`` (they use
      ``R_w`` for slip and wheel torque). ``LONGVL`` 16.7 m/s and ``INFLPRES = NOMPRES`` =
      220 kPa are MFeval defaults (no pressure model: ``dpi = 0``).
    * moments: they have none. ``QDZ1 = QDZ6..QDZ9 = 0``, ``SSZ1..4 = 0`` make ``Mz = 0``;
      ``QSY1..4 = 0`` make ``My = 0`` (**no rolling resistance**, as theirs);
      ``QSX1..3 = 0`` make ``Mx = 0``.
    * ranges: their formulas have no limits, so ``FZMAX`` = 20 kN and ``CAMMIN/CAMMAX`` =
      ±0.5 rad are wide; slip ranges are the MFeval defaults (±1.5).
    """
    if camber_sign not in (-1, 0, 1):
        raise ValueError(f"camber_sign must be -1, 0 or +1, got {camber_sign!r}")
    p = _p(params)
    tp = p.tire
    r0 = float(p.R_w)
    fz0 = FNOMIN
    if relaxation_length is None:
        relax = {
            k: (ADAMS_235_60R16[k], "Adams 235/60R16 sample")
            for k in ("PTX1", "PTX2", "PTX3", "PTY1", "PTY2")
        }
    else:
        if relaxation_length <= 0:
            raise ValueError("relaxation_length must be positive")
        fz_ref = p.m * G_MB / 4.0  # mean static wheel load
        u_ref = fz_ref / fz0
        why = f"sigma = {relaxation_length} m at Fz = m g/4 (their model has no lag)"
        relax = {
            "PTX1": (relaxation_length / (r0 * u_ref), why),
            "PTX2": (0.0, ""),
            "PTX3": (0.0, ""),
            "PTY1": (relaxation_length / r0, why),
            "PTY2": (u_ref, why),
        }
    s = float(camber_sign)
    cs = f"camber_sign = {camber_sign:+d}"
    zero = (0.0, "CommonRoad: dfz = 0")
    sections: list[tuple[str, list[tuple[str, float | str, str]]]] = [
        (
            "MDI_HEADER",
            [("FILE_TYPE", "tir", ""), ("FILE_VERSION", 3.0, ""), ("FILE_FORMAT", "ASCII", "")],
        ),
        (
            "UNITS",
            [
                ("LENGTH", "meter", ""),
                ("FORCE", "newton", ""),
                ("ANGLE", "radian", ""),
                ("MASS", "kg", ""),
                ("TIME", "second", ""),
            ],
        ),
        (
            "MODEL",
            [
                ("PROPERTY_FILE_FORMAT", "PAC2002", ""),
                ("FITTYP", 6, "MF 5.2 branch"),
                ("TYRESIDE", "LEFT", ""),
                ("LONGVL", 16.7, "MFeval default"),
                ("VXLOW", 1.0, "MFeval default"),
            ],
        ),
        (
            "DIMENSION",
            [
                ("UNLOADED_RADIUS", r0, "CommonRoad R_w (= Adams sample R0)"),
                *(
                    (k, ADAMS_235_60R16[k], "Adams sample")
                    for k in ("WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH")
                ),
            ],
        ),
        (
            "OPERATING_CONDITIONS",
            [("INFLPRES", 220000.0, "no pressure model"), ("NOMPRES", 220000.0, "")],
        ),
        (
            "VERTICAL",
            [
                ("FNOMIN", fz0, "Adams sample"),
                ("VERTICAL_STIFFNESS", float(p.K_zt), "CommonRoad K_zt"),
                ("BREFF", 0.0, "Re = R0 = R_w"),
                ("DREFF", 0.0, "Re = R0 = R_w"),
                ("FREFF", 0.0, "Re = R0 = R_w"),
                ("Q_RE0", 1.0, "Re = R0 = R_w"),
                ("Q_V1", 0.0, "Re = R0 = R_w"),
            ],
        ),
        ("VERTICAL_FORCE_RANGE", [("FZMIN", 100.0, ""), ("FZMAX", 20000.0, "wide")]),
        ("LONG_SLIP_RANGE", [("KPUMIN", -1.5, ""), ("KPUMAX", 1.5, "")]),
        ("SLIP_ANGLE_RANGE", [("ALPMIN", -1.5, ""), ("ALPMAX", 1.5, "")]),
        ("INCLINATION_ANGLE_RANGE", [("CAMMIN", -0.5, "wide"), ("CAMMAX", 0.5, "wide")]),
        (
            "SCALING_COEFFICIENTS",
            [
                (k, 1.0, "CommonRoad: all lambda = 1")
                for k in [
                    "LFZO",
                    "LCX",
                    "LMUX",
                    "LEX",
                    "LKX",
                    "LHX",
                    "LVX",
                    "LCY",
                    "LMUY",
                    "LEY",
                    "LKY",
                    "LHY",
                    "LVY",
                    "LTR",
                    "LRES",
                    "LXAL",
                    "LYKA",
                    "LVYKA",
                    "LS",
                    "LKYC",
                    "LKZC",
                    "LVMX",
                    "LMX",
                    "LMY",
                    "LSGKP",
                    "LSGAL",
                ]
            ],
        ),
        (
            "LONGITUDINAL_COEFFICIENTS",
            [
                ("PCX1", tp.p_cx1, "p_cx1"),
                ("PDX1", tp.p_dx1, "p_dx1"),
                ("PDX2", *zero),
                ("PDX3", tp.p_dx3, "p_dx3"),
                ("PEX1", tp.p_ex1, "p_ex1"),
                ("PEX2", *zero),
                ("PEX3", *zero),
                ("PEX4", 0.0, ""),
                ("PKX1", tp.p_kx1, "p_kx1"),
                ("PKX2", *zero),
                ("PKX3", *zero),
                ("PHX1", tp.p_hx1, "p_hx1"),
                ("PHX2", *zero),
                ("PVX1", tp.p_dx1 * tp.p_vx1 * fz0, "p_dx1 p_vx1 FNOMIN (S_vx = D s)"),
                ("PVX2", tp.p_dx1 * tp.p_vx1 * fz0, "p_dx1 p_vx1 FNOMIN (S_vx = D s)"),
                ("RBX1", tp.r_bx1, "r_bx1"),
                ("RBX2", tp.r_bx2, "r_bx2"),
                ("RCX1", tp.r_cx1, "r_cx1"),
                ("REX1", tp.r_ex1, "r_ex1"),
                ("REX2", *zero),
                ("RHX1", -tp.r_hx1, "-r_hx1 (alpha = -alpha_c)"),
                ("PTX1", *relax["PTX1"]),
                ("PTX2", *relax["PTX2"]),
                ("PTX3", *relax["PTX3"]),
            ],
        ),
        (
            "OVERTURNING_COEFFICIENTS",
            [("QSX1", 0.0, "no Mx"), ("QSX2", 0.0, "no Mx"), ("QSX3", 0.0, "no Mx")],
        ),
        (
            "LATERAL_COEFFICIENTS",
            [
                ("PCY1", tp.p_cy1, "p_cy1"),
                ("PDY1", tp.p_dy1, "p_dy1"),
                ("PDY2", *zero),
                ("PDY3", tp.p_dy3, "p_dy3"),
                ("PEY1", tp.p_ey1, "p_ey1"),
                ("PEY2", *zero),
                ("PEY3", 0.0, ""),
                ("PEY4", 0.0, ""),
                ("PKY1", tp.p_ky1 * PKY2_LINEAR / 2.0, "p_ky1 PKY2/2: Kya = p_ky1 Fz"),
                ("PKY2", PKY2_LINEAR, "Kya linear in Fz"),
                ("PKY3", 0.0, "no camber in K_y"),
                ("PKY4", 2.0, "MF 5.2 value"),
                ("PHY1", -s * tp.p_hy1, f"-sign(gamma) p_hy1, {cs}"),
                ("PHY2", *zero),
                ("PHY3", -tp.p_hy3, "-p_hy3"),
                ("PVY1", -s * tp.p_vy1, f"-sign(gamma) p_vy1, {cs}"),
                ("PVY2", *zero),
                ("PVY3", -tp.p_vy3, "-p_vy3"),
                ("PVY4", *zero),
                ("RBY1", tp.r_by1, "r_by1"),
                ("RBY2", tp.r_by2, "r_by2"),
                ("RBY3", -tp.r_by3, "-r_by3 (alpha = -alpha_c)"),
                ("RCY1", tp.r_cy1, "r_cy1"),
                ("REY1", tp.r_ey1, "r_ey1"),
                ("REY2", *zero),
                ("RHY1", -tp.r_hy1, "-r_hy1 (kappa = -s_c)"),
                ("RHY2", *zero),
                ("RVY1", tp.r_vy1, "r_vy1"),
                ("RVY2", *zero),
                ("RVY3", tp.r_vy3, "r_vy3"),
                ("RVY4", tp.r_vy4, "r_vy4"),
                ("RVY5", tp.r_vy5, "r_vy5"),
                ("RVY6", tp.r_vy6, "r_vy6"),
                ("PTY1", *relax["PTY1"]),
                ("PTY2", *relax["PTY2"]),
            ],
        ),
        (
            "ROLLING_COEFFICIENTS",
            [(k, 0.0, "no rolling resistance") for k in ("QSY1", "QSY2", "QSY3", "QSY4")],
        ),
        (
            "ALIGNING_COEFFICIENTS",
            [
                (k, 0.0, "no Mz")
                for k in [
                    "QDZ1",
                    "QDZ2",
                    "QDZ3",
                    "QDZ4",
                    "QDZ6",
                    "QDZ7",
                    "QDZ8",
                    "QDZ9",
                    "QDZ10",
                    "QDZ11",
                    "SSZ1",
                    "SSZ2",
                    "SSZ3",
                    "SSZ4",
                ]
            ],
        ),
    ]
    lines = [
        "$ CommonRoad vehicle models 3.0.2, PAC2002 tire of vehicle ID 2, converted by",
        "$ tests/peer/commonroad_mb.py to ISO-W (alpha = -alpha_c, kappa = -s_c, Fy = -Fy_c).",
        f"$ {cs}: lateral offsets of their sign(gamma) branch; see pac2002_tir_text.",
    ]
    for name, entries in sections:
        lines.append("$" + "-" * max(60 - len(name), 4) + name.lower())
        lines.append(f"[{name}]")
        for key, value, comment in entries:
            text = f"{key:<25} = {_fmt(value)}"
            lines.append(f"{text:<50} $ {comment}" if comment else text)
    return "\n".join(lines) + "\n"


# =========================================================================== MB simulation
#: Steering-rate changes below this are rounding noise, not kinks [rad/s].
RATE_TOL = 1e-9


def _rates(t: np.ndarray, delta_c: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """Segment start times, steering rates [rad/s] and kink times (odeint tcrit) of δ(t).

    Consecutive segments whose rates differ by less than :data:`RATE_TOL` are merged (a
    sampled ramp has rounding noise in its slopes; as kinks they would make odeint stop at
    every sample and cost ~3x the right-hand-side calls).
    """
    rate = np.diff(delta_c) / np.diff(t)
    starts, rates = [float(t[0])], [float(rate[0])]
    for i in range(1, rate.size):
        if abs(rate[i] - rate[i - 1]) > RATE_TOL:
            starts.append(float(t[i]))
            rates.append(float(rate[i]))
    return starts, rates, starts[1:]


def _total_cog_offset(p: Any) -> float:
    """x of the total-mass CoG relative to their sprung-mass CoG [m] (negative: behind)."""
    return (p.m_uf * p.a - p.m_ur * p.b) / p.m


def _loads_and_camber(X: np.ndarray, p: Any) -> dict[str, np.ndarray]:
    """Tire loads F_z [N] and inclination angles γ [rad] of the four wheels from MB states.

    Their vertical tire spring: ``F_z = K_zt (z_u + R_w (cos φ_u - 1) ∓ (T/2) sin φ_u)``
    (left -, right +); suspension travel ``z_S = (h_s - R_w + z_u - z_s)/cos φ - h_s + R_w
    ± x_a θ ± (T/2)(φ - φ_u)`` and ``γ = φ ± (D z_S + E z_S²)`` (left +, right -).
    Returned in our wheel order FL, FR, RL, RR (their LF, RF, LR, RR are the same wheels).
    """
    phi, theta, z_s = X[:, 6], X[:, 8], X[:, 11]
    out: dict[str, np.ndarray] = {}
    for axle, i_phi_u, i_z_u, track, x_a, d, e in (
        ("f", 13, 16, p.T_f, p.a, p.D_f, p.E_f),
        ("r", 18, 21, p.T_r, -p.b, p.D_r, p.E_r),
    ):
        phi_u, z_u = X[:, i_phi_u], X[:, i_z_u]
        base = z_u + p.R_w * (np.cos(phi_u) - 1.0)
        lever = 0.5 * track * np.sin(phi_u)
        travel0 = (p.h_s - p.R_w + z_u - z_s) / np.cos(phi) - p.h_s + p.R_w + x_a * theta
        roll_travel = 0.5 * (phi - phi_u) * track
        for side, sgn in (("l", 1.0), ("r", -1.0)):
            z = travel0 + sgn * roll_travel
            out[f"Fz_{axle}{side}"] = (base - sgn * lever) * p.K_zt
            out[f"gamma_{axle}{side}"] = phi + sgn * (d * z + e * z * z)
    return out


def run_mb(
    t: np.ndarray,
    delta: np.ndarray,
    v0: float,
    hold_speed: bool = True,
    hmax: float = 0.01,
    *,
    params: Any | None = None,
    delta_rate: Callable[[float], float] | None = None,
    rate_kinks: Sequence[float] = (),
    stats: dict[str, float] | None = None,
) -> dict[str, np.ndarray]:
    """Integrate their MB model for a prescribed road-wheel angle history.

    Parameters
    ----------
    t:
        Strictly increasing output times [s]; the run starts at ``t[0]``.
    delta:
        Road-wheel angle δ(t_k) [rad] in **our** axes (ISO 8855: positive = steer left),
        piecewise linear between the samples. Their input is the steering *rate*: the
        model gets ``-dδ/dt`` of each segment (their δ^c = -δ), with the kinks as
        ``tcrit`` of odeint. Their rate limit (±0.4 rad/s) applies.
    v0:
        Initial speed [m/s]; the start state is their ``init_mb`` for straight running at
        ``v0`` with ``δ^c = -δ(t_0)`` (not an exact equilibrium: heave and pitch settle in
        the first ~0.5 s, so start manoeuvres at t >= 1 s).
    hold_speed:
        Speed hold through their longitudinal-acceleration input:
        ``u_2 = KP (v0 - v_x) + KI ∫(v0 - v_x) dt`` with our double-track gains
        (``sim.vehicle.double_track.KP_SPEED``/``KI_SPEED``, 4 1/s and 1 1/s²). Their
        ``u_2`` becomes a rear-wheel drive torque ``m R_w u_2`` (or a brake torque split
        ``T_sb``). ``False``: ``u_2 = 0`` (coasting; no drag or rolling resistance).
    hmax:
        Maximum odeint step [s].
    params:
        Their vehicle parameters (default :func:`commonroad_parameters`).
    delta_rate:
        Optional analytic dδ/dt(t) [rad/s] (our axes) used *instead of* the piecewise-linear
        derivative (``delta`` is then only the reported input): a smooth input costs ~1.5x
        fewer right-hand-side calls than its piecewise-linear samples.
    rate_kinks:
        Times [s] where ``delta_rate`` jumps (odeint ``tcrit``), used with ``delta_rate``.
    stats:
        If given, filled with ``rhs_calls``, ``steps`` and ``cpu_integration`` [s] (odeint
        only, without the output post-processing) of the integration.

    Returns
    -------
    dict
        Arrays at ``t``, our axes, SI: ``t``, ``delta`` (input), ``delta_mb`` (their steering
        state, mapped), ``vx``, ``vy`` (sprung-mass CoG, their reference point), ``r``
        [rad/s], ``beta = atan2(vy, vx)`` [rad], ``ay = v̇_y + r v_x`` [m/s²] from the state
        derivative (sprung mass), ``roll`` [rad], ``vy_cg``/``beta_cg`` at the total-mass
        CoG (our ``lf``/``lr`` reference point, 15.6 mm behind), ``psi``, ``X``, ``Y``,
        ``ax_cmd`` (their u_2), ``Fz_fl`` ... ``Fz_rr`` [N] and ``gamma_fl`` ...
        ``gamma_rr`` [rad] (same sign convention as ours).
    """
    p = _p(params)
    t = np.asarray(t, dtype=float)
    delta = np.asarray(delta, dtype=float)
    if t.ndim != 1 or t.shape != delta.shape or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t and delta must be 1-D of equal length, t strictly increasing")
    starts, rates, kinks = _rates(t, -delta)
    if delta_rate is not None:
        kinks = sorted(float(k) for k in rate_kinks)
    hold = 1.0 if hold_speed else 0.0

    def rate_at(tau: float) -> float:
        if delta_rate is not None:
            return -float(delta_rate(tau))
        k = bisect.bisect_right(starts, tau) - 1
        return rates[min(max(k, 0), len(rates) - 1)]

    def rhs(x: np.ndarray, tau: float) -> list[float]:
        e = v0 - x[3]
        u2 = hold * (KP_SPEED * e + KI_SPEED * x[N_MB])
        f = vehicle_dynamics_mb(x[:N_MB].tolist(), [rate_at(tau), u2], p)
        f.append(hold * e)
        return f

    x0 = [*init_mb([0.0, 0.0, -float(delta[0]), float(v0), 0.0, 0.0, 0.0], p), 0.0]
    c0 = time.process_time()
    X, info = odeint(rhs, x0, t, hmax=hmax, tcrit=kinks or None, full_output=True, mxstep=100000)
    cpu = time.process_time() - c0
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"odeint: {info['message']}")
    if stats is not None:
        stats["rhs_calls"] = float(info["nfe"][-1])
        stats["steps"] = float(info["nst"][-1])
        stats["cpu_integration"] = cpu
    F = np.array([rhs(x, tau) for x, tau in zip(X, t, strict=True)])
    vx = X[:, 3]
    vy = -X[:, 10]
    r = -X[:, 5]
    vy_cg = vy + _total_cog_offset(p) * r
    out = {
        "t": t,
        "delta": delta,
        "delta_mb": -X[:, 2],
        "vx": vx,
        "vy": vy,
        "r": r,
        "beta": np.arctan2(vy, vx),
        "ay": -(F[:, 10] + X[:, 5] * X[:, 3]),
        "roll": X[:, 6].copy(),
        "vy_cg": vy_cg,
        "beta_cg": np.arctan2(vy_cg, vx),
        "psi": -X[:, 4],
        "X": X[:, 0].copy(),
        "Y": -X[:, 1],
        "ax_cmd": hold * (KP_SPEED * (v0 - vx) + KI_SPEED * X[:, N_MB]),
    }
    out.update(_loads_and_camber(X, p))
    return out


def time_mb(
    t: np.ndarray, delta: np.ndarray, v0: float, **kwargs: Any
) -> tuple[dict[str, np.ndarray], float]:
    """:func:`run_mb` and its CPU time [s] (``time.process_time``, this process only)."""
    c0 = time.process_time()
    sig = run_mb(t, delta, v0, **kwargs)
    return sig, time.process_time() - c0


def mb_rhs_calls_per_second(n: int = 5000, params: Any | None = None) -> float:
    """Calls of their MB right-hand side per CPU second at a straight-running 80 km/h state."""
    p = _p(params)
    x = init_mb([0.0, 0.0, 0.0, V_80KMH, 0.0, 0.0, 0.0], p)
    c0 = time.process_time()
    for _ in range(n):
        vehicle_dynamics_mb(list(x), [0.0, 0.0], p)
    return n / (time.process_time() - c0)


def with_tire(params: Any, **coefficients: float) -> Any:
    """Copy of their parameters with some tire coefficients replaced (e.g. ``p_hy1=0``)."""
    return dataclasses.replace(params, tire=dataclasses.replace(params.tire, **coefficients))


# =========================================================================== manoeuvres
def ramp_steer_input(
    rate_deg_s: float = 0.5,
    t_end: float = 8.0,
    t_start: float = 1.0,
    dt: float = 0.01,
) -> tuple[np.ndarray, np.ndarray]:
    """Road-wheel angle ramp [rad] (our axes, positive = left) from ``t_start`` [s].

    Notes §4.1: 0.5 °/s road-wheel at 80 km/h; their model leaves the quasi-steady
    state near a_y ≈ 9.2 m/s² (t ≈ 7.4 s) and diverges around 8.6 s.
    """
    t = np.round(np.arange(0.0, t_end + 0.5 * dt, dt), 12)
    return t, np.deg2rad(rate_deg_s) * np.clip(t - t_start, 0.0, None)


def single_sine_input(
    amplitude_deg: float = 2.0,
    f: float = 0.5,
    t_start: float = 1.0,
    t_after: float = 2.0,
    dt: float = 0.01,
) -> tuple[np.ndarray, np.ndarray]:
    """One period of a road-wheel sine [rad] (our axes, first half-wave to the left).

    ``δ = A sin(2π f (t - t_start))`` for ``t_start <= t <= t_start + 1/f``, else 0;
    the run ends ``t_after`` s after the period (5 s for the defaults, as in notes §4.1).
    """
    t_end = t_start + 1.0 / f + t_after
    t = np.round(np.arange(0.0, t_end + 0.5 * dt, dt), 12)
    phase = 2.0 * np.pi * f * (t - t_start)
    on = (t >= t_start) & (t <= t_start + 1.0 / f)
    return t, np.where(on, np.deg2rad(amplitude_deg) * np.sin(phase), 0.0)


# =========================================================================== OMC
def _orientation(sig: dict[str, np.ndarray]) -> float:
    d = sig["delta"]
    return 1.0 if d[np.argmax(np.abs(d))] >= 0 else -1.0


def _quasi_steady(sig: dict[str, np.ndarray], ay_max: float) -> np.ndarray:
    """Index mask up to the first sample where the oriented a_y exceeds ``ay_max``."""
    a = _orientation(sig) * sig["ay"]
    above = np.nonzero(a > ay_max)[0]
    end = above[0] if above.size else a.size
    mask = np.zeros(a.size, dtype=bool)
    mask[:end] = True
    return mask


def value_at_ay(sig: dict[str, np.ndarray], name: str, ay: float = 4.0) -> float:
    """Signal ``name`` where the (steer-oriented) a_y first reaches ``ay`` [m/s²] (interpolated)."""
    s = _orientation(sig)
    a = s * sig["ay"]
    k = int(np.argmax(a >= ay))
    if a[k] < ay or k == 0:
        raise ValueError(f"a_y never reaches {ay} m/s^2")
    w = (ay - a[k - 1]) / (a[k] - a[k - 1])
    y = sig[name]
    return float(y[k - 1] + w * (y[k] - y[k - 1]))


def beta_delta_at(sig: dict[str, np.ndarray], ay: float = 4.0, beta: str = "beta") -> float:
    """Side-slip to road-wheel-angle ratio β/δ [-] at lateral acceleration ``ay`` [m/s²]."""
    return value_at_ay(sig, beta, ay) / value_at_ay(sig, "delta", ay)


def _gradient(sig: dict[str, np.ndarray], name: str, band: tuple[float, float]) -> float:
    s = _orientation(sig)
    a = s * sig["ay"]
    m = _quasi_steady(sig, band[1]) & (a >= band[0]) & (a <= band[1])
    if np.count_nonzero(m) < 3:
        raise ValueError(f"fewer than 3 samples with a_y in {band}")
    return float(np.polyfit(a[m], np.degrees(s * sig[name][m]), 1)[0])


def dbeta_day(
    sig: dict[str, np.ndarray], band: tuple[float, float] = (1.0, 4.0), beta: str = "beta"
) -> float:
    """Side-slip gradient dβ/da_y [deg/(m/s²)]: least-squares line over the a_y band."""
    return _gradient(sig, beta, band)


def ddelta_day(sig: dict[str, np.ndarray], band: tuple[float, float] = (1.0, 4.0)) -> float:
    """Road-wheel-angle gradient dδ/da_y [deg/(m/s²)] over the a_y band."""
    return _gradient(sig, "delta", band)


def peak_yaw_rate(sig: dict[str, np.ndarray]) -> float:
    """Largest |r| [rad/s]."""
    return float(np.max(np.abs(sig["r"])))
