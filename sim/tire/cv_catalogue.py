"""Catalogue of tire characteristic values (CVs) for the virtual tire design GA.

A *characteristic value* is a physically meaningful number read off the
steady-state curves of a tire (cornering stiffness, peak friction, the slip
angle of the peak ...), grouped as in the method "Virtual optimization of the
interaction between tires and the vehicle": lateral force, aligning torque,
longitudinal force, camber, vertical-load and inflation-pressure sensitivity,
combined slip, vertical stiffness, relaxation lengths and rolling resistance.
The GA searches the CV space; :mod:`sim.tire.cv_translate` turns a CV vector
into Magic Formula (MF 5.2/6.1/6.2) coefficients and back.

Reference conditions (every CV unless its description says otherwise)
----------------------------------------------------------------------
* Nominal load ``Fz = FNOMIN`` of the base tire; the **second load** is
  ``Fz2 = SECOND_LOAD_FACTOR * FNOMIN = 0.5 FNOMIN``. Why 0.5 and not 1.5:
  (1) 0.5 FNOMIN lies inside the validated load range ``[FZMIN, FZMAX]`` of
  every shared ``.tir`` -- the measured Goodyear truck tire has
  ``FZMIN = 0.49 FNOMIN`` and ``FZMAX = 1.41 FNOMIN``, so 1.5 FNOMIN would be an
  extrapolation there and ``evaluate(limits=True)`` would saturate it;
  (2) it is the load of the unloaded (inner) wheel in hard cornering, so the
  pair (0.5, 1.0) FNOMIN spans the wheel-load range of lateral load transfer
  that drives the load-sensitivity effects the vehicle feels; (3) the MFeval
  golden data contain it. Second-load CVs are *ratios* "value at Fz2 / value
  at FNOMIN" (the vertical-load sensitivities).
* ``gamma = 0``, ``p = NOMPRES``, ``Vx = LONGVL``, free rolling, pure slip.
* The curves are those of the MF equations as :func:`sim.tire.magic_formula.evaluate`
  computes them, without input saturation (``limits=False``); curvature factors
  above 1 are clamped as the model does.
* Slip angles in rad (display: deg), slip ratio dimensionless, SI otherwise.
  CVs are sign-free magnitudes where the physics fixes the sign (stiffnesses,
  peak forces, peak slips); the ISO-W signs (``Kya < 0``) are applied inside
  the translation. Offsets and asymmetries are signed.
* "α>0 side" is the branch of the curve for positive slip angle (negative Fy in
  ISO-W), "brake side" is ``kappa < 0``.

Normalised shape CVs
--------------------
Peak slips are given in units of the linear-range slip ``a_lin = mu Fz / K``
(brush-model normalisation; ``K x_m / D`` of notes §1.2): ``alpha_peak_norm =
alpha_peak Kya / (mu_y Fz)`` (2.4 for all three shared car/truck files),
likewise ``kappa_peak_norm`` and the aligning-torque peak and sign-change
slips (brush model: Mz peaks at 0.75 a_lin, vanishes at 3 a_lin). In absolute
degrees the feasible peak slip depends on stiffness and friction (a stiff
low-friction tire cannot peak late: E <= 1), so a box of absolute slips is
mostly unrealisable; the normalised box is not. The lateral limit force is
taken at 2.5 x the peak slip for the same reason. The absolute values follow
from the CVs (``alpha_peak = alpha_peak_norm * mu_y_nom * FNOMIN / ky_nom``).

Aligning torque: the MF trail family (Bt, Ct, Et, Dt) is described by the trail
at 0, the two Mz sign changes, the Mz-peak slip, the trail maximum (shift) and
the trail reversal (Ct); the peak aligning torque itself follows from them.
Taking the peak torque as a free CV instead makes most box samples
unrealisable, because for given trail, peak slip and sign change the MF trail
function confines it to a narrow band.

The default bounds are for passenger-car tires (FNOMIN ~ 4-7 kN) and are chosen
so that most uniformly random CV vectors inside them can be realised by an MF
parameter set (~80 % on the MF 6.1 and MF 5.2 sample bases; see
``tests/tire/test_cv_translate.py``).

Scaling factors (``L*``) of the base tire are kept in both directions: the CVs
describe the scaled curves, the translation writes unscaled coefficients.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from sim.tire.cv_default_bounds import DEFAULT_BOUNDS

# ---------------------------------------------------------------------------- reference conditions
#: Second reference load as a multiple of FNOMIN (see the module docstring).
SECOND_LOAD_FACTOR: float = 0.5
#: Limit slip angle of the lateral "limit force" CV as a multiple of the α>0 peak slip
#: (always beyond the peak, so it measures the fall-off after the peak for any peak position).
ALPHA_LIMIT_FACTOR: float = 2.5
#: Slip ratio of the longitudinal "limit force" CV: locked wheel (brake side).
KAPPA_LIMIT: float = -1.0
#: Camber angle of the camber-change CVs [rad] = 3 deg.
GAMMA_REF: float = math.radians(3.0)
#: Half step of the camber aligning-torque secant stiffness [rad] = 1 deg.
GAMMA_MZ_STEP: float = math.radians(1.0)
#: Relative pressure step of the pressure-sensitivity CVs (+10 % of NOMPRES).
PRESSURE_STEP: float = 0.1
#: Slip angle of the residual-torque decay CV [rad] = 3 deg.
ALPHA_MZR_REF: float = math.radians(3.0)
#: Slip angle at which the loss of Fy under longitudinal slip is measured [rad] = 3 deg.
COMBINED_ALPHA: float = math.radians(3.0)
#: Slip-ratio magnitudes of the two Fy-loss CVs (each the mean of drive +k and brake -k).
COMBINED_KAPPAS: tuple[float, float] = (0.05, 0.15)
#: Slip angle of the κ-induced side force's value, camber and load CVs [rad].
INDUCED_ALPHA: float = 0.0
#: Drive slip of the κ-induced side force's slip-shape CV (constant-speed cornering).
KAPPA_DRIVE: float = 0.005
#: Slip angles of the κ-induced side force's slip-angle decay CV [rad] = 1 and 4 deg.
INDUCED_ALPHAS: tuple[float, float] = (math.radians(1.0), math.radians(4.0))
#: Half step of the κ-induced side force's camber secant [rad] = 1 deg.
INDUCED_GAMMA_STEP: float = math.radians(1.0)
#: Braking slip ratio at which the loss of Fx under slip angle is measured.
COMBINED_KAPPA: float = -0.05
#: Slip angles of the two Fx-loss CVs [rad] = 2 and 6 deg.
COMBINED_ALPHAS: tuple[float, float] = (math.radians(2.0), math.radians(6.0))
#: Speed multiple (of LONGVL) of the rolling-resistance speed CV.
SPEED_FACTOR: float = 2.0

#: Reference size of the catalogue's bounds ``lb``/``ub``: the nominal load [N] and unloaded
#: radius [m] of the MF 6.1 sample they were first set around (ADR 0018).
FNOMIN_REF: float = 6752.0
R0_REF: float = 0.393581

ALL_VERSIONS: tuple[str, ...] = ("5.2", "6.1", "6.2")
MF6_VERSIONS: tuple[str, ...] = ("6.1", "6.2")

GROUPS: tuple[str, ...] = (
    "lateral",
    "longitudinal",
    "aligning",
    "camber",
    "load",
    "pressure",
    "combined",
    "vertical",
    "relaxation",
    "rolling",
)

_DEG = math.pi / 180.0
_INF = math.inf


@dataclass(frozen=True)
class CharacteristicValue:
    """One characteristic value: definition, units, default bounds and MF mapping.

    Attributes
    ----------
    name:
        Stable snake_case identifier (used by the API and CLI).
    symbol:
        Typographic symbol, e.g. ``"K_yα"``.
    unit:
        SI unit of the stored value (``"-"`` for dimensionless).
    group:
        One of :data:`GROUPS`.
    description:
        What it is and where (load, slip, camber) it is defined.
    lb, ub:
        Default GA bounds in ``unit`` for a tire of the reference size (:data:`FNOMIN_REF`,
        :data:`R0_REF`); :meth:`bounds_for` scales them to another tire (``scale``).
    display_unit, display_factor:
        Unit for the user interface (``unit`` unless set) and the factor
        ``display = value * factor`` (e.g. N/rad -> N/deg: ``pi/180``).
    physical_lb, physical_ub:
        Limits no meaningful value can exceed; GA bounds must lie inside.
    mf_parameters:
        MF coefficients this CV drives for MF 6.1/6.2.
    mf_parameters_52:
        The same for MF 5.2 when they differ (``None``: same as 6.x).
    versions:
        MF versions in which the CV can be realised.
    scale:
        How the default bounds follow the tire's size (:data:`SIZE_SCALING`): ``""``
        dimensionless (the same for every tire), ``"load"`` ∝ FNOMIN (forces, stiffnesses
        per radian), ``"radius"`` ∝ R0 (lengths), ``"moment"`` ∝ FNOMIN·R0, ``"vertical"``
        ∝ FNOMIN/R0 (vertical stiffness).
    """

    name: str
    symbol: str
    unit: str
    group: str
    description: str
    lb: float
    ub: float
    display_unit: str = "-"
    display_factor: float = 1.0
    physical_lb: float = -_INF
    physical_ub: float = _INF
    mf_parameters: tuple[str, ...] = ()
    mf_parameters_52: tuple[str, ...] | None = None
    versions: tuple[str, ...] = ALL_VERSIONS
    scale: str = ""

    def size_factor(self, fnomin: float, unloaded_radius: float) -> float:
        """Factor taking this CV's reference-size bounds to a tire of ``fnomin`` [N] and
        ``unloaded_radius`` [m] (:data:`SIZE_SCALING`; 1 for a dimensionless CV)."""
        fz, r0 = fnomin / FNOMIN_REF, unloaded_radius / R0_REF
        return {"": 1.0, "load": fz, "radius": r0, "moment": fz * r0,
                "vertical": fz / r0}[self.scale]  # fmt: skip

    def bounds_for(self, fnomin: float, unloaded_radius: float) -> tuple[float, float]:
        """Default ``(lb, ub)`` [unit] for a tire of that nominal load and radius."""
        f = self.size_factor(fnomin, unloaded_radius)
        return self.lb * f, self.ub * f

    def parameters(self, version: str) -> tuple[str, ...]:
        """MF coefficients driven by this CV in ``version``."""
        if version == "5.2" and self.mf_parameters_52 is not None:
            return self.mf_parameters_52
        return self.mf_parameters

    def realisable(self, version: str) -> bool:
        """True if an MF ``version`` parameter set can realise this CV."""
        return version in self.versions

    def to_display(self, value: float | np.ndarray) -> float | np.ndarray:
        """SI value -> display unit."""
        return value * self.display_factor

    def from_display(self, value: float | np.ndarray) -> float | np.ndarray:
        """Display-unit value -> SI."""
        return value / self.display_factor


def _cv(
    name: str,
    symbol: str,
    unit: str,
    group: str,
    description: str,
    lb: float,
    ub: float,
    *,
    display: tuple[str, float] | None = None,
    phys: tuple[float, float] = (-_INF, _INF),
    mf: Sequence[str] = (),
    mf52: Sequence[str] | None = None,
    versions: tuple[str, ...] = ALL_VERSIONS,
) -> CharacteristicValue:
    du, df = display if display is not None else (unit, 1.0)
    return CharacteristicValue(
        name=name,
        symbol=symbol,
        unit=unit,
        group=group,
        description=description,
        lb=float(lb),
        ub=float(ub),
        display_unit=du,
        display_factor=float(df),
        physical_lb=float(phys[0]),
        physical_ub=float(phys[1]),
        mf_parameters=tuple(mf),
        mf_parameters_52=None if mf52 is None else tuple(mf52),
        versions=versions,
    )


_NDEG = ("N/deg", _DEG)
_DEGD = ("deg", 1.0 / _DEG)
_MM = ("mm", 1000.0)
_PCT = ("%", 100.0)

#: The catalogue, in the order the translation processes the groups.
CATALOGUE: tuple[CharacteristicValue, ...] = (
    # ------------------------------------------------------------------ lateral force, FNOMIN
    _cv(
        "ky_nom",
        "K_yα",
        "N/rad",
        "lateral",
        "Cornering stiffness |Kya| = |By Cy Dy| at FNOMIN (the Kya that evaluate reports), "
        "alpha = 0 operating point.",
        57296.0,
        160428.0,
        display=_NDEG,
        phys=(0.0, 1e7),
        mf=("PKY1",),
    ),
    _cv(
        "mu_y_nom",
        "μ_y,max",
        "-",
        "lateral",
        "Peak lateral friction max|Fy(alpha)|/Fz at FNOMIN (the larger of the two peaks; "
        "= (Dy + |SVy|)/Fz).",
        0.8,
        1.3,
        phys=(0.0, 5.0),
        mf=("PDY1",),
    ),
    _cv(
        "alpha_peak_norm",
        "α_peak K_yα/(μ_y F_z)",
        "-",
        "lateral",
        "Slip angle of the Fy peak at FNOMIN (mean of the alpha>0 and alpha<0 peak slip "
        "magnitudes) in units of the linear-range slip mu_y_nom FNOMIN / ky_nom (= K x_m / D of "
        "notes §1.2; a curve shape measure independent of stiffness and friction level).",
        1.8,
        3.0,
        phys=(0.0, 50.0),
        mf=("PEY1",),
    ),
    _cv(
        "alpha_peak_asym_nom",
        "Δα_peak",
        "-",
        "lateral",
        "Asymmetry of the peak slip angles at FNOMIN: (a- - a+)/(a- + a+), a+/a- = peak "
        "slip magnitude on the alpha>0/alpha<0 branch.",
        -0.08,
        0.08,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PEY3",),
    ),
    _cv(
        "fy_peak_asym_nom",
        "ΔF_y,max",
        "-",
        "lateral",
        "Asymmetry of the two Fy peaks at FNOMIN: (|F+| - |F-|)/(|F+| + |F-|) with F+/F- the "
        "extremum on the alpha>0/alpha<0 branch (= sign(Kya) SVy/Dy, vertical shift).",
        -0.02,
        0.02,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PVY1",),
    ),
    _cv(
        "fy_limit_ratio_nom",
        "F_y(2.5α_peak)/F_y,peak",
        "-",
        "lateral",
        "Lateral force at the limit slip angle 2.5 x the alpha>0 peak slip relative to the "
        "alpha>0 peak, at FNOMIN (fall-off after the peak; shape factor Cy, which has no load "
        "dependence in MF).",
        0.90,
        0.98,
        display=_PCT,
        phys=(0.0, 1.0),
        mf=("PCY1",),
    ),
    _cv(
        "fy_offset_nom",
        "F_y(α=0)",
        "N",
        "lateral",
        "Lateral force at zero slip angle at FNOMIN (ply-steer + conicity offset, signed, "
        "ISO-W). The residual slip angle alpha(Fy=0) ~ -Fy(0)/Kya follows from it.",
        -200.0,
        200.0,
        phys=(-1e5, 1e5),
        mf=("PHY1",),
    ),
    # ------------------------------------------------------------------ longitudinal force, FNOMIN
    _cv(
        "kx_nom",
        "K_xκ",
        "N",
        "longitudinal",
        "Longitudinal slip stiffness Kxk = Bx Cx Dx at FNOMIN (per unit slip ratio).",
        120000.0,
        300000.0,
        phys=(0.0, 1e8),
        mf=("PKX1",),
    ),
    _cv(
        "mu_x_nom",
        "μ_x,max",
        "-",
        "longitudinal",
        "Peak longitudinal friction max|Fx(kappa)|/Fz at FNOMIN (larger of the drive and "
        "brake peaks; = (Dx + |SVx|)/Fz).",
        0.9,
        1.4,
        phys=(0.0, 5.0),
        mf=("PDX1",),
    ),
    _cv(
        "kappa_peak_norm",
        "κ_peak K_xκ/(μ_x F_z)",
        "-",
        "longitudinal",
        "Slip ratio of the Fx peak at FNOMIN (mean of the drive and brake peak slip magnitudes) "
        "in units of mu_x_nom FNOMIN / kx_nom.",
        1.8,
        3.0,
        phys=(0.0, 50.0),
        mf=("PEX1",),
    ),
    _cv(
        "kappa_peak_asym_nom",
        "Δκ_peak",
        "-",
        "longitudinal",
        "Drive/brake asymmetry of the peak slip at FNOMIN: (k_brake - k_drive)/(k_brake + "
        "k_drive).",
        -0.05,
        0.15,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PEX4",),
    ),
    _cv(
        "fx_peak_asym_nom",
        "ΔF_x,max",
        "-",
        "longitudinal",
        "Drive/brake asymmetry of the Fx peaks at FNOMIN: (|F_drive| - |F_brake|)/(|F_drive| + "
        "|F_brake|) (= SVx/Dx, vertical shift).",
        -0.03,
        0.08,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PVX1",),
    ),
    _cv(
        "fx_limit_ratio_nom",
        "F_x(κ=-1)/F_x,peak",
        "-",
        "longitudinal",
        "Locked-wheel braking force Fx(kappa = -1) relative to the brake-side peak, at FNOMIN "
        "(sliding/peak friction; shape factor Cx).",
        0.78,
        0.95,
        display=_PCT,
        phys=(0.0, 1.0),
        mf=("PCX1",),
    ),
    _cv(
        "fx_offset_nom",
        "F_x(κ=0)",
        "N",
        "longitudinal",
        "Longitudinal force at zero slip ratio at FNOMIN (signed; horizontal shift SHx).",
        -150.0,
        150.0,
        phys=(-1e5, 1e5),
        mf=("PHX1",),
    ),
    # ------------------------------------------------------------------ aligning torque, FNOMIN
    _cv(
        "trail_nom",
        "t_0",
        "m",
        "aligning",
        "Pneumatic trail t at alpha = 0, FNOMIN (evaluate's t; aligning stiffness ~ t0 Kya).",
        0.020,
        0.045,
        display=_MM,
        phys=(0.0, 0.5),
        mf=("QDZ1",),
    ),
    _cv(
        "alpha_mz_zero_nom",
        "α_Mz=0 K_yα/(μ_y F_z)",
        "-",
        "aligning",
        "Slip angle where Mz changes sign (first zero beyond its peak; mean of the alpha>0 and "
        "alpha<0 branch magnitudes z+, z-) in units of the brush-model slip a_lin = "
        "mu_y_nom FNOMIN / ky_nom (full sliding of a brush tire at 3 a_lin), FNOMIN.",
        2.0,
        3.0,
        phys=(0.0, 50.0),
        mf=("QEZ1",),
    ),
    _cv(
        "alpha_mz_zero_asym",
        "Δα_Mz=0",
        "-",
        "aligning",
        "Asymmetry of the Mz sign changes about the trail maximum a_t: ((z- + a_t) - (z+ - a_t))"
        "/(z+ + z-), FNOMIN (curvature asymmetry QEZ4; the shift SHt is alpha_trail_max_nom).",
        0.0,
        0.12,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("QEZ4",),
    ),
    _cv(
        "alpha_mz_peak_ratio",
        "α_Mz,max K_yα/(μ_y F_z)",
        "-",
        "aligning",
        "Slip angle of the Mz peak on the alpha>0 branch in units of a_lin = mu_y_nom FNOMIN / "
        "ky_nom (brush model: 0.75), FNOMIN.",
        0.6,
        0.85,
        phys=(0.0, 50.0),
        mf=("QBZ1",),
    ),
    _cv(
        "alpha_trail_max_nom",
        "α_t,max",
        "rad",
        "aligning",
        "Slip angle at which the pneumatic trail t(alpha) is largest, FNOMIN (the trail's "
        "horizontal shift, ~ -SHt; it sets the left/right asymmetry of the Mz peaks).",
        -0.5 * _DEG,
        0.5 * _DEG,
        display=_DEGD,
        phys=(-0.3, 0.3),
        mf=("QHZ1",),
    ),
    _cv(
        "trail_reversal_nom",
        "t_∞/D_t",
        "-",
        "aligning",
        "Reversal of the pneumatic trail beyond the Mz sign change: large-slip limit of the "
        "normalised trail t/(Dt cos alpha') = cos(pi Ct/2) (MF trail shape factor QCZ1 in "
        "(1, 2]; eq. 4.E33). With trail_nom and the peak/sign-change slips it sets the peak "
        "aligning torque.",
        -0.70,
        -0.10,
        display=_PCT,
        phys=(-1.0, 0.0),
        mf=("QCZ1",),
    ),
    _cv(
        "mz_residual_nom",
        "M_zr(α=0)",
        "N*m",
        "aligning",
        "Residual aligning torque Mzr at alpha = 0, FNOMIN (signed; conicity/ply-steer torque).",
        -10.0,
        10.0,
        phys=(-1e4, 1e4),
        mf=("QDZ6",),
    ),
    _cv(
        "mzr_decay_nom",
        "M_zr(3°)/M_zr(0)",
        "-",
        "aligning",
        "Residual torque at alpha = ALPHA_MZR_REF = 3 deg relative to alpha = 0 (shape of Mzr: "
        "cos(alpha) cos(atan(Br alpha_r)) ratio; defined also when Mzr = 0), FNOMIN.",
        0.40,
        0.95,
        display=_PCT,
        phys=(0.0, 1.0),
        mf=("QBZ9",),
    ),
    _cv(
        "mz_fx_lever_nom",
        "s(α=0)",
        "m",
        "aligning",
        "Lever arm s of Fx in Mz = -t Fy + Mzr + s Fx at alpha = 0, FNOMIN (signed).",
        -0.03,
        0.03,
        display=_MM,
        phys=(-1.0, 1.0),
        mf=("SSZ1",),
    ),
    # ------------------------------------------------------------------ camber, FNOMIN
    _cv(
        "camber_stiffness_nom",
        "K_yγ",
        "N/rad",
        "camber",
        "Camber stiffness |dFy/dgamma| at alpha = gamma = 0, FNOMIN, linearised as in the MF: "
        "6.x Kyg0 = Fz (PKY6 + PKY7 dfz) LKYC (eq. 4.E30); 5.2 LKYC (PHY3 Kya + Fz (PVY3 + "
        "PVY4 dfz) LMUY). The sign is taken from the base tire.",
        2000.0,
        12000.0,
        display=_NDEG,
        phys=(0.0, 1e6),
        mf=("PKY6",),
        mf52=("PHY3",),
    ),
    _cv(
        "mu_y_camber_change",
        "Δμ_y(γ)",
        "-",
        "camber",
        "Relative change of the lateral friction coefficient muy at gamma = GAMMA_REF = 3 deg, "
        "FNOMIN: muy(3 deg)/muy(0) - 1 = -PDY3 gamma^2.",
        -0.04,
        0.02,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PDY3",),
    ),
    _cv(
        "ky_camber_change",
        "ΔK_yα(γ)",
        "-",
        "camber",
        "Relative change of the cornering stiffness at gamma = 3 deg, FNOMIN: Kya(3 deg)/Kya(0) "
        "- 1.",
        -0.10,
        0.02,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PKY3",),
    ),
    _cv(
        "camber_mz_stiffness",
        "K_zγ",
        "N*m/rad",
        "camber",
        "Camber aligning-torque stiffness: secant (Mz(gamma=+1 deg) - Mz(gamma=-1 deg))/(2 deg) "
        "at alpha = 0, FNOMIN (signed).",
        -3000.0,
        500.0,
        display=("N*m/deg", _DEG),
        phys=(-1e6, 1e6),
        mf=("QDZ8",),
    ),
    _cv(
        "camber_thrust_peak_share",
        "S_Vyγ/(K_yγ γ)",
        "-",
        "camber",
        "Share of the camber thrust that is a vertical shift of the Fy curve at FNOMIN: it "
        "stays at the friction limit, the rest (a horizontal shift) fades with slip; to first "
        "order the camber change of the Fy peak over the camber change of Fy(alpha=0). Not "
        "selected, the base's PVY3 is kept.",
        0.0,
        0.5,
        display=_PCT,
        phys=(-5.0, 5.0),
        mf=("PVY3",),
    ),
    _cv(
        "alpha_peak_asym_camber",
        "Δα_peak,γ",
        "-",
        "camber",
        "Camber change of the Fy peak-slip asymmetry at FNOMIN: (a- - a+)/(a- + a+) at gamma = "
        "GAMMA_REF = 3 deg minus at gamma = 0 (a+/a-: peak slip magnitudes on the alpha>0/"
        "alpha<0 branch); the camber term of the curvature's asymmetry. Not selected, the "
        "base's PEY4 is kept.",
        0.0,
        0.2,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PEY4",),
    ),
    # ------------------------------------------------------------------ vertical-load sensitivities
    _cv(
        "ky_load_ratio",
        "K_yα(F_z2)/K_yα",
        "-",
        "load",
        "Cornering stiffness at 0.5 FNOMIN relative to FNOMIN (0.5 = linear in load).",
        0.52,
        0.70,
        phys=(0.0, 4.0),
        mf=("PKY2",),
    ),
    _cv(
        "mu_y_load_ratio",
        "μ_y(F_z2)/μ_y",
        "-",
        "load",
        "Peak lateral friction max|Fy|/Fz at 0.5 FNOMIN relative to FNOMIN.",
        0.98,
        1.15,
        phys=(0.0, 5.0),
        mf=("PDY2",),
    ),
    _cv(
        "alpha_peak_load_ratio",
        "α_peak(F_z2)/α_peak",
        "-",
        "load",
        "Mean Fy peak slip angle at 0.5 FNOMIN relative to FNOMIN.",
        0.85,
        1.05,
        phys=(0.0, 5.0),
        mf=("PEY2",),
    ),
    _cv(
        "kx_load_ratio",
        "K_xκ(F_z2)/K_xκ",
        "-",
        "load",
        "Longitudinal slip stiffness at 0.5 FNOMIN relative to FNOMIN.",
        0.40,
        0.65,
        phys=(0.0, 4.0),
        mf=("PKX2",),
    ),
    _cv(
        "mu_x_load_ratio",
        "μ_x(F_z2)/μ_x",
        "-",
        "load",
        "Peak longitudinal friction max|Fx|/Fz at 0.5 FNOMIN relative to FNOMIN.",
        0.98,
        1.15,
        phys=(0.0, 5.0),
        mf=("PDX2",),
    ),
    _cv(
        "fx_peak_asym_load",
        "ΔF_x,max(F_z2) − ΔF_x,max",
        "-",
        "load",
        "Load change of the drive/brake peak asymmetry: fx_peak_asym_nom's definition at "
        "0.5 FNOMIN minus its value at FNOMIN (load dependence of the vertical shift SVx; "
        "under braking the front wheels gain and the rear lose load).",
        -0.03,
        0.03,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PVX2",),
    ),
    _cv(
        "fy_peak_asym_load",
        "ΔF_y,max(F_z2) − ΔF_y,max",
        "-",
        "load",
        "Load change of the Fy peak asymmetry: fy_peak_asym_nom's definition at 0.5 FNOMIN "
        "minus its value at FNOMIN (load dependence of the vertical shift SVy; the outer and "
        "inner wheels of a turn carry different loads). Not selected, the base's PVY2 is kept.",
        -0.02,
        0.02,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PVY2",),
    ),
    _cv(
        "fy_offset_load",
        "F_y(α=0, F_z2)/F_z2 − F_y(α=0)/F_z",
        "-",
        "load",
        "Load change of the zero-slip lateral force per unit load: Fy(alpha=0)/Fz at 0.5 "
        "FNOMIN minus at FNOMIN (load dependence of the horizontal shift SHy: ply steer and "
        "conicity that change with load). Not selected, the base's PHY2 is kept.",
        -0.02,
        0.02,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("PHY2",),
    ),
    _cv(
        "kappa_peak_load_ratio",
        "κ_peak(F_z2)/κ_peak",
        "-",
        "load",
        "Mean Fx peak slip ratio at 0.5 FNOMIN relative to FNOMIN.",
        0.90,
        1.20,
        phys=(0.0, 5.0),
        mf=("PEX2",),
    ),
    _cv(
        "trail_load_ratio",
        "t_0(F_z2)/t_0",
        "-",
        "load",
        "Pneumatic trail at alpha = 0 at 0.5 FNOMIN relative to FNOMIN.",
        0.40,
        0.80,
        phys=(0.0, 5.0),
        mf=("QDZ2",),
    ),
    _cv(
        "alpha_mz_peak_load_ratio",
        "α_Mz,max(F_z2)/α_Mz,max",
        "-",
        "load",
        "Slip angle of the Mz peak on the alpha>0 branch at 0.5 FNOMIN relative to FNOMIN "
        "(the load change of the trail's stiffness factor). Not selected, the base's QBZ2 is "
        "kept.",
        0.75,
        1.05,
        phys=(0.0, 5.0),
        mf=("QBZ2",),
    ),
    _cv(
        "camber_stiffness_load_ratio",
        "K_yγ(F_z2)/K_yγ",
        "-",
        "load",
        "Camber stiffness (as camber_stiffness_nom) at 0.5 FNOMIN relative to FNOMIN.",
        0.35,
        0.75,
        phys=(-5.0, 5.0),
        mf=("PKY7",),
        mf52=("PVY4",),
    ),
    # ------------------------------------------------------------------ inflation pressure (MF 6.x)
    _cv(
        "ky_pressure_change",
        "ΔK_yα(p)",
        "-",
        "pressure",
        "Relative change of the cornering stiffness at FNOMIN for +10 % inflation pressure.",
        -0.10,
        0.10,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PPY1",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "mu_y_pressure_change",
        "Δμ_y(p)",
        "-",
        "pressure",
        "Relative change of the peak lateral force max|Fy| at FNOMIN for +10 % pressure.",
        -0.05,
        0.05,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PPY3",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "kx_pressure_change",
        "ΔK_xκ(p)",
        "-",
        "pressure",
        "Relative change of the slip stiffness at FNOMIN for +10 % pressure.",
        -0.15,
        0.10,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PPX1",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "mu_x_pressure_change",
        "Δμ_x(p)",
        "-",
        "pressure",
        "Relative change of the peak longitudinal force max|Fx| at FNOMIN for +10 % pressure.",
        -0.05,
        0.05,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PPX3",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "cz_pressure_change",
        "ΔC_z(p)",
        "-",
        "pressure",
        "Relative change of the vertical tangent stiffness at FNOMIN for +10 % pressure.",
        0.0,
        0.12,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PFZ1",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "trail_pressure_change",
        "Δt_0(p)",
        "-",
        "pressure",
        "Relative change of the pneumatic trail at alpha = 0, FNOMIN, for +10 % pressure.",
        -0.10,
        0.02,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("PPZ1",),
        versions=MF6_VERSIONS,
    ),
    _cv(
        "c_rr_pressure_change",
        "Δf_r(p)",
        "-",
        "pressure",
        "Relative change of the rolling-resistance coefficient at FNOMIN for +10 % pressure.",
        -0.08,
        0.0,
        display=_PCT,
        phys=(-1.0, 2.0),
        mf=("QSY8",),
        versions=MF6_VERSIONS,
    ),
    # ------------------------------------------------------------------ combined slip, FNOMIN
    _cv(
        "fy_kappa_loss_1",
        "1-F_y(±κ1)/F_y",
        "-",
        "combined",
        "Loss of lateral force at alpha = 3 deg under slip ratio 0.05, mean of drive and brake: "
        "1 - (Fy(3 deg, +0.05) + Fy(3 deg, -0.05))/(2 Fy(3 deg, 0)), FNOMIN (the kappa-induced "
        "side force, odd in kappa, cancels).",
        0.06,
        0.18,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("RBY1", "RCY1"),
    ),
    _cv(
        "fy_kappa_loss_2",
        "1-F_y(±κ2)/F_y",
        "-",
        "combined",
        "Loss of lateral force at alpha = 3 deg under slip ratio 0.15 (mean of drive and brake), "
        "FNOMIN.",
        0.25,
        0.50,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("RBY1", "RCY1"),
    ),
    _cv(
        "fy_kappa_induced",
        "ΔF_y(κ)",
        "N",
        "combined",
        "kappa-induced lateral force at alpha = 0: (Fy(0, +0.15) - Fy(0, -0.15))/2, camber 0, "
        "FNOMIN (signed; the side force of straight braking or driving; MF S_Vyk).",
        -300.0,
        300.0,
        phys=(-1e5, 1e5),
        mf=("RVY1",),
    ),
    _cv(
        "fy_kappa_induced_camber",
        "∂ΔF_y(κ)/∂γ",
        "N/rad",
        "combined",
        "Camber sensitivity of the kappa-induced lateral force: the secant of "
        "(Fy(0, +0.15) - Fy(0, -0.15))/2 over camber -1 .. +1 deg, FNOMIN (MF S_Vyk "
        "through RVY3).",
        -12000.0,
        12000.0,
        display=_NDEG,
        phys=(-1e7, 1e7),
        mf=("RVY3",),
    ),
    _cv(
        "fy_kappa_induced_load",
        "Δ(ΔF_y(κ)/F_z)",
        "-",
        "combined",
        "Load change of the kappa-induced lateral force per unit load: "
        "ΔFy(κ)/Fz at 0.5 FNOMIN minus at FNOMIN (alpha = 0, kappa = ±0.15, camber 0; "
        "MF S_Vyk through RVY2).",
        -0.03,
        0.03,
        display=_PCT,
        phys=(-10.0, 10.0),
        mf=("RVY2",),
    ),
    _cv(
        "kappa_induced_slip_ratio",
        "S_Vyκ(κ_d)/S_Vyκ(κ2)",
        "-",
        "combined",
        "Slip shape of the kappa-induced lateral force: its value at drive slip 0.005 over its "
        "value at 0.15 (1/30: linear in kappa, 1: saturated by 0.5 % slip; MF "
        "sin(RVY5 atan(RVY6 kappa)) with the base's RVY5).",
        0.1,
        0.9,
        display=_PCT,
        phys=(0.005 / 0.15, 1.0),
        mf=("RVY6",),
    ),
    _cv(
        "kappa_induced_alpha_ratio",
        "S_Vyκ(α2)/S_Vyκ(α1)",
        "-",
        "combined",
        "Decay of the kappa-induced lateral force with slip angle: its value at 4 deg over its "
        "value at 1 deg (1: no decay, 1/4: the fastest; MF cos(atan(RVY4 alpha))).",
        0.3,
        0.9,
        display=_PCT,
        phys=(0.25, 1.0),
        mf=("RVY4",),
    ),
    _cv(
        "fx_alpha_loss_1",
        "1-F_x(α1)/F_x",
        "-",
        "combined",
        "Loss of braking force at kappa = -0.05 under slip angle 2 deg: "
        "1 - Fx(-0.05, 2 deg)/Fx(-0.05, 0), FNOMIN.",
        0.06,
        0.16,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("RBX1", "RCX1"),
    ),
    _cv(
        "fx_alpha_loss_2",
        "1-F_x(α2)/F_x",
        "-",
        "combined",
        "Loss of braking force at kappa = -0.05 under slip angle 6 deg, FNOMIN.",
        0.30,
        0.55,
        display=_PCT,
        phys=(-1.0, 1.0),
        mf=("RBX1", "RCX1"),
    ),
    # ------------------------------------------------------------------ vertical stiffness
    _cv(
        "cz_nom",
        "C_z",
        "N/m",
        "vertical",
        "Vertical tangent stiffness dFz/drho at FNOMIN (static, no forces, NOMPRES); equals "
        "VERTICAL_STIFFNESS (notes §1.9). evaluate's Cz is the secant Fz/rho at speed.",
        150000.0,
        350000.0,
        display=("N/mm", 1e-3),
        phys=(0.0, 1e8),
        mf=("VERTICAL_STIFFNESS",),
    ),
    _cv(
        "cz_progressivity",
        "C_z/C_z(F_z2)",
        "-",
        "vertical",
        "Progressivity: tangent stiffness at FNOMIN over that at 0.5 FNOMIN (1 = linear, at "
        "most sqrt(2)).",
        1.0,
        1.15,
        phys=(0.5, math.sqrt(2.0)),
        mf=("Q_FZ2",),
    ),
    # ------------------------------------------------------------------ relaxation lengths
    _cv(
        "sigma_y_nom",
        "σ_α",
        "m",
        "relaxation",
        "Lateral relaxation length at FNOMIN (6.x: |Kya|/Cy; 5.2: PTY formula).",
        0.25,
        0.65,
        display=_MM,
        phys=(1e-3, 5.0),
        mf=("LATERAL_STIFFNESS",),
        mf52=("PTY1",),
    ),
    _cv(
        "sigma_y_load_ratio",
        "σ_α(F_z2)/σ_α",
        "-",
        "relaxation",
        "Lateral relaxation length at 0.5 FNOMIN relative to FNOMIN (5.2: in (0.5, 2)).",
        0.55,
        0.90,
        phys=(0.0, 5.0),
        mf=("PCFY1",),
        mf52=("PTY2",),
    ),
    _cv(
        "sigma_x_nom",
        "σ_κ",
        "m",
        "relaxation",
        "Longitudinal relaxation length at FNOMIN (6.x: Kxk/Cx; 5.2: PTX formula).",
        0.15,
        0.60,
        display=_MM,
        phys=(1e-3, 5.0),
        mf=("LONGITUDINAL_STIFFNESS",),
        mf52=("PTX1",),
    ),
    _cv(
        "sigma_x_load_ratio",
        "σ_κ(F_z2)/σ_κ",
        "-",
        "relaxation",
        "Longitudinal relaxation length at 0.5 FNOMIN relative to FNOMIN.",
        0.35,
        0.90,
        phys=(0.0, 5.0),
        mf=("PCFX1",),
        mf52=("PTX2",),
    ),
    # ------------------------------------------------------------------ rolling resistance
    _cv(
        "c_rr_nom",
        "f_r",
        "-",
        "rolling",
        "Rolling-resistance coefficient -My/(Fz R0) at FNOMIN, Vx = LONGVL, free rolling.",
        0.006,
        0.015,
        display=("‰", 1000.0),
        phys=(0.0, 0.2),
        mf=("QSY1",),
    ),
    _cv(
        "c_rr_speed_ratio",
        "f_r(2V_0)/f_r",
        "-",
        "rolling",
        "Rolling-resistance coefficient at 2 LONGVL relative to LONGVL (speed dependence).",
        1.0,
        1.3,
        phys=(0.0, 10.0),
        mf=("QSY3",),
    ),
    _cv(
        "c_rr_load_ratio",
        "f_r(F_z2)/f_r",
        "-",
        "rolling",
        "Rolling-resistance coefficient at 0.5 FNOMIN relative to FNOMIN (MF 6.x: QSY7; in "
        "MF 5.2 My is proportional to Fz).",
        0.95,
        1.15,
        phys=(0.0, 10.0),
        mf=("QSY7",),
        versions=MF6_VERSIONS,
    ),
)

#: How the bounds of the dimensional CVs follow the tire (``CharacteristicValue.scale``):
#: a force or a stiffness per radian (or per unit slip) grows with the load the tire is
#: built for, a length with its radius (relaxation lengths ~ 0.5-1.5 R0, pneumatic trail
#: ~ a quarter of the contact length, itself ~ √(R0·deflection)), a moment with both, the
#: vertical stiffness with load over radius (nominal deflection ∝ R0). Brush-model scaling,
#: Pacejka, Tire and Vehicle Dynamics, 3rd ed., §3.2 (K_yα ∝ c_p a², a ∝ √(R0 Fz/c_z)).
SIZE_SCALING: dict[str, str] = {
    "ky_nom": "load", "fy_offset_nom": "load", "kx_nom": "load", "fx_offset_nom": "load",
    "trail_nom": "radius", "mz_residual_nom": "moment", "mz_fx_lever_nom": "radius",
    "camber_stiffness_nom": "load", "camber_mz_stiffness": "moment",
    "fy_kappa_induced": "load", "fy_kappa_induced_camber": "load", "cz_nom": "vertical",
    "sigma_y_nom": "radius", "sigma_x_nom": "radius",
}  # fmt: skip
#: The bounds first set around the MF 6.1 sample (the literals above): the starting hull of
#: ``benchmarks/fit_cv_bounds.py``.
PREVIOUS_BOUNDS: dict[str, tuple[float, float]] = {cv.name: (cv.lb, cv.ub) for cv in CATALOGUE}
#: The catalogue with each CV's size scaling and its default bounds fitted on the corpus's
#: tuning part (:mod:`sim.tire.cv_default_bounds`).
CATALOGUE = tuple(
    replace(cv, scale=SIZE_SCALING.get(cv.name, ""),
            lb=DEFAULT_BOUNDS.get(cv.name, (cv.lb, cv.ub))[0],
            ub=DEFAULT_BOUNDS.get(cv.name, (cv.lb, cv.ub))[1])
    for cv in CATALOGUE
)  # fmt: skip

_BY_NAME: dict[str, CharacteristicValue] = {cv.name: cv for cv in CATALOGUE}
if len(_BY_NAME) != len(CATALOGUE):  # pragma: no cover - guarded by tests
    raise RuntimeError("duplicate CV names in CATALOGUE")


def get_cv(name: str) -> CharacteristicValue:
    """The catalogue entry ``name``; ValueError naming it if unknown."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown characteristic value {name!r}") from None


