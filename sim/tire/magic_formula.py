"""Vectorised Magic Formula 5.2 / 6.1 / 6.2 steady-state tire model.

The equations follow the choices of MFeval 4.0 (M. Furlan Tassara), which
reproduce TNO's MF-Tyre 6.1 solver: Pacejka, *Tire and Vehicle Dynamics*,
3rd ed. 2012 (equations 4.E1-4.E78), with the replacements from Besselink,
Schmeitz & Pacejka, "An improved Magic Formula/Swift tyre model that can
handle inflation pressure changes", VSD 48 (2010) (equations A54-A60, and
eq. 49 of its draft for Mx). The MF 5.2 branch (``FITTYP`` 5/6/21) uses the
MF-Tyre 5.2 equation-manual variants that MFeval implements for FITTYP 6.
See ``docs/tire.md`` for the equation list.

Mode: MFeval ``useMode = 111`` -- limit checks on (inputs saturated to the
ranges of the ``.tir`` file and *reported*, see :class:`LimitReport`),
``alpha* = alpha`` and ``gamma* = gamma`` (TNO does not use the tan-alpha
definition), combined slip, no turn slip.

Sign convention: ISO-W (TYDEX W) contact-patch axes. A positive slip angle
gives a negative ``Fy`` (``Kya < 0``), a positive ``kappa`` (driving) gives a
positive ``Fx``, ``My < 0`` when rolling forwards. Units: SI everywhere
(N, N m, m, rad, m/s, Pa, rad/s); ``kappa`` is dimensionless (-1 = locked).

Batching: parameters are an :class:`~sim.tire.parameters.MFParameterBatch`
of ``B`` tires. Inputs are arrays broadcastable to ``(B, *S)`` whose leading
axis is the tire (use shape ``(1, N)`` for one sweep shared by every tire).
One call evaluates all ``B`` tires at once; there is no Python loop over
tires or points.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from sim.tire.parameters import MFParameterBatch

#: Singularity guard of MFeval (eq. 4.E6a): epsilon = 1e-6 for every eps term.
EPS = 1e-6

#: Input limits of the .tir file, in the order they are checked.
INPUT_LIMITS = (
    ("alpha", "ALPMIN", "ALPMAX"),
    ("gamma", "CAMMIN", "CAMMAX"),
    ("Fz", None, "FZMAX"),
    ("P", "PRESMIN", "PRESMAX"),
    ("kappa", "KPUMIN", "KPUMAX"),
)


@dataclass
class LimitReport:
    """What the model changed in its inputs or coefficients, per tire.

    Every entry is an integer array of shape ``(B,)``: how many evaluation
    points of that tire were affected. Nothing is saturated silently: callers
    inspect :meth:`any` / :meth:`messages` (the CLI prints them).

    Keys of ``inputs``: ``ALPMIN``, ``ALPMAX``, ``CAMMIN``, ``CAMMAX``,
    ``FZMAX``, ``FZMIN`` (load below FZMIN: the moments use FZMIN, forces use
    the load itself, as MFeval), ``PRESMIN``, ``PRESMAX``, ``KPUMIN``,
    ``KPUMAX``, ``VXLOW`` (low-speed mode active), ``FZ_NEGATIVE`` (negative
    load set to 0). Keys of ``coefficients``: ``Ex``, ``Ey``, ``Et``, ``Exa``,
    ``Eyk`` -- curvature factors above 1 that were clamped to 1.
    """

    inputs: dict[str, np.ndarray] = field(default_factory=dict)
    coefficients: dict[str, np.ndarray] = field(default_factory=dict)

    def any(self) -> bool:
        """True if any input was saturated or any coefficient clamped."""
        return any(int(v.sum()) for v in (*self.inputs.values(), *self.coefficients.values()))

    def messages(self) -> list[str]:
        """Human-readable lines, one per active limit, with the affected point count."""
        out = []
        for name, counts in self.inputs.items():
            n = int(counts.sum())
            if n:
                out.append(f"input limit {name}: {n} point(s) saturated/adjusted")
        for name, counts in self.coefficients.items():
            n = int(counts.sum())
            if n:
                out.append(f"coefficient {name} > 1 clamped to 1 at {n} point(s)")
        return out


@dataclass
class MFOutputs:
    """Outputs of :func:`evaluate`; each array has the broadcast shape ``(B, *S)``.

    Forces [N] and moments [N m] are in ISO-W axes at the contact point.
    ``Kya`` [N/rad] cornering stiffness (BCD of Fy0, negative in ISO-W),
    ``Kxk`` [N] slip stiffness, ``mux``/``muy`` [-] peak friction
    coefficients, ``t`` [m] pneumatic trail, ``Mzr`` [N m] residual torque.
    With ``extras``: ``Re`` [m] effective rolling radius, ``omega`` [rad/s]
    wheel spin (estimated from ``(1+kappa) Vx / Re`` unless given), ``rho``
    [m] vertical deflection, ``Rl`` [m] loaded radius, ``a``/``b`` [m] contact
    patch half length/width, ``Cx``/``Cy``/``Cz`` [N/m] structural and
    vertical stiffnesses, ``sigmax``/``sigmay`` [m] relaxation lengths, and
    ``iKya`` [N/rad] ``dFy/dalpha`` along the last input axis (forward
    difference, last value repeated, as MFeval).
    """

    Fx: np.ndarray
    Fy: np.ndarray
    Fz: np.ndarray
    Mx: np.ndarray
    My: np.ndarray
    Mz: np.ndarray
    Kya: np.ndarray
    Kxk: np.ndarray
    mux: np.ndarray
    muy: np.ndarray
    t: np.ndarray
    Mzr: np.ndarray
    limits: LimitReport
    Re: np.ndarray | None = None
    omega: np.ndarray | None = None
    rho: np.ndarray | None = None
    Rl: np.ndarray | None = None
    a: np.ndarray | None = None
    b: np.ndarray | None = None
    Cx: np.ndarray | None = None
    Cy: np.ndarray | None = None
    Cz: np.ndarray | None = None
    sigmax: np.ndarray | None = None
    sigmay: np.ndarray | None = None
    iKya: np.ndarray | None = None

    def as_dict(self) -> dict[str, np.ndarray]:
        """The array outputs (without ``limits``) as a dict; missing extras left out."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name != "limits" and getattr(self, f.name) is not None
        }


