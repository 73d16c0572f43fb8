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

from dataclasses import dataclass, fields

import numpy as np

from sim.tire import mf_index
from sim.tire.mf_extras import compute_extras
from sim.tire.mf_kernel import COEFFICIENT_FLAGS, INPUT_FLAGS, N_OUT, mf_batch
from sim.tire.parameters import MFParameterBatch


class LimitReport:
    """What the model changed in its inputs or coefficients, per tire.

    :attr:`inputs` and :attr:`coefficients` map a limit name to an integer
    array of shape ``(B,)``: how many evaluation points of that tire were
    affected. Nothing is saturated silently: callers inspect :meth:`any` /
    :meth:`messages` (the CLI prints them). Counts are computed on first access
    from the per-point bit flags of the kernel.

    Keys of ``inputs``: ``ALPMIN``, ``ALPMAX``, ``CAMMIN``, ``CAMMAX``,
    ``FZMAX``, ``FZMIN`` (load below FZMIN: the moments and the vertical model
    use FZMIN, the forces use the load itself, as MFeval), ``PRESMIN``,
    ``PRESMAX``, ``KPUMIN``, ``KPUMAX``, ``VXLOW`` (low-speed mode active),
    ``FZ_NEGATIVE`` (negative load set to 0). Keys of ``coefficients``:
    ``Ex``, ``Ey``, ``Et``, ``Exa``, ``Eyk`` -- curvature factors above 1 that
    were clamped to 1 (MFeval's limit check).
    """

    def __init__(self, flags: np.ndarray) -> None:
        #: int64 bit flags per point, shape ``(B, *S)``.
        self.flags = flags
        self._counts: dict[str, dict[str, np.ndarray]] | None = None

    def _all_counts(self) -> dict[str, dict[str, np.ndarray]]:
        if self._counts is None:
            f = self.flags.reshape(self.flags.shape[0], -1)
            self._counts = {
                kind: {k: np.count_nonzero(f & bit, axis=1) for k, bit in table.items()}
                for kind, table in (("inputs", INPUT_FLAGS), ("coefficients", COEFFICIENT_FLAGS))
            }
        return self._counts

    @property
    def inputs(self) -> dict[str, np.ndarray]:
        return self._all_counts()["inputs"]

    @property
    def coefficients(self) -> dict[str, np.ndarray]:
        return self._all_counts()["coefficients"]

    def any(self) -> bool:
        """True if any input was saturated or any coefficient clamped."""
        return bool(np.any(self.flags))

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


@dataclass
class ModelInputs:
    """Inputs as the model used them (after limits and the low-speed model), ``(B, *S)``.

    ``Fz`` load clamped to FZMAX; ``Fz_floor`` raised to FZMIN (vertical model);
    ``uFz`` load as given (negative -> 0); ``kappa``/``alpha``/``gamma``/``P``
    after saturation; ``ukappa`` and ``Vx`` as given.
    """

    Fz: np.ndarray
    Fz_floor: np.ndarray
    uFz: np.ndarray
    kappa: np.ndarray
    ukappa: np.ndarray
    alpha: np.ndarray
    gamma: np.ndarray
    Vx: np.ndarray
    P: np.ndarray


def _broadcast_inputs(b: int, arrays: list[np.ndarray]) -> tuple[tuple[int, ...], list]:
    ndim = max(1, *(a.ndim for a in arrays))
    out = []
    for a in arrays:
        a = a.reshape((1,) * (ndim - a.ndim) + a.shape) if a.ndim < ndim else a
        if a.shape[0] not in (1, b):
            raise ValueError(
                f"input leading axis {a.shape[0]} does not match the {b} parameter sets"
            )
        out.append(a)
    shape = np.broadcast_shapes((b,) + (1,) * (ndim - 1), *(a.shape for a in out))
    return shape, out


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
        useMode hundreds digit 1). What they changed is in ``out.limits``.
    extras:
        Also compute the rolling radius, deflection, loaded radius, contact
        patch, structural stiffnesses, relaxation lengths and ``iKya``.

    Returns
    -------
    MFOutputs
        Arrays of shape ``(B, *S)`` in ISO-W axes, SI units.
    """
    b = params.size
    pm = params.matrix(mf_index.NAMES)
    arrays = [np.asarray(v, dtype=float) for v in (Fz, kappa, alpha, gamma, Vx)]
    if P is None:
        ndim = max(1, *(a.ndim for a in arrays))
        arrays.append(params.values["INFLPRES"].reshape((b,) + (1,) * (ndim - 1)))
    else:
        arrays.append(np.asarray(P, dtype=float))
    shape, arrays = _broadcast_inputs(b, arrays)
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1) for a in arrays]
    n = flat[0].shape[0]
    res = np.empty((N_OUT, n))
    flags = np.empty(n, dtype=np.int64)
    mf_batch(pm, n // b, *flat, params.version == "5.2", limits, res, flags)
    cols = res.reshape((N_OUT, *shape))
    out = MFOutputs(
        Fx=cols[0], Fy=cols[1], Fz=np.maximum(flat[0], 0.0).reshape(shape),
        Mx=cols[2], My=cols[3], Mz=cols[4], Kya=cols[5], Kxk=cols[6],
        mux=cols[7], muy=cols[8], t=cols[9], Mzr=cols[10],
        limits=LimitReport(flags.reshape(shape)),
    )  # fmt: skip
    if extras:
        used = cols[11]
        floor = np.maximum(used, params.view(len(shape)).FZMIN) if limits else used
        inputs = ModelInputs(
            Fz=used, Fz_floor=floor, uFz=out.Fz, kappa=cols[12], ukappa=arrays[1],
            alpha=cols[13], gamma=cols[14], Vx=arrays[4], P=cols[15],
        )  # fmt: skip
        compute_extras(params.view(len(shape)), params.version, inputs, out, omega, shape)
    return out