def cv_names(version: str | None = None) -> tuple[str, ...]:
    """All CV names in catalogue order, or those realisable in MF ``version``."""
    return tuple(cv.name for cv in CATALOGUE if version is None or cv.realisable(version))


def tire_size(base: Mapping[str, float] | None) -> tuple[float, float]:
    """``(FNOMIN, UNLOADED_RADIUS)`` of a parameter mapping (an ``MFParameterBatch``'s values
    or a ``.tir``'s params: the first tire), or the reference size for ``None``."""
    if base is None:
        return FNOMIN_REF, R0_REF
    fz, r0 = (float(np.ravel(base[k])[0]) for k in ("FNOMIN", "UNLOADED_RADIUS"))
    return fz, r0


def default_bounds(
    names: Iterable[str] | None = None, base: Mapping[str, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Default ``(lb, ub)`` arrays (SI) for ``names`` (default: the whole catalogue), scaled to
    the size of the ``base`` tire's parameters (``FNOMIN``, ``UNLOADED_RADIUS``; ``None``: the
    reference size) by :data:`SIZE_SCALING`."""
    names = cv_names() if names is None else tuple(names)
    fz, r0 = tire_size(base)
    pairs = [get_cv(n).bounds_for(fz, r0) for n in names]
    return (np.array([p[0] for p in pairs], dtype=float),
            np.array([p[1] for p in pairs], dtype=float))  # fmt: skip


def validate_cv_selection(
    names: Sequence[str],
    lb: Sequence[float] | np.ndarray | None = None,
    ub: Sequence[float] | np.ndarray | None = None,
    version: str | None = None,
    base: Mapping[str, float] | None = None,
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Check a CV selection with bounds; return ``(names, lb, ub)`` as validated arrays.

    ``lb``/``ub`` default to the catalogue bounds scaled to the ``base`` tire's size
    (:func:`default_bounds`). Raises ValueError naming the
    offending CV for: an unknown or duplicated name, a CV not realisable in
    ``version`` (if given), non-finite bounds, ``lb >= ub``, or bounds outside
    the CV's physical limits.
    """
    names = tuple(names)
    if not names:
        raise ValueError("the CV selection is empty")
    seen: set[str] = set()
    for n in names:
        cv = get_cv(n)
        if n in seen:
            raise ValueError(f"characteristic value {n!r} is selected twice")
        seen.add(n)
        if version is not None and not cv.realisable(version):
            raise ValueError(
                f"characteristic value {n!r} is not realisable in MF {version} "
                f"(available in MF {', '.join(cv.versions)})"
            )
    dlb, dub = default_bounds(names, base)
    lo = dlb if lb is None else np.asarray(lb, dtype=float).reshape(-1)
    hi = dub if ub is None else np.asarray(ub, dtype=float).reshape(-1)
    if lo.shape != (len(names),) or hi.shape != (len(names),):
        raise ValueError(
            f"bounds must have one entry per CV ({len(names)}), got {lo.shape} and {hi.shape}"
        )
    for i, n in enumerate(names):
        cv = _BY_NAME[n]
        if not (np.isfinite(lo[i]) and np.isfinite(hi[i])):
            raise ValueError(f"bounds of {n!r} are not finite: lb={lo[i]}, ub={hi[i]}")
        if lo[i] >= hi[i]:
            raise ValueError(f"bounds of {n!r} are empty: lb={lo[i]} >= ub={hi[i]}")
        if lo[i] < cv.physical_lb or hi[i] > cv.physical_ub:
            raise ValueError(
                f"bounds of {n!r} [{lo[i]}, {hi[i]}] {cv.unit} leave its physical range "
                f"[{cv.physical_lb}, {cv.physical_ub}]"
            )
    return names, lo.copy(), hi.copy()