class _Params:
    """Parameter accessor reshaping ``(B,)`` arrays to ``(B, 1, ..., 1)`` on first use."""

    __slots__ = ("_batch", "_cache", "_shape")

    def __init__(self, batch: MFParameterBatch, ndim: int) -> None:
        self._batch = batch
        self._cache: dict[str, np.ndarray] = {}
        self._shape = (batch.size,) + (1,) * (ndim - 1)

    def __getattr__(self, name: str) -> np.ndarray:
        cache = self._cache
        try:
            return cache[name]
        except KeyError:
            try:
                v = self._batch.values[name].reshape(self._shape)
            except KeyError:
                raise KeyError(f"MF parameter {name!r} is missing from the parameter set") from None
            cache[name] = v
            return v


def _sign1(x: np.ndarray) -> np.ndarray:
    """sign(x) with sign(0) = +1 (MFeval's singularity convention)."""
    return np.where(x < 0, -1.0, 1.0)


def _cos_atan(x: np.ndarray) -> np.ndarray:
    """cos(atan(x)) = 1/sqrt(1 + x^2)."""
    return 1.0 / np.sqrt(1.0 + x * x)


def _per_tire(mask: np.ndarray, b: int) -> np.ndarray:
    """Count True entries per tire of a ``(B, *S)`` (or broadcastable) mask."""
    m = np.asarray(mask)
    if m.ndim == 0:
        return np.full(b, int(m))
    m = np.broadcast_to(m, (b,) + m.shape[1:]) if m.shape[0] == 1 else m
    return m.reshape(b, -1).sum(axis=1)


def _mf_curve(B, C, D, E, x):
    """Generic Magic Formula D sin(C atan(Bx - E(Bx - atan Bx))) [book eq. 4.49]."""
    Bx = B * x
    return D * np.sin(C * np.arctan(Bx - E * (Bx - np.arctan(Bx))))


def _clamp_e(E: np.ndarray, name: str, report: LimitReport, b: int) -> np.ndarray:
    over = E > 1.0
    report.coefficients[name] = _per_tire(over, b)
    return np.where(over, 1.0, E)


