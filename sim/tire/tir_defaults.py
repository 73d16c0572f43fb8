"""Tables behind :mod:`sim.tire.tir_io`: standard sections, defaults and physical dimensions.

Three tables live here, all keyed by the flat ``.tir`` / MFeval parameter name:

``STANDARD_SECTIONS`` / ``STANDARD_SECTION_OF``
    The TNO/Adams "TeimOrbit" section order and the section each known key belongs to.
    It is used to place filled defaults and optimiser-set parameters when a file is
    written, and to pick the value for ``params`` when a key occurs in two sections.

``MF_DEFAULTS``
    The value used for every parameter a ``.tir`` file lacks. The values are the
    built-in defaults of **MFeval 4.0.0** ``+mfeval/readTIR.m``
    (``mathworks/Simscape-Vehicle-Templates`` commit
    ``0a17f155c510f1143b9296e03068e82470c251b2``), because the golden reference data in
    ``/work/shared/reference`` was produced with exactly these values. The values were
    taken over as facts; no MFeval code is used. All values are SI (N, m, s, rad, kg,
    Pa).

    Filling rule: every numeric parameter that readTIR pre-declares is filled, except

    * the required keys ``FITTYP``, ``FNOMIN`` and ``UNLOADED_RADIUS`` (a file without
      them is rejected), and
    * the Adams/file control switches in ``ADAMS_CONTROL_DEFAULTS`` (``FILE_VERSION``,
      ``USE_MODE``, ``HMAX_LOCAL`` ...), which no tyre equation reads; writing them into
      a file would change how Adams runs it.

    The fill does not depend on FITTYP: an MF 6.1 file also gets ``PTX1`` = 0 and an
    MF 5.2 file also gets ``PPX1`` = 0, so parameter dicts of all versions have the same
    keys and can be batched. ``INFLPRES`` and ``NOMPRES`` are filled independently with
    220000 Pa each, as readTIR does (readTIR does *not* copy one into the other when only
    one is given). MFeval's ``MASS1`` (its name for the [INERTIA] mass) is ``MASS`` here.

``DIMENSIONS``
    The physical dimension of each dimensional key as exponents of the [UNITS] base
    quantities ``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``, ``TIME`` and ``PRESSURE``.
    A key that is not listed is dimensionless and never converted. Conventions:

    * The Magic Formula coefficients (``P*``, ``Q*``, ``R*``, ``S*``, ``L*`` families,
      including turn slip ``PDXP1`` ... ``QDRP1`` and the structural ``PCFX*``) are
      dimensionless by TNO convention: they are written for SI inputs (angles in rad,
      loads normalised by FNOMIN, lengths by R0) whatever [UNITS] says, so they are not
      converted. Exceptions are the few coefficients that carry a dimension in the MF 6.2
      vertical model: ``Q_FYS1..3`` are forces (N, per rad of camber; the angle part is
      treated like every other coefficient angle, i.e. not converted), ``Q_CAM1`` is
      1/m and ``Q_CAM2`` 1/m^2 (only their ratio enters, and converting both keeps it).
    * Pressures have their own base quantity ``PRESSURE``; a file whose [UNITS] has no
      ``PRESSURE`` entry is in Pa (TNO convention), independent of FORCE and LENGTH.
    * ``DAMP_RESIDUAL`` / ``DAMP_VLOW`` are damping "proportional to stiffness", i.e.
      seconds; ``FREQ_*`` are Hz (1/s); ``DAMP_LONG`` ... ``DAMP_WINDUP`` are ratios.
    * ``MC_CONTOUR_A/B`` and ``ELLIPS_SHIFT/LENGTH/HEIGHT/ORDER`` are relative (scaling)
      quantities; ``ELLIPS_MAX_STEP`` (road step height) is a length.

``UNIT_FACTORS`` gives, for each base quantity, the factor that converts one unit of
the named unit into SI (case-insensitive names, Adams spellings included).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Final

#: Source string recorded for every default taken from MFeval 4.0's readTIR.
MFEVAL_SOURCE: Final = "MFeval 4.0 readTIR default"

#: Keys a .tir file must contain; there is no meaningful default for them.
REQUIRED_KEYS: Final[tuple[str, ...]] = ("FITTYP", "FNOMIN", "UNLOADED_RADIUS")

#: Standard TeimOrbit section order (MF 6.1/6.2 layout), as written by the writer.
STANDARD_SECTIONS: Final[tuple[str, ...]] = (
    "MDI_HEADER",
    "UNITS",
    "MODEL",
    "DIMENSION",
    "OPERATING_CONDITIONS",
    "INERTIA",
    "VERTICAL",
    "STRUCTURAL",
    "CONTACT_PATCH",
    "INFLATION_PRESSURE_RANGE",
    "VERTICAL_FORCE_RANGE",
    "LONG_SLIP_RANGE",
    "SLIP_ANGLE_RANGE",
    "INCLINATION_ANGLE_RANGE",
    "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS",
    "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ROLLING_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
    "TURNSLIP_COEFFICIENTS",
)

#: Sections known to hold tables (``{col col}`` header and rows of numbers).
TABLE_SECTIONS: Final[frozenset[str]] = frozenset(
    {"SHAPE", "DEFLECTION_LOAD_CURVE", "BOTTOMING_CURVE"}
)

#: Base quantities of the [UNITS] section.
BASE_QUANTITIES: Final[tuple[str, ...]] = ("LENGTH", "FORCE", "ANGLE", "MASS", "TIME", "PRESSURE")

#: SI unit names the writer puts into [UNITS].
SI_UNIT_NAMES: Final[MappingProxyType[str, str]] = MappingProxyType(
    {
        "LENGTH": "meter",
        "FORCE": "newton",
        "ANGLE": "radians",
        "MASS": "kg",
        "TIME": "second",
        "PRESSURE": "pascal",
    }
)

_LBF = 4.4482216152605  # N per pound-force (exact by definition of lb and g_n)
_LBM = 0.45359237  # kg per pound-mass (exact)
_PSI = _LBF / 0.0254**2  # Pa per psi

#: ``quantity -> {unit name (lower case) -> SI value of one such unit}``.
UNIT_FACTORS: Final[MappingProxyType[str, MappingProxyType[str, float]]] = MappingProxyType(
    {
        "LENGTH": MappingProxyType(
            {
                **dict.fromkeys(("meter", "meters", "metre", "metres", "m"), 1.0),
                **dict.fromkeys(("millimeter", "millimeters", "millimetre", "mm"), 1e-3),
                **dict.fromkeys(("centimeter", "centimeters", "centimetre", "cm"), 1e-2),
                **dict.fromkeys(("kilometer", "kilometers", "kilometre", "km"), 1e3),
                **dict.fromkeys(("inch", "inches", "in"), 0.0254),
                **dict.fromkeys(("foot", "feet", "ft"), 0.3048),
                **dict.fromkeys(("mile", "miles"), 1609.344),
            }
        ),
        "FORCE": MappingProxyType(
            {
                **dict.fromkeys(("newton", "newtons", "n"), 1.0),
                **dict.fromkeys(("kilonewton", "kilo_newton", "kn"), 1e3),
                **dict.fromkeys(("millinewton", "mn"), 1e-3),
                **dict.fromkeys(("pound_force", "lbf", "pound"), _LBF),
                **dict.fromkeys(("kpound_force", "kip"), 1e3 * _LBF),
                **dict.fromkeys(("kilogram_force", "kgf"), 9.80665),
                **dict.fromkeys(("ounce_force", "ozf"), _LBF / 16.0),
                **dict.fromkeys(("dyne", "dyn"), 1e-5),
            }
        ),
        "ANGLE": MappingProxyType(
            {
                **dict.fromkeys(("radian", "radians", "rad"), 1.0),
                **dict.fromkeys(("degree", "degrees", "deg"), math.pi / 180.0),
            }
        ),
        "MASS": MappingProxyType(
            {
                **dict.fromkeys(("kg", "kilogram", "kilograms"), 1.0),
                **dict.fromkeys(("gram", "grams", "g"), 1e-3),
                **dict.fromkeys(("tonne", "tonnes", "megagram", "t"), 1e3),
                **dict.fromkeys(("pound_mass", "lbm"), _LBM),
                **dict.fromkeys(("kpound_mass",), 1e3 * _LBM),
                **dict.fromkeys(("ounce_mass", "ozm"), _LBM / 16.0),
                **dict.fromkeys(("slug", "slugs"), _LBF / 0.3048),
            }
        ),
        "TIME": MappingProxyType(
            {
                **dict.fromkeys(("second", "seconds", "sec", "s"), 1.0),
                **dict.fromkeys(("millisecond", "milliseconds", "msec", "ms"), 1e-3),
                **dict.fromkeys(("minute", "minutes", "min"), 60.0),
                **dict.fromkeys(("hour", "hours", "h"), 3600.0),
            }
        ),
        "PRESSURE": MappingProxyType(
            {
                **dict.fromkeys(("pascal", "pascals", "pa", "n/m2", "n/m^2"), 1.0),
                **dict.fromkeys(("kilopascal", "kpa"), 1e3),
                **dict.fromkeys(("megapascal", "mpa"), 1e6),
                **dict.fromkeys(("bar",), 1e5),
                **dict.fromkeys(("millibar", "mbar"), 1e2),
                **dict.fromkeys(("psi",), _PSI),
                **dict.fromkeys(("atm", "atmosphere"), 101325.0),
            }
        ),
    }
)


def _dim(**exponents: int) -> MappingProxyType[str, int]:
    return MappingProxyType(dict(exponents))


_L = _dim(LENGTH=1)
_F = _dim(FORCE=1)
_A = _dim(ANGLE=1)
_M = _dim(MASS=1)
_T = _dim(TIME=1)
_P = _dim(PRESSURE=1)
_SPEED = _dim(LENGTH=1, TIME=-1)
_STIFF = _dim(FORCE=1, LENGTH=-1)  # N/m
_DAMP = _dim(FORCE=1, TIME=1, LENGTH=-1)  # N s/m
_INERTIA = _dim(MASS=1, LENGTH=2)  # kg m^2
_HZ = _dim(TIME=-1)

#: ``key -> {base quantity: exponent}`` for every dimensional key (see module docstring).
DIMENSIONS: Final[MappingProxyType[str, MappingProxyType[str, int]]] = MappingProxyType(
    {
        # [MODEL]
        "LONGVL": _SPEED,
        "VXLOW": _SPEED,
        "ROAD_INCREMENT": _L,
        "HMAX_LOCAL": _T,
        "TIME_SWITCH_INTEG": _T,
        # [DIMENSION]
        "UNLOADED_RADIUS": _L,
        "WIDTH": _L,
        "RIM_RADIUS": _L,
        "RIM_WIDTH": _L,
        # [OPERATING_CONDITIONS] and [INFLATION_PRESSURE_RANGE]
        "INFLPRES": _P,
        "NOMPRES": _P,
        "PRESMIN": _P,
        "PRESMAX": _P,
        # [INERTIA]
        "MASS": _M,
        "IXX": _INERTIA,
        "IYY": _INERTIA,
        "BELT_MASS": _M,
        "BELT_IXX": _INERTIA,
        "BELT_IYY": _INERTIA,
        "GRAVITY": _dim(LENGTH=1, TIME=-2),
        "MBELT": _M,  # MF 5.2 belt mass, [ALIGNING_COEFFICIENTS]
        # [VERTICAL]
        "FNOMIN": _F,
        "VERTICAL_STIFFNESS": _STIFF,
        "VERTICAL_DAMPING": _DAMP,
        "BOTTOM_OFFST": _L,
        "BOTTOM_STIFF": _STIFF,
        "Q_CAM1": _dim(LENGTH=-1),
        "Q_CAM2": _dim(LENGTH=-2),
        "Q_FYS1": _F,
        "Q_FYS2": _F,
        "Q_FYS3": _F,
        # [STRUCTURAL]
        "LONGITUDINAL_STIFFNESS": _STIFF,
        "LATERAL_STIFFNESS": _STIFF,
        "YAW_STIFFNESS": _dim(FORCE=1, LENGTH=1, ANGLE=-1),  # N m/rad
        "FREQ_LONG": _HZ,
        "FREQ_LAT": _HZ,
        "FREQ_YAW": _HZ,
        "FREQ_WINDUP": _HZ,
        "DAMP_RESIDUAL": _T,
        "DAMP_VLOW": _T,
        # [CONTACT_PATCH]
        "ELLIPS_MAX_STEP": _L,
        # ranges
        "FZMIN": _F,
        "FZMAX": _F,
        "ALPMIN": _A,
        "ALPMAX": _A,
        "CAMMIN": _A,
        "CAMMAX": _A,
    }
)

#: Column dimensions of the known table sections (``{pen fz}`` tables); SHAPE is relative.
TABLE_COLUMN_DIMENSIONS: Final[MappingProxyType[str, MappingProxyType[str, int]]] = (
    MappingProxyType({"pen": _L, "fz": _F})
)


# --------------------------------------------------------------------------- defaults
def _words(text: str) -> list[str]:
    return text.split()


# (key, value, standard section). Values: MFeval 4.0 readTIR built-in defaults, SI.
_DEFAULT_ROWS: tuple[tuple[str, float, str], ...] = (
    # [MODEL]
    ("LONGVL", 16.7, "MODEL"),
    ("VXLOW", 1.0, "MODEL"),
    # [DIMENSION]
    ("WIDTH", 0.205, "DIMENSION"),
    ("ASPECT_RATIO", 0.6, "DIMENSION"),
    ("RIM_RADIUS", 0.1905, "DIMENSION"),
    ("RIM_WIDTH", 0.152, "DIMENSION"),
    # [OPERATING_CONDITIONS]
    ("INFLPRES", 220000.0, "OPERATING_CONDITIONS"),
    ("NOMPRES", 220000.0, "OPERATING_CONDITIONS"),
    # [INERTIA]
    ("MASS", 9.3, "INERTIA"),
    ("IXX", 0.391, "INERTIA"),
    ("IYY", 0.736, "INERTIA"),
    ("BELT_MASS", 7.0, "INERTIA"),
    ("BELT_IXX", 0.34, "INERTIA"),
    ("BELT_IYY", 0.6, "INERTIA"),
    ("GRAVITY", -9.81, "INERTIA"),
    # [VERTICAL]
    ("VERTICAL_STIFFNESS", 200000.0, "VERTICAL"),
    ("VERTICAL_DAMPING", 50.0, "VERTICAL"),
    ("MC_CONTOUR_A", 0.5, "VERTICAL"),
    ("MC_CONTOUR_B", 0.5, "VERTICAL"),
    ("BREFF", 8.4, "VERTICAL"),
    ("DREFF", 0.27, "VERTICAL"),
    ("FREFF", 0.07, "VERTICAL"),
    ("Q_RE0", 1.0, "VERTICAL"),
    ("Q_V1", 0.0, "VERTICAL"),
    ("Q_V2", 0.0, "VERTICAL"),
    ("Q_FZ2", 1.0e-4, "VERTICAL"),
    ("Q_FCX", 0.0, "VERTICAL"),
    ("Q_FCY", 0.0, "VERTICAL"),
    ("Q_CAM", 0.0, "VERTICAL"),
    ("PFZ1", 0.0, "VERTICAL"),
    ("Q_FCY2", 0.0, "VERTICAL"),
    ("Q_CAM1", 0.0, "VERTICAL"),
    ("Q_CAM2", 0.0, "VERTICAL"),
    ("Q_CAM3", 0.0, "VERTICAL"),
    ("Q_FYS1", 0.0, "VERTICAL"),
    ("Q_FYS2", 0.0, "VERTICAL"),
    ("Q_FYS3", 0.0, "VERTICAL"),
    ("BOTTOM_OFFST", 0.01, "VERTICAL"),
    ("BOTTOM_STIFF", 2000000.0, "VERTICAL"),
    # [STRUCTURAL]
    ("LONGITUDINAL_STIFFNESS", 300000.0, "STRUCTURAL"),
    ("LATERAL_STIFFNESS", 100000.0, "STRUCTURAL"),
    ("YAW_STIFFNESS", 5000.0, "STRUCTURAL"),
    ("FREQ_LONG", 80.0, "STRUCTURAL"),
    ("FREQ_LAT", 40.0, "STRUCTURAL"),
    ("FREQ_YAW", 50.0, "STRUCTURAL"),
    ("FREQ_WINDUP", 70.0, "STRUCTURAL"),
    ("DAMP_LONG", 0.04, "STRUCTURAL"),
    ("DAMP_LAT", 0.04, "STRUCTURAL"),
    ("DAMP_YAW", 0.04, "STRUCTURAL"),
    ("DAMP_WINDUP", 0.04, "STRUCTURAL"),
    ("DAMP_RESIDUAL", 0.002, "STRUCTURAL"),
    ("DAMP_VLOW", 0.001, "STRUCTURAL"),
    ("Q_BVX", 0.0, "STRUCTURAL"),
    ("Q_BVT", 0.0, "STRUCTURAL"),
    ("PCFX1", 0.0, "STRUCTURAL"),
    ("PCFX2", 0.0, "STRUCTURAL"),
    ("PCFX3", 0.0, "STRUCTURAL"),
    ("PCFY1", 0.0, "STRUCTURAL"),
    ("PCFY2", 0.0, "STRUCTURAL"),
    ("PCFY3", 0.0, "STRUCTURAL"),
    ("PCMZ1", 0.0, "STRUCTURAL"),
    # [CONTACT_PATCH]
    ("Q_RA1", 0.5, "CONTACT_PATCH"),
    ("Q_RA2", 1.0, "CONTACT_PATCH"),
    ("Q_RB1", 1.0, "CONTACT_PATCH"),
    ("Q_RB2", -1.0, "CONTACT_PATCH"),
    ("ELLIPS_SHIFT", 0.8, "CONTACT_PATCH"),
    ("ELLIPS_LENGTH", 1.0, "CONTACT_PATCH"),
    ("ELLIPS_HEIGHT", 1.0, "CONTACT_PATCH"),
    ("ELLIPS_ORDER", 1.8, "CONTACT_PATCH"),
    ("ELLIPS_MAX_STEP", 0.025, "CONTACT_PATCH"),
    ("ELLIPS_NWIDTH", 10.0, "CONTACT_PATCH"),
    ("ELLIPS_NLENGTH", 10.0, "CONTACT_PATCH"),
    ("ENV_C1", 0.0, "CONTACT_PATCH"),
    ("ENV_C2", 0.0, "CONTACT_PATCH"),
    # MF 5.2 contact length; both 0 makes MFeval 4.0 use its empirical fit
    ("Q_A1", 0.0, "CONTACT_PATCH"),
    ("Q_A2", 0.0, "CONTACT_PATCH"),
    # ranges
    ("PRESMIN", 10000.0, "INFLATION_PRESSURE_RANGE"),
    ("PRESMAX", 1000000.0, "INFLATION_PRESSURE_RANGE"),
    ("FZMIN", 100.0, "VERTICAL_FORCE_RANGE"),
    ("FZMAX", 10000.0, "VERTICAL_FORCE_RANGE"),
    ("KPUMIN", -1.5, "LONG_SLIP_RANGE"),
    ("KPUMAX", 1.5, "LONG_SLIP_RANGE"),
    ("ALPMIN", -1.5, "SLIP_ANGLE_RANGE"),
    ("ALPMAX", 1.5, "SLIP_ANGLE_RANGE"),
    ("CAMMIN", -0.175, "INCLINATION_ANGLE_RANGE"),
    ("CAMMAX", 0.175, "INCLINATION_ANGLE_RANGE"),
    # [SCALING_COEFFICIENTS]
    *(
        (name, 1.0, "SCALING_COEFFICIENTS")
        for name in _words(
            "LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL LYKA "
            "LVYKA LS LKYC LKZC LVMX LMX LMY LMP LSGKP LSGAL"
        )
    ),
    # [LONGITUDINAL_COEFFICIENTS]
    ("PCX1", 1.65, "LONGITUDINAL_COEFFICIENTS"),
    ("PDX1", 1.3, "LONGITUDINAL_COEFFICIENTS"),
    ("PDX2", -0.15, "LONGITUDINAL_COEFFICIENTS"),
    ("PDX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PEX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PEX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PEX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PEX4", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PKX1", 20.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PKX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PKX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PHX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PHX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PVX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PVX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PPX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PPX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PPX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PPX4", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("RBX1", 20.0, "LONGITUDINAL_COEFFICIENTS"),
    ("RBX2", 15.0, "LONGITUDINAL_COEFFICIENTS"),
    ("RBX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("RCX1", 1.0, "LONGITUDINAL_COEFFICIENTS"),
    ("REX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("REX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("RHX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PTX1", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PTX2", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    ("PTX3", 0.0, "LONGITUDINAL_COEFFICIENTS"),
    # [OVERTURNING_COEFFICIENTS]
    ("QSX1", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX2", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX3", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX4", 5.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX5", 1.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX6", 10.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX7", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX8", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX9", 0.4, "OVERTURNING_COEFFICIENTS"),
    ("QSX10", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX11", 5.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX12", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX13", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("QSX14", 0.0, "OVERTURNING_COEFFICIENTS"),
    ("PPMX1", 0.0, "OVERTURNING_COEFFICIENTS"),
    # [LATERAL_COEFFICIENTS]
    ("PCY1", 1.3, "LATERAL_COEFFICIENTS"),
    ("PDY1", 1.1, "LATERAL_COEFFICIENTS"),
    ("PDY2", -0.15, "LATERAL_COEFFICIENTS"),
    ("PDY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PEY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("PEY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("PEY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PEY4", 0.0, "LATERAL_COEFFICIENTS"),
    ("PEY5", 0.0, "LATERAL_COEFFICIENTS"),
    ("PKY1", -20.0, "LATERAL_COEFFICIENTS"),
    ("PKY2", 1.0, "LATERAL_COEFFICIENTS"),
    ("PKY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PKY4", 2.0, "LATERAL_COEFFICIENTS"),
    ("PKY5", 0.0, "LATERAL_COEFFICIENTS"),
    ("PKY6", -1.0, "LATERAL_COEFFICIENTS"),
    ("PKY7", 0.0, "LATERAL_COEFFICIENTS"),
    ("PHY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("PHY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("PHY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PVY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("PVY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("PVY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PVY4", 0.0, "LATERAL_COEFFICIENTS"),
    ("PPY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("PPY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("PPY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("PPY4", 0.0, "LATERAL_COEFFICIENTS"),
    ("PPY5", 0.0, "LATERAL_COEFFICIENTS"),
    ("RBY1", 10.0, "LATERAL_COEFFICIENTS"),
    ("RBY2", 10.0, "LATERAL_COEFFICIENTS"),
    ("RBY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("RBY4", 0.0, "LATERAL_COEFFICIENTS"),
    ("RCY1", 1.0, "LATERAL_COEFFICIENTS"),
    ("REY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("REY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("RHY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("RHY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("RVY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("RVY2", 0.0, "LATERAL_COEFFICIENTS"),
    ("RVY3", 0.0, "LATERAL_COEFFICIENTS"),
    ("RVY4", 20.0, "LATERAL_COEFFICIENTS"),
    ("RVY5", 2.0, "LATERAL_COEFFICIENTS"),
    ("RVY6", 10.0, "LATERAL_COEFFICIENTS"),
    ("PTY1", 0.0, "LATERAL_COEFFICIENTS"),
    ("PTY2", 0.0, "LATERAL_COEFFICIENTS"),
    # [ROLLING_COEFFICIENTS]
    ("QSY1", 0.01, "ROLLING_COEFFICIENTS"),
    ("QSY2", 0.0, "ROLLING_COEFFICIENTS"),
    ("QSY3", 4.0e-4, "ROLLING_COEFFICIENTS"),
    ("QSY4", 4.0e-5, "ROLLING_COEFFICIENTS"),
    ("QSY5", 0.0, "ROLLING_COEFFICIENTS"),
    ("QSY6", 0.0, "ROLLING_COEFFICIENTS"),
    ("QSY7", 0.85, "ROLLING_COEFFICIENTS"),
    ("QSY8", -0.4, "ROLLING_COEFFICIENTS"),
    # [ALIGNING_COEFFICIENTS]
    ("QBZ1", 10.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ3", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ4", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ5", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ9", 10.0, "ALIGNING_COEFFICIENTS"),
    ("QBZ10", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QCZ1", 1.1, "ALIGNING_COEFFICIENTS"),
    ("QDZ1", 0.12, "ALIGNING_COEFFICIENTS"),
    ("QDZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ3", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ4", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ6", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ7", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ8", -0.05, "ALIGNING_COEFFICIENTS"),
    ("QDZ9", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ10", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QDZ11", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QEZ1", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QEZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QEZ3", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QEZ4", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QEZ5", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QHZ1", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QHZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QHZ3", 0.0, "ALIGNING_COEFFICIENTS"),
    ("QHZ4", 0.0, "ALIGNING_COEFFICIENTS"),
    ("PPZ1", 0.0, "ALIGNING_COEFFICIENTS"),
    ("PPZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("SSZ1", 0.0, "ALIGNING_COEFFICIENTS"),
    ("SSZ2", 0.0, "ALIGNING_COEFFICIENTS"),
    ("SSZ3", 0.0, "ALIGNING_COEFFICIENTS"),
    ("SSZ4", 0.0, "ALIGNING_COEFFICIENTS"),
    # [TURNSLIP_COEFFICIENTS]
    ("PDXP1", 0.4, "TURNSLIP_COEFFICIENTS"),
    ("PDXP2", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PDXP3", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PKYP1", 1.0, "TURNSLIP_COEFFICIENTS"),
    ("PDYP1", 0.4, "TURNSLIP_COEFFICIENTS"),
    ("PDYP2", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PDYP3", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PDYP4", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PHYP1", 1.0, "TURNSLIP_COEFFICIENTS"),
    ("PHYP2", 0.15, "TURNSLIP_COEFFICIENTS"),
    ("PHYP3", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("PHYP4", -4.0, "TURNSLIP_COEFFICIENTS"),
    ("PECP1", 0.5, "TURNSLIP_COEFFICIENTS"),
    ("PECP2", 0.0, "TURNSLIP_COEFFICIENTS"),
    ("QDTP1", 10.0, "TURNSLIP_COEFFICIENTS"),
    ("QCRP1", 0.2, "TURNSLIP_COEFFICIENTS"),
    ("QCRP2", 0.1, "TURNSLIP_COEFFICIENTS"),
    ("QBRP1", 0.1, "TURNSLIP_COEFFICIENTS"),
    ("QDRP1", 1.0, "TURNSLIP_COEFFICIENTS"),
)

#: ``key -> default value`` (SI), in standard-layout order. See the module docstring.
MF_DEFAULTS: Final[MappingProxyType[str, float]] = MappingProxyType(
    {k: float(v) for k, v, _ in _DEFAULT_ROWS}
)

#: ``key -> why the default is what it is`` (one short string per key).
DEFAULT_SOURCES: Final[MappingProxyType[str, str]] = MappingProxyType(
    dict.fromkeys(MF_DEFAULTS, MFEVAL_SOURCE)
)

#: readTIR defaults of Adams/file control switches; documented, **not** filled.
ADAMS_CONTROL_DEFAULTS: Final[MappingProxyType[str, float]] = MappingProxyType(
    {
        "FILE_VERSION": 3.0,
        "ROAD_INCREMENT": 0.01,
        "ROAD_DIRECTION": 1.0,
        "USER_SUB_ID": 815.0,
        "N_TIRE_STATES": 4.0,
        "USE_MODE": 124.0,
        "HMAX_LOCAL": 2.5e-4,
        "TIME_SWITCH_INTEG": 0.1,
        "SWITCH_INTEG": 0.0,
    }
)

# Keys with a standard section that have no filled default (required, switches, strings,
# and MF 5.2 / PAC2002 extras that MFeval ignores).
_OTHER_KEY_SECTIONS: tuple[tuple[str, str], ...] = (
    ("FILE_TYPE", "MDI_HEADER"),
    ("FILE_VERSION", "MDI_HEADER"),
    ("FILE_FORMAT", "MDI_HEADER"),
    ("FITTYP", "MODEL"),
    ("TYRESIDE", "MODEL"),
    ("ROAD_INCREMENT", "MODEL"),
    ("ROAD_DIRECTION", "MODEL"),
    ("PROPERTY_FILE_FORMAT", "MODEL"),
    ("USER_SUB_ID", "MODEL"),
    ("N_TIRE_STATES", "MODEL"),
    ("USE_MODE", "MODEL"),
    ("HMAX_LOCAL", "MODEL"),
    ("TIME_SWITCH_INTEG", "MODEL"),
    ("FUNCTION_NAME", "MODEL"),
    ("SWITCH_INTEG", "MODEL"),
    ("UNLOADED_RADIUS", "DIMENSION"),
    ("FNOMIN", "VERTICAL"),
    ("LGAX", "SCALING_COEFFICIENTS"),
    ("LGAY", "SCALING_COEFFICIENTS"),
    ("LGAZ", "SCALING_COEFFICIENTS"),
    ("LGYR", "SCALING_COEFFICIENTS"),
    ("QTZ1", "ALIGNING_COEFFICIENTS"),
    ("MBELT", "ALIGNING_COEFFICIENTS"),
)

#: ``key -> standard section`` for every known key (not for [UNITS] keys).
STANDARD_SECTION_OF: Final[MappingProxyType[str, str]] = MappingProxyType(
    {**{k: s for k, _, s in _DEFAULT_ROWS}, **dict(_OTHER_KEY_SECTIONS)}
)

#: Known keys whose value is text (never a number).
STRING_KEYS: Final[frozenset[str]] = frozenset(
    {"FILE_TYPE", "FILE_FORMAT", "TYRESIDE", "PROPERTY_FILE_FORMAT", "FUNCTION_NAME"}
)

#: Known keys whose value must be a number.
NUMERIC_KEYS: Final[frozenset[str]] = frozenset(
    set(MF_DEFAULTS) | set(ADAMS_CONTROL_DEFAULTS) | set(DIMENSIONS) | set(REQUIRED_KEYS)
) | frozenset({"LGAX", "LGAY", "LGAZ", "LGYR", "QTZ1"})


def unit_factor(quantity: str, unit_name: str) -> float | None:
    """SI value of one ``unit_name`` of base ``quantity`` (``None`` if the name is unknown).

    >>> unit_factor("LENGTH", "mm")
    0.001
    """
    table = UNIT_FACTORS.get(quantity.upper())
    if table is None:
        return None
    return table.get(unit_name.strip().lower())


def dimension_factor(dimension: Mapping[str, int], factors: Mapping[str, float]) -> float:
    """Factor converting a value of ``dimension`` from file units to SI.

    ``factors`` maps base quantity -> SI value of the file's unit (missing = 1).
    """
    out = 1.0
    for quantity, exponent in dimension.items():
        out *= float(factors.get(quantity, 1.0)) ** exponent
    return out
