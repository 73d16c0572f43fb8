"""Translation between characteristic values (CVs) and Magic Formula parameters.

:func:`cv_to_mf` turns a batch of CV vectors (the GA individuals, catalogue in
:mod:`sim.tire.cv_catalogue`) into MF 5.2/6.1/6.2 parameter sets on top of a
base tire; :func:`mf_to_cv` reads the same CVs off any parameter set. Both are
vectorised over the batch (leading) axis; no Python loop runs over tires.

Semantics
---------
* **Inheritance.** CVs not in ``names`` keep the *values* the base tire has
  (``mf_to_cv(base)``); MF coefficients that no CV drives keep the base's
  values (scaling factors, camber/pressure terms not covered, quadratic load
  terms ...). A translation block (lateral, longitudinal, combined, aligning,
  camber, vertical, pressure, relaxation, rolling) whose CVs are all inherited
  and whose inputs did not change is not recomputed at all; a recomputed
  coefficient that differs from the base's only by round-off keeps the base
  value bit for bit. If a base CV is undefined (NaN, e.g. a relaxation ratio
  of a file without relaxation data) and not selected, its block keeps the
  base coefficients.
* **Exactness.** Every CV is an exact characteristic relation of the MF
  equations as :func:`sim.tire.magic_formula.evaluate` computes them (shifts,
  scaling factors, the ``eps`` guards and the clamping of curvature factors
  included): e.g. ``ky_nom == |Kya|``, ``mu_y_nom * FNOMIN == max|Fy(alpha)|``.
  Peak positions are exact roots (``C atan(phi) = pi/2``, notes §1.2), the
  aligning-torque extrema are roots of a central difference (step
  :data:`MZ_DIFF_STEP`) refined to round-off, so
  ``mf_to_cv(cv_to_mf(x)) == x`` to ~1e-10.
* **Feasibility.** A CV combination no MF parameter set can realise (a
  curvature factor above 1, a shape factor outside its range, a peak slip the
  stiffness/peak pair makes impossible, a non-positive stiffness ...) is
  reported per individual in ``feasible``/``reasons``; that individual's
  parameters are the base's (always finite). Every feasible result is checked
  by reading its CVs back (``mf_to_cv``) against the targets.

Closed forms (notes §1.2, §1.12; Pacejka 2012 eqs. 4.E9-4.E78)
---------------------------------------------------------------
``K = BCD`` -> PKY1/PKX1, two loads -> PKY2 (``Fz/Kya = a + b Fz^2`` for PKY4 = 2,
a 1-D root for other PKY4), PKX2; peaks ``D = mu Fz - |SV|`` -> PDY1/2, PDX1/2;
vertical shift from the peak asymmetry -> PVY1/PVX1; ``E`` from the peak
position (both branches -> PEY1/PEY3, PEX1/PEX4; second load -> PEY2/PEX2);
``C`` from the limit-slip force by a vectorised bracketed root
(:func:`sim.tire.shape.shape_from_limit`); ``SH`` from the zero-slip force by
inverting the rising branch; trail/residual torque/lever arm -> QDZ1/2, QDZ6,
QBZ9, SSZ1 closed form; trail shape: QCZ1 from the trail reversal, QHZ1 from
the trail maximum (1-D root), QEZ1/QEZ4 from the two Mz sign changes in closed
form (``cos(Ct atan(phi)) = T`` solved for E), QBZ1 from the Mz-peak condition
``dMz/dalpha = 0`` by a vectorised bracketed root in log Bt (the three are
iterated to a fixed point inside each trial);
combined-slip weights (RBY1/RCY1, RBX1/RCX1) by nested bracketed roots;
relaxation lengths -> LATERAL/LONGITUDINAL_STIFFNESS, PCFY1, PCFX1 (6.x) or
PTY1/PTY2, PTX1/PTX2 (5.2); vertical tangent stiffness -> VERTICAL_STIFFNESS,
Q_FZ2 (notes §1.9); rolling resistance -> QSY1, QSY3, QSY7.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.cv_aligning import MZ_DIFF_STEP, MZ_GRID
from sim.tire.cv_common import EPS, Feasibility, Ref, Work, fmt
from sim.tire.cv_forward import forward
from sim.tire.cv_inverse import invert_block
from sim.tire.cv_pure_slip import PURE_FX, PURE_FY
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_defaults import MF_DEFAULTS

__all__ = [
    "EPS",
    "MZ_DIFF_STEP",
    "MZ_GRID",
    "NEUTRAL_COEFFICIENTS",
    "NEUTRAL_COPIED_KEYS",
    "VERIFY_RTOL",
    "TranslationResult",
    "cv_to_mf",
    "mf_to_cv",
    "neutral_base",
]

#: Relative tolerance of the read-back check of every feasible translation.
VERIFY_RTOL = 1e-7
#: CVs that, when not selected, keep the base's MF coefficient instead of the base's CV value
#: (ADR 0020): second-order terms whose coefficient is the physical invariant when the first-
#: order CVs move — the offset's load change as a slip-angle shift (PHY2), the peak
#: asymmetry's as a vertical shift per unit load (PVY2), camber's vertical shift (PVY3) and
#: the camber term of the curvature asymmetry (PEY4), the load change of the trail's
#: stiffness factor (QBZ2).
#: Selected, they are realised like every CV; not selected, a job's design space is the one
#: it had before they existed.
COEFFICIENT_KEPT: frozenset[str] = frozenset(
    {"fy_offset_load", "fy_peak_asym_load", "camber_thrust_peak_share",
     "alpha_peak_asym_camber", "alpha_mz_peak_load_ratio"}
)  # fmt: skip

_F = np.ndarray


# ============================================================================ results
@dataclass(frozen=True)
class TranslationResult:
    """Outcome of :func:`cv_to_mf` for ``B`` individuals.

    Attributes
    ----------
    params:
        ``B`` MF parameter sets (the base's values for infeasible individuals).
    feasible:
        Boolean array ``(B,)``.
    reasons:
        One string per individual: ``''`` when feasible, else why not (the CVs
        and the MF quantity that could not be realised).
    names:
        The CV names the columns of the input referred to.
    """

    params: MFParameterBatch
    feasible: np.ndarray
    reasons: list[str]
    names: tuple[str, ...]


# ============================================================================ translation blocks
#: Translation blocks: (name, CVs, upstream blocks) in processing order.
_BLOCKS: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("lateral", tuple(PURE_FY.cvs.values()), ()),  # ky_nom ... alpha_peak_load_ratio
    ("longitudinal", tuple(PURE_FX.cvs.values()), ()),  # kx_nom ... kappa_peak_load_ratio
    ("combined", ("fy_kappa_loss_1", "fy_kappa_loss_2", "fx_alpha_loss_1", "fx_alpha_loss_2"),
     ("lateral",)),
    ("aligning", ("trail_nom", "alpha_mz_zero_nom", "alpha_mz_zero_asym", "alpha_mz_peak_ratio",
                  "alpha_trail_max_nom", "trail_reversal_nom", "mz_residual_nom", "mzr_decay_nom",
                  "mz_fx_lever_nom", "trail_load_ratio", "alpha_mz_peak_load_ratio"),
     ("lateral", "longitudinal", "combined")),
    ("camber", ("camber_stiffness_nom", "camber_stiffness_load_ratio", "mu_y_camber_change",
                "ky_camber_change", "camber_mz_stiffness", "camber_thrust_peak_share",
                "alpha_peak_asym_camber"),
     ("lateral", "longitudinal", "combined", "aligning")),
    ("kappa_induced", ("fy_kappa_induced", "fy_kappa_induced_camber", "fy_kappa_induced_load",
                       "kappa_induced_slip_ratio", "kappa_induced_alpha_ratio"),
     ("lateral", "combined", "camber")),
    ("vertical", ("cz_nom", "cz_progressivity"), ()),
    ("pressure", ("ky_pressure_change", "mu_y_pressure_change", "kx_pressure_change",
                  "mu_x_pressure_change", "cz_pressure_change", "trail_pressure_change",
                  "c_rr_pressure_change"), ("lateral", "longitudinal", "vertical")),
    ("relaxation", ("sigma_y_nom", "sigma_y_load_ratio", "sigma_x_nom", "sigma_x_load_ratio"),
     ("lateral", "longitudinal")),
    ("rolling", ("c_rr_nom", "c_rr_speed_ratio", "c_rr_load_ratio"), ("longitudinal",)),
)  # fmt: skip

_BLOCK_OF: dict[str, str] = {n: blk for blk, names, _ in _BLOCKS for n in names}
if set(_BLOCK_OF) != set(cat.cv_names()):  # pragma: no cover - guarded by tests
    raise RuntimeError("translation blocks and catalogue disagree")


def _block_deps(block: str, version: str) -> tuple[str, ...]:
    deps = dict((b, d) for b, _n, d in _BLOCKS)[block]
    if block == "relaxation" and version == "5.2":
        return ()  # PTX/PTY lengths do not depend on the slip stiffnesses
    if block == "camber" and version != "5.2":
        return deps  # camber_mz_stiffness depends on everything above
    return deps


def _float_values(batch: MFParameterBatch) -> dict[str, _F]:
    """The parameter arrays of ``batch`` as float arrays (no copy where they already are)."""
    return {k: np.asarray(v, dtype=float) for k, v in batch.values.items()}


def _check_names(names: Sequence[str] | None, version: str) -> tuple[str, ...]:
    if names is None:
        return cat.cv_names(version)
    names = tuple(names)
    seen: set[str] = set()
    for n in names:
        cv = cat.get_cv(n)  # ValueError naming an unknown CV
        if not cv.realisable(version):
            raise ValueError(
                f"characteristic value {n!r} is not realisable in MF {version} "
                f"(available in MF {', '.join(cv.versions)})"
            )
        if n in seen:
            raise ValueError(f"characteristic value {n!r} is given twice")
        seen.add(n)
    return names


def mf_to_cv(params: MFParameterBatch, names: Sequence[str] | None = None) -> np.ndarray:
    """Characteristic values of ``B`` parameter sets: array ``(B, n)`` (SI, catalogue units).

    ``names`` defaults to every CV realisable in ``params.version`` (catalogue
    order). Exact characteristic relations of the MF equations as
    :func:`sim.tire.magic_formula.evaluate` computes them (``limits=False``,
    gamma = 0, NOMPRES, LONGVL, FNOMIN and 0.5 FNOMIN). A CV that a parameter set
    does not define (no peak because C <= 1, a ratio of two zeros ...) is NaN.

    Raises
    ------
    ValueError
        For an unknown CV name or one not realisable in the version.
    """
    names = _check_names(names, params.version)
    blocks = [b for b, n, _ in _BLOCKS if any(x in names for x in n)]
    out = forward(_float_values(params), params.version, blocks, params)
    return np.stack([np.asarray(out[n], dtype=float) for n in names], axis=1)


# ============================================================================ neutral base
#: Neutral MF coefficient values of :func:`neutral_base`: no offsets, asymmetries,
#: pressure or camber effects beyond a generic camber stiffness, scaling factors 1,
#: and generic passenger-car shape coefficients (Pacejka 2012 Table 4.1 ranges /
#: MFeval 4.0 readTIR defaults rounded). Keys not listed take the MFeval defaults
#: of :data:`sim.tire.tir_defaults.MF_DEFAULTS`, except that every ``L*`` is 1.
NEUTRAL_COEFFICIENTS: Mapping[str, float] = {
    # longitudinal
    "PCX1": 1.6, "PDX1": 1.2, "PDX2": -0.1, "PDX3": 0.0, "PEX1": 0.0, "PEX2": 0.0,
    "PEX3": 0.0, "PEX4": 0.0, "PKX1": 20.0, "PKX2": 0.0, "PKX3": 0.0, "PHX1": 0.0,
    "PHX2": 0.0, "PVX1": 0.0, "PVX2": 0.0,
    # lateral
    "PCY1": 1.3, "PDY1": 1.0, "PDY2": -0.1, "PDY3": 0.0, "PEY1": -0.5, "PEY2": 0.0,
    "PEY3": 0.0, "PEY4": 0.0, "PEY5": 0.0, "PKY1": -15.0, "PKY2": 1.7, "PKY3": 0.0,
    "PKY4": 2.0, "PKY5": 0.0, "PKY6": -1.0, "PKY7": 0.0, "PHY1": 0.0, "PHY2": 0.0,
    "PHY3": 0.0, "PVY1": 0.0, "PVY2": 0.0, "PVY3": 0.0, "PVY4": 0.0,
    # pressure
    "PPX1": 0.0, "PPX2": 0.0, "PPX3": 0.0, "PPX4": 0.0, "PPY1": 0.0, "PPY2": 0.0,
    "PPY3": 0.0, "PPY4": 0.0, "PPY5": 0.0, "PPZ1": 0.0, "PPZ2": 0.0, "PFZ1": 0.0,
    "PPMX1": 0.0,
    # combined slip (no kappa-induced side force)
    "RBX1": 15.0, "RBX2": 10.0, "RBX3": 0.0, "RCX1": 1.0, "REX1": 0.0, "REX2": 0.0,
    "RHX1": 0.0, "RBY1": 10.0, "RBY2": 10.0, "RBY3": 0.0, "RBY4": 0.0, "RCY1": 1.0,
    "REY1": 0.0, "REY2": 0.0, "RHY1": 0.0, "RHY2": 0.0, "RVY1": 0.0, "RVY2": 0.0,
    "RVY3": 0.0, "RVY4": 20.0, "RVY5": 2.0, "RVY6": 10.0,
    # aligning torque
    "QBZ1": 10.0, "QBZ2": 0.0, "QBZ3": 0.0, "QBZ4": 0.0, "QBZ5": 0.0, "QBZ9": 10.0,
    "QBZ10": 0.0, "QCZ1": 1.2, "QDZ1": 0.1, "QDZ2": 0.0, "QDZ3": 0.0, "QDZ4": 0.0,
    "QDZ6": 0.0, "QDZ7": 0.0, "QDZ8": -0.05, "QDZ9": 0.0, "QDZ10": 0.0, "QDZ11": 0.0,
    "QEZ1": -1.0, "QEZ2": 0.0, "QEZ3": 0.0, "QEZ4": 0.0, "QEZ5": 0.0, "QHZ1": 0.0,
    "QHZ2": 0.0, "QHZ3": 0.0, "QHZ4": 0.0, "SSZ1": 0.0, "SSZ2": 0.0, "SSZ3": 0.0,
    "SSZ4": 0.0,
    # overturning, rolling resistance
    "QSX1": 0.0, "QSX2": 0.0, "QSX3": 0.0, "QSX12": 0.0, "QSX13": 0.0, "QSX14": 0.0,
    "QSY1": 0.01, "QSY2": 0.0, "QSY3": 0.0, "QSY4": 0.0, "QSY5": 0.0, "QSY6": 0.0,
    "QSY7": 1.0, "QSY8": 0.0,
    # vertical and structural
    "VERTICAL_STIFFNESS": 200000.0, "Q_FZ2": 1e-4, "Q_V1": 0.0, "Q_V2": 0.0,
    "Q_FCX": 0.0, "Q_FCY": 0.0, "Q_RE0": 1.0, "LONGITUDINAL_STIFFNESS": 300000.0,
    "LATERAL_STIFFNESS": 100000.0, "PCFX1": 0.0, "PCFX2": 0.0, "PCFX3": 0.0,
    "PCFY1": 0.0, "PCFY2": 0.0, "PCFY3": 0.0,
    # MF 5.2 relaxation (sigma_kappa = 0.8 R0 at FNOMIN, sigma_alpha max 1.5 R0 at 2 FNOMIN)
    "PTX1": 0.8, "PTX2": 0.0, "PTX3": 0.0, "PTY1": 1.5, "PTY2": 2.0,
}  # fmt: skip

#: Keys copied from the ``like`` tire by :func:`neutral_base` (they are not MF coefficients).
NEUTRAL_COPIED_KEYS: tuple[str, ...] = (
    "FITTYP", "FNOMIN", "UNLOADED_RADIUS", "WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH",
    "LONGVL", "VXLOW", "INFLPRES", "NOMPRES", "FZMIN", "FZMAX", "ALPMIN", "ALPMAX", "KPUMIN",
    "KPUMAX", "CAMMIN", "CAMMAX", "PRESMIN", "PRESMAX", "MASS", "IXX", "IYY", "BELT_MASS",
    "BELT_IXX", "BELT_IYY", "GRAVITY", "BOTTOM_OFFST", "BOTTOM_STIFF",
)  # fmt: skip


def neutral_base(like: Mapping[str, float] | MFParameterBatch) -> MFParameterBatch:
    """A neutral base tire with the dimensions, loads, speeds, pressures and version of ``like``.

    Every MF coefficient is set to the documented neutral value
    (:data:`NEUTRAL_COEFFICIENTS`, else the MFeval default), all scaling factors
    to 1; the keys :data:`NEUTRAL_COPIED_KEYS` (geometry, FNOMIN, LONGVL/VXLOW,
    pressures, validity ranges, inertia) and any key ``like`` has that is not an
    MF coefficient are copied. The result has as many tires as ``like``.
    """

    batch = like if isinstance(like, MFParameterBatch) else MFParameterBatch.from_dict(like)
    b = batch.size
    values: dict[str, np.ndarray] = {}
    for k, v in MF_DEFAULTS.items():
        values[k] = np.full(b, float(v))
    for k in values:
        if (
            k.startswith("L")
            and k[1:].isupper()
            and k not in ("LONGVL", "LATERAL_STIFFNESS", "LONGITUDINAL_STIFFNESS")
        ):
            values[k] = np.ones(b)  # fmt: skip
    for k, v in NEUTRAL_COEFFICIENTS.items():
        values[k] = np.full(b, float(v))
    for k, v in batch.values.items():
        if k in NEUTRAL_COPIED_KEYS or k not in values:
            values[k] = np.array(v, dtype=float)
    return MFParameterBatch(batch.version, values)


# ============================================================================ main entry
def _as_batch(base: MFParameterBatch | Mapping[str, float]) -> MFParameterBatch:
    if isinstance(base, MFParameterBatch):
        return base
    return MFParameterBatch.from_dict(base)


def _check_cvs(cvs: np.ndarray | Sequence, names: tuple[str, ...]) -> np.ndarray:
    X = np.asarray(cvs, dtype=float)
    if X.ndim == 1:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != len(names):
        raise ValueError(f"cvs must have shape (B, {len(names)}) for the given names, got "
                         f"{np.shape(cvs)}")  # fmt: skip
    bad = ~np.isfinite(X)
    if bad.any():
        row, col = (int(v[0]) for v in np.nonzero(bad))
        raise ValueError(
            f"characteristic value {names[col]!r} is not finite ({X[row, col]}) in row {row}"
        )
    return X


#: CVs of recently used single bases (a job translates every batch onto the same base).
_BASE_CV_CACHE: dict[bytes, dict[str, _F]] = {}
_BASE_CV_CACHE_SIZE = 16


def _base_cvs(base: MFParameterBatch) -> dict[str, _F]:
    """Every CV of ``base`` (``forward`` over all blocks), cached by content for one tire."""
    blocks = [n for n, _c, _d in _BLOCKS]
    if base.size != 1:
        return forward(_float_values(base), base.version, blocks, base)
    h = hashlib.blake2b(base.version.encode(), digest_size=16)
    for k in sorted(base.values):
        h.update(k.encode())
        h.update(np.asarray(base.values[k], dtype=float).tobytes())
    key = h.digest()
    hit = _BASE_CV_CACHE.get(key)
    if hit is None:
        hit = forward(_float_values(base), base.version, blocks, base)
        for v in hit.values():
            v.flags.writeable = False
        if len(_BASE_CV_CACHE) >= _BASE_CV_CACHE_SIZE:
            _BASE_CV_CACHE.pop(next(iter(_BASE_CV_CACHE)))
        _BASE_CV_CACHE[key] = hit
    return dict(hit)


def _verify_tolerance(name: str, target: _F) -> _F:
    cv = cat.get_cv(name)
    return VERIFY_RTOL * np.maximum(np.abs(target), 0.1 * (cv.ub - cv.lb))


def cv_to_mf(
    cvs: np.ndarray,
    base: MFParameterBatch | Mapping[str, float],
    names: Sequence[str] | None = None,
    *,
    verify: bool = True,
) -> TranslationResult:
    """MF parameter sets realising CV vectors on top of a base tire.

    Parameters
    ----------
    cvs:
        ``(B, n)`` CV values in catalogue (SI) units, column ``j`` = ``names[j]``;
        a 1-D vector is one individual.
    base:
        The base tire: a batch of 1 (broadcast to ``B``), a batch of ``B``, or a
        parameter dict (one tire, needs ``FITTYP``).
    names:
        The CVs the columns hold; default every CV realisable in the base's
        version. CVs not given keep the base tire's values.
    verify:
        Read the CVs of every feasible result back with :func:`mf_to_cv` and
        declare mismatches (> ``VERIFY_RTOL``) infeasible.

    Returns
    -------
    TranslationResult
        ``params`` (finite everywhere; the base's values for infeasible rows),
        ``feasible`` and ``reasons``.

    Raises
    ------
    ValueError
        For an unknown/duplicate/unrealisable CV name, a shape mismatch, or a
        NaN/inf CV value (naming the CV and the row).
    """
    base_b = _as_batch(base)
    version = base_b.version
    names = _check_names(names, version)
    X = _check_cvs(cvs, names)
    b = X.shape[0]
    if base_b.size not in (1, b):
        raise ValueError(f"base has {base_b.size} tires, cvs has {b} rows")
    base_cv = _base_cvs(base_b)
    if base_b.size == 1:
        base_cv = {k: np.repeat(v, b) for k, v in base_cv.items()}
        base_b = base_b.take(np.zeros(b, dtype=int))
    targets = dict(base_cv)
    for j, n in enumerate(names):
        targets[n] = X[:, j]
    selected = set(names)
    p = Work({k: np.array(v, dtype=float) for k, v in base_b.values.items()})
    p.base = _float_values(base_b)
    feas = Feasibility(b)
    ref = Ref(p)
    dirty: dict[str, bool] = {}
    recomputed: dict[str, np.ndarray] = {}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for blk, blk_names, _deps in _BLOCKS:
            own = [n for n in blk_names if cat.get_cv(n).realisable(version)]
            d = any(n in selected for n in own) or any(dirty[x] for x in _block_deps(blk, version))
            dirty[blk] = d
            if not d or not own:
                continue
            kept = {n for n in own if n in COEFFICIENT_KEPT and n not in selected}
            nan_inherited = np.zeros(b, dtype=bool)
            for n in own:
                if n not in selected and n not in kept:
                    nan_inherited |= ~np.isfinite(targets[n])
            active = ~nan_inherited
            recomputed[blk] = active
            t = {n: np.where(active, targets[n], 0.0) if n in targets and n not in kept
                 else None for n in own}  # fmt: skip
            invert_block(blk, p, ref, t, feas, active, version)
    if verify and recomputed:
        batch = MFParameterBatch(version, dict(p))
        block_names = {x: y for x, y, _ in _BLOCKS}
        check = [n for blk in recomputed for n in block_names[blk]
                 if cat.get_cv(n).realisable(version)
                 and (n in selected or n not in COEFFICIENT_KEPT)]  # fmt: skip
        back = forward(p, version, list(recomputed), batch)
        for n in check:
            active = recomputed[_BLOCK_OF[n]]
            tol = _verify_tolerance(n, targets[n])
            err = np.abs(back[n] - targets[n])
            bad = active & feas.ok & ~(err <= tol)
            feas.fail(bad, lambda i, n=n: (
                f"{n}: the MF parameter set reads back {fmt(back[n][i])} instead of "
                f"{fmt(targets[n][i])}"))  # fmt: skip
    ok = feas.ok
    values = {k: np.where(ok, v, base_b.values[k]) for k, v in dict(p).items()}
    return TranslationResult(MFParameterBatch(version, values), ok.copy(), feas.reasons(), names)