# ---------------------------------------------------------------------------- inputs
@dataclass
class _Inputs:
    """Post-processed inputs (MFeval ``parseInputs``) for one evaluation."""

    Fz: np.ndarray  # clamped to FZMAX, >= 0
    Fz_floor: np.ndarray  # Fz raised to FZMIN (MFeval Fz_lowLimit: vertical model)
    Fz_low: np.ndarray  # Fz_floor, but 0 where Fz <= 0 (aligning torque)
    uFz: np.ndarray  # unlimited load (negative set to 0)
    kappa: np.ndarray  # low-speed reduced and clamped slip
    ukappa: np.ndarray  # slip as given
    alpha: np.ndarray
    gamma: np.ndarray
    Vcx: np.ndarray  # speed as given (never altered)
    p: np.ndarray
    low_speed: np.ndarray | bool
    r_smooth: np.ndarray | float  # 1 - W(Vx) in the low-speed band, 1 elsewhere


def _prepare_inputs(
    P: _Params, b: int, Fz, kappa, alpha, gamma, Vx, p, limits: bool, report: LimitReport
) -> _Inputs:
    Fz_neg = Fz < 0
    report.inputs["FZ_NEGATIVE"] = _per_tire(Fz_neg, b)
    Fz = np.where(Fz_neg, 0.0, Fz)
    uFz, ukappa = Fz, kappa
    if not limits:
        return _Inputs(Fz, Fz, Fz, uFz, kappa, ukappa, alpha, gamma, Vx, p, False, 1.0)

    VXLOW = P.VXLOW
    absV = np.abs(Vx)
    low = absV <= VXLOW
    report.inputs["VXLOW"] = _per_tire(low, b)
    if np.any(low):
        r_smooth = np.where(low, 1.0 - 0.5 * (1.0 + np.cos(np.pi * Vx / VXLOW)), 1.0)
        r_lin = np.where(low, absV / VXLOW, 1.0)
        kappa = kappa * r_lin
    else:
        r_smooth = 1.0
    speed_sum = absV + np.abs(np.tan(alpha) * Vx)
    low_alpha = speed_sum < VXLOW
    if np.any(low_alpha):
        alpha = np.where(low_alpha, alpha * speed_sum / VXLOW, alpha)

    clamped: dict[str, np.ndarray] = {}
    values = {"alpha": alpha, "gamma": gamma, "Fz": Fz, "P": p, "kappa": kappa}
    for name, lo_key, hi_key in INPUT_LIMITS:
        x = values[name]
        if lo_key is not None:
            lo = getattr(P, lo_key)
            m = x < lo
            report.inputs[lo_key] = _per_tire(m, b)
            x = np.where(m, lo, x)
        hi = getattr(P, hi_key)
        m = x > hi
        report.inputs[hi_key] = _per_tire(m, b)
        clamped[name] = np.where(m, hi, x)

    Fz = clamped["Fz"]
    below = Fz < P.FZMIN
    report.inputs["FZMIN"] = _per_tire(below & (Fz > 0), b)
    Fz_floor = np.where(below, P.FZMIN, Fz)
    return _Inputs(
        Fz=Fz,
        Fz_floor=Fz_floor,
        Fz_low=np.where(Fz <= 0, 0.0, Fz_floor),
        uFz=uFz,
        kappa=clamped["kappa"],
        ukappa=ukappa,
        alpha=clamped["alpha"],
        gamma=clamped["gamma"],
        Vcx=Vx,
        p=clamped["P"],
        low_speed=low,
        r_smooth=r_smooth,
    )


# ---------------------------------------------------------------------------- pure slip
def _fx0(P: _Params, x: _Inputs, dfz, dpi, report: LimitReport, b: int):
    """Pure longitudinal force Fx0 [book 4.E9-4.E18]; returns (Fx0, mux, Kxk)."""
    Fz, kappa = x.Fz, x.kappa
    Cx = P.PCX1 * P.LCX
    mux = (P.PDX1 + P.PDX2 * dfz) * (1 + P.PPX3 * dpi + P.PPX4 * dpi**2)
    mux = mux * (1 - P.PDX3 * x.gamma**2) * P.LMUX
    mux = np.where(Fz == 0, 0.0, mux)
    Dx = mux * Fz
    Kxk = Fz * (P.PKX1 + P.PKX2 * dfz) * np.exp(P.PKX3 * dfz) * (1 + P.PPX1 * dpi + P.PPX2 * dpi**2)
    Kxk = Kxk * P.LKX
    Bx = Kxk / (Cx * Dx + EPS * _sign1(Dx))
    SHx = (P.PHX1 + P.PHX2 * dfz) * P.LHX * x.r_smooth
    SVx = Fz * (P.PVX1 + P.PVX2 * dfz) * P.LVX * P.LMUX * x.r_smooth
    kx = kappa + SHx
    Ex = (P.PEX1 + P.PEX2 * dfz + P.PEX3 * dfz**2) * (1 - P.PEX4 * np.sign(kx)) * P.LEX
    Ex = _clamp_e(Ex, "Ex", report, b)
    Fx0 = _mf_curve(Bx, Cx, Dx, Ex, kx) + SVx
    Fx0 = np.where(x.Vcx < 0, -Fx0, Fx0)
    return Fx0, mux, Kxk


def _fy0(P: _Params, x: _Inputs, gamma, dfz, dpi, fz0p, fitted_52: bool, report, b, tag="Ey"):
    """Pure lateral force Fy0 [book 4.E19-4.E30] at camber ``gamma``.

    Returns (Fy0, muy, Kya, SHy, SVy, By, Cy).
    """
    Fz = x.Fz
    Kya = P.PKY1 * fz0p * (1 + P.PPY1 * dpi) * (1 - P.PKY3 * np.abs(gamma))
    Kya = Kya * np.sin(
        P.PKY4 * np.arctan((Fz / fz0p) / ((P.PKY2 + P.PKY5 * gamma**2) * (1 + P.PPY2 * dpi)))
    )
    Kya = Kya * P.LKY
    SVyg = Fz * (P.PVY3 + P.PVY4 * dfz) * gamma * P.LKYC * P.LMUY
    if fitted_52:
        SHy = (P.PHY1 + P.PHY2 * dfz) * P.LHY + P.PHY3 * gamma * P.LKYC
    else:
        Kyg0 = Fz * (P.PKY6 + P.PKY7 * dfz) * (1 + P.PPY5 * dpi) * P.LKYC
        SHy = (P.PHY1 + P.PHY2 * dfz) * P.LHY + (Kyg0 * gamma - SVyg) / (Kya + EPS * _sign1(Kya))
    SVy = Fz * (P.PVY1 + P.PVY2 * dfz) * P.LVY * P.LMUY + SVyg
    SVy = SVy * x.r_smooth
    SHy = SHy * x.r_smooth
    ay = x.alpha + SHy
    Cy = P.PCY1 * P.LCY
    muy = (P.PDY1 + P.PDY2 * dfz) * (1 + P.PPY3 * dpi + P.PPY4 * dpi**2)
    muy = muy * (1 - P.PDY3 * gamma**2) * P.LMUY
    Dy = muy * Fz
    Ey = (P.PEY1 + P.PEY2 * dfz) * (1 + P.PEY5 * gamma**2 - (P.PEY3 + P.PEY4 * gamma) * _sign1(ay))
    Ey = _clamp_e(Ey * P.LEY, tag, report, b)
    By = Kya / (Cy * Dy + EPS * _sign1(Dy))
    Fy0 = _mf_curve(By, Cy, Dy, Ey, ay) + SVy
    muy = np.where(Fz == 0, 0.0, muy)
    return Fy0, muy, Kya, SHy, SVy, By, Cy


# ---------------------------------------------------------------------------- combined slip
def _gxa(P: _Params, x: _Inputs, dfz, report, b):
    """Weighting function G_xa of Fx under slip angle [book 4.E51-4.E57]."""
    Cxa = P.RCX1
    Exa = _clamp_e(P.REX1 + P.REX2 * dfz, "Exa", report, b)
    SHxa = P.RHX1
    Bxa = (P.RBX1 + P.RBX3 * x.gamma**2) * _cos_atan(P.RBX2 * x.kappa) * P.LXAL
    Gxa0 = np.cos(Cxa * np.arctan(Bxa * SHxa - Exa * (Bxa * SHxa - np.arctan(Bxa * SHxa))))
    a_s = x.alpha + SHxa
    return np.cos(Cxa * np.arctan(Bxa * a_s - Exa * (Bxa * a_s - np.arctan(Bxa * a_s)))) / Gxa0


def _gyk(P: _Params, x: _Inputs, dfz, report, b):
    """Weighting function G_yk of Fy under slip ratio [book 4.E59-4.E65]."""
    SHyk = P.RHY1 + P.RHY2 * dfz
    Eyk = _clamp_e(P.REY1 + P.REY2 * dfz, "Eyk", report, b)
    Cyk = P.RCY1
    Byk = (P.RBY1 + P.RBY4 * x.gamma**2) * _cos_atan(P.RBY2 * (x.alpha - P.RBY3)) * P.LYKA
    ks = x.kappa + SHyk
    Gyk0 = np.cos(Cyk * np.arctan(Byk * SHyk - Eyk * (Byk * SHyk - np.arctan(Byk * SHyk))))
    return np.cos(Cyk * np.arctan(Byk * ks - Eyk * (Byk * ks - np.arctan(Byk * ks)))) / Gyk0


def _svyk(P: _Params, x: _Inputs, muy, dfz):
    """kappa-induced side force S_Vyk [book 4.E66-4.E67] (low-speed reduced)."""
    DVyk = muy * x.Fz * (P.RVY1 + P.RVY2 * dfz + P.RVY3 * x.gamma) * _cos_atan(P.RVY4 * x.alpha)
    return DVyk * np.sin(P.RVY5 * np.arctan(P.RVY6 * x.kappa)) * P.LVYKA * x.r_smooth


# ---------------------------------------------------------------------------- moments
def _mx(P: _Params, x: _Inputs, Fy, dpi):
    """Overturning moment [Besselink 2010 draft, eq. 49], low-load reduction below FZMIN."""
    Fz, g = x.Fz, x.gamma
    with np.errstate(divide="ignore", invalid="ignore"):
        Fz = np.where(Fz < P.FZMIN, Fz * (Fz / P.FZMIN) ** 2, Fz)
    Fz0 = P.FNOMIN
    R0 = P.UNLOADED_RADIUS
    inner = (
        P.QSX1 * P.LVMX
        - P.QSX2 * g * (1 + P.PPMX1 * dpi)
        - P.QSX12 * g * np.abs(g)
        + P.QSX3 * Fy / Fz0
        + P.QSX4
        * np.cos(P.QSX5 * np.arctan((P.QSX6 * Fz / Fz0) ** 2))
        * np.sin(P.QSX7 * g + P.QSX8 * np.arctan(P.QSX9 * Fy / Fz0))
        + P.QSX10 * np.arctan(P.QSX11 * Fz / Fz0) * g
    )
    return R0 * Fz * P.LMX * inner + R0 * Fy * P.LMX * (P.QSX13 + P.QSX14 * np.abs(g))


def _my(P: _Params, x: _Inputs, Fx, fitted_52: bool):
    """Rolling resistance moment [Besselink 2010 eq. A48; MF 5.2 manual for FITTYP 6].

    Includes MFeval's empirical low-load (below FZMIN) and low-speed reductions.
    """
    Fz = x.uFz
    with np.errstate(divide="ignore", invalid="ignore"):
        Fz = np.where(Fz < P.FZMIN, Fz * (Fz / P.FZMIN), Fz)
    Vcx, kappa = x.Vcx, x.ukappa
    V0, Fz0, R0 = P.LONGVL, P.FNOMIN, P.UNLOADED_RADIUS
    vr = Vcx / V0
    base = P.QSY1 + P.QSY2 * (Fx / Fz0) + P.QSY3 * np.abs(vr) + P.QSY4 * vr**4
    if fitted_52:
        My = -R0 * Fz * P.LMY * base
    else:
        cam = (P.QSY5 + P.QSY6 * (Fz / Fz0)) * x.gamma**2
        My = -R0 * Fz0 * P.LMY * (base + cam) * ((Fz / Fz0) ** P.QSY7 * (x.p / P.NOMPRES) ** P.QSY8)
    My = np.where(Vcx < 0, -My, My)
    with np.errstate(divide="ignore", invalid="ignore"):
        high = P.VXLOW / np.abs(Vcx) - 1
        low = -1 - P.VXLOW - high
        band = (kappa >= low) & (kappa <= high)
        if np.any(band):
            # linear interpolation of the phase from (kappa=-1, 0) to (high, pi/2)
            phase = (np.pi / 2) * (kappa + 1) / (high + 1)
            My = np.where(band, My * np.sin(phase), My)
    My = np.where(kappa < low, -My, My)
    return np.where(Vcx == 0, 0.0, My)


# ---------------------------------------------------------------------------- main entry
def evaluate(
    params: MFParameterBatch,
    Fz,
    kappa,
    alpha,
    gamma,
    Vx,
    P=None,
    *,
    omega=None,
    limits: bool = True,
    extras: bool = True,
) -> MFOutputs:
    """Steady-state forces and moments of ``B`` tires (MFeval 4.0, useMode 111).

    Parameters
    ----------
    params:
        ``B`` parameter sets (one MF version).
    Fz, kappa, alpha, gamma, Vx:
        Vertical load [N], slip ratio [-], slip angle [rad], inclination angle
        [rad], longitudinal speed of the wheel centre [m/s]. Arrays broadcastable
        to ``(B, *S)`` (leading axis = tire); scalars allowed.
    P:
        Inflation pressure [Pa]; ``None`` -> ``INFLPRES`` of each tire.
    omega:
        Wheel spin [rad/s] for the rolling-radius extras; ``None`` -> estimated
        iteratively from ``omega = (1 + kappa) Vx / Re`` (book eq. 2.5).
    limits:
        Apply the ``.tir`` input ranges and the low-speed model (MFeval
        useMode hundreds digit 1). Saturations are counted in ``limits``.
    extras:
        Also compute the rolling radius, deflection, loaded radius, contact
        patch, structural stiffnesses, relaxation lengths and ``iKya``.

    Returns
    -------
    MFOutputs
        Arrays of shape ``(B, *S)`` in ISO-W axes, SI units.
    """
    b = params.size
    arrays = [np.asarray(v, dtype=float) for v in (Fz, kappa, alpha, gamma, Vx)]
    if P is not None:
        arrays.append(np.asarray(P, dtype=float))
    ndim = max(1, *(a.ndim for a in arrays))
    arrays = [a.reshape((1,) * (ndim - a.ndim) + a.shape) if a.ndim < ndim else a for a in arrays]
    for a in arrays:
        if a.shape[0] not in (1, b):
            raise ValueError(
                f"input leading axis {a.shape[0]} does not match the {b} parameter sets"
            )
    par = _Params(params, ndim)
    shape = np.broadcast_shapes((b,) + (1,) * (ndim - 1), *(a.shape for a in arrays))
    Fz_, kappa_, alpha_, gamma_, Vx_ = (np.broadcast_to(a, shape) for a in arrays[:5])
    p_ = np.broadcast_to(arrays[5] if P is not None else par.INFLPRES, shape)

    fitted_52 = params.version == "5.2"
    report = LimitReport()
    x = _prepare_inputs(par, b, Fz_, kappa_, alpha_, gamma_, Vx_, p_, limits, report)

    # basic quantities [book 4.E1, 4.E2, 4.E6]
    fz0p = par.LFZO * par.FNOMIN
    dfz = (x.Fz - fz0p) / fz0p
    dpi = (x.p - par.NOMPRES) / par.NOMPRES
    Vsy = np.tan(x.alpha) * np.abs(x.Vcx)
    cos_alpha_prime = x.Vcx / (np.sqrt(x.Vcx**2 + Vsy**2) + EPS)

    Fx0, mux, Kxk = _fx0(par, x, dfz, dpi, report, b)
    Fy0, muy, Kya, SHy, SVy, By, Cy = _fy0(par, x, x.gamma, dfz, dpi, fz0p, fitted_52, report, b)
    zero = np.zeros(shape)
    Fy0_g0, muy_g0, *_ = _fy0(par, x, zero, dfz, dpi, fz0p, fitted_52, LimitReport(), b)

    # aligning-torque coefficients [book 4.E34-4.E47, Besselink A58/A60]
    g = x.gamma
    Fz_m = x.Fz_low
    R0 = par.UNLOADED_RADIUS
    SHt = par.QHZ1 + par.QHZ2 * dfz + (par.QHZ3 + par.QHZ4 * dfz) * g
    Kya_p = Kya + EPS * _sign1(Kya)
    alpha_r = x.alpha + SHy + SVy / Kya_p
    alpha_t = x.alpha + SHt
    Dt = (par.QDZ1 + par.QDZ2 * dfz) * (1 - par.PPZ1 * dpi) * (1 + par.QDZ3 * g + par.QDZ4 * g**2)
    Dt = Dt * Fz_m * (R0 / fz0p) * par.LTR
    Bt = (par.QBZ1 + par.QBZ2 * dfz + par.QBZ3 * dfz**2) * (1 + par.QBZ4 * g + par.QBZ5 * np.abs(g))
    Bt = Bt * par.LKY / par.LMUY
    Ct = par.QCZ1
    Et = (par.QEZ1 + par.QEZ2 * dfz + par.QEZ3 * dfz**2) * (
        1 + (par.QEZ4 + par.QEZ5 * g) * (2 / np.pi) * np.arctan(Bt * Ct * alpha_t)
    )
    Et = _clamp_e(Et, "Et", report, b)
    Dr_cam = (par.QDZ8 + par.QDZ9 * dfz) * (1 + par.PPZ2 * dpi) + (par.QDZ10 + par.QDZ11 * dfz) * np.abs(g)
    Dr = Fz_m * R0 * ((par.QDZ6 + par.QDZ7 * dfz) * par.LRES + Dr_cam * g * par.LKZC)
    Dr = Dr * par.LMUY * np.sign(x.Vcx) * np.cos(x.alpha)
    Br = par.QBZ9 * par.LKY / par.LMUY + par.QBZ10 * By * Cy

    # combined slip [book 4.E50-4.E67]
    Fx = _gxa(par, x, dfz, report, b) * Fx0
    Gyk = _gyk(par, x, dfz, report, b)
    Fy = Gyk * Fy0 + _svyk(par, x, muy, dfz)

    Mx = _mx(par, x, Fy, dpi)
    My = _my(par, x, Fx, fitted_52)

    # combined aligning torque [book 4.E71-4.E75, Besselink A54-A56]
    k_ratio2 = (Kxk / Kya_p) ** 2 * x.kappa**2
    alpha_r_eq = np.arctan(np.sqrt(np.tan(alpha_r) ** 2 + k_ratio2)) * np.sign(alpha_r)
    alpha_t_eq = np.arctan(np.sqrt(np.tan(alpha_t) ** 2 + k_ratio2)) * np.sign(alpha_t)
    s = R0 * (par.SSZ1 + par.SSZ2 * (Fy / par.FNOMIN) + (par.SSZ3 + par.SSZ4 * dfz) * g) * par.LS
    Mzr = Dr * np.cos(np.arctan(Br * alpha_r_eq)) * x.r_smooth
    Bta = Bt * alpha_t_eq
    t = Dt * np.cos(Ct * np.arctan(Bta - Et * (Bta - np.arctan(Bta)))) * cos_alpha_prime
    t = t * par.LFZO * x.r_smooth
    if fitted_52:
        Mz = -t * (Fy - _svyk(par, x, muy_g0, dfz)) + Mzr + s * Fx
    else:
        Mz = -t * (Gyk * Fy0_g0) + Mzr + s * Fx

    if limits:
        muy = np.abs(muy)
    out = MFOutputs(
        Fx=Fx, Fy=Fy, Fz=np.broadcast_to(x.uFz, shape), Mx=Mx, My=My, Mz=Mz,
        Kya=Kya, Kxk=Kxk, mux=mux, muy=muy, t=t, Mzr=Mzr, limits=report,
    )  # fmt: skip
    if extras:
        from sim.tire.mf_extras import compute_extras

        compute_extras(par, params.version, x, out, omega, dfz, dpi, shape)
    return out
