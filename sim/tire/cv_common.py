"""Shared plumbing of the CV <-> MF translation (:mod:`sim.tire.cv_translate`).

One job: the batch helpers every translation block uses -- reference
conditions of each tire, sign/division/broadcast helpers, the first-sign-change
root on a grid, the two-load linear fit, and the per-individual feasibility
bookkeeping with the guarded write of new coefficients into the working
parameter dict.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from sim.tire import cv_catalogue as cat
from sim.tire.shape import bracketed_root

#: Singularity guard of the MF eps terms (book eq. 4.E6a; MFeval's value, as in the model).
EPS = 1e-6

_F = np.ndarray


# ============================================================================ helpers
def sgn1(x: _F) -> _F:
    """sign with sign(0) = +1 (MFeval)."""
    return np.where(np.asarray(x) < 0, -1.0, 1.0)


def safe_div(a: _F, b: _F) -> _F:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(a, dtype=float) / np.asarray(b, dtype=float)


def col(x: _F) -> _F:
    """(B,) -> (B, 1) for broadcasting against a slip axis."""
    return np.asarray(x, dtype=float)[:, None]


def fmt(v: float) -> str:
    return f"{v:.6g}"


class Ref:
    """Reference conditions of each tire (arrays of shape ``(B,)``)."""

    def __init__(self, p: Mapping[str, _F]) -> None:
        self.F0 = p["FNOMIN"]
        self.F2 = cat.SECOND_LOAD_FACTOR * p["FNOMIN"]
        self.fz0p = p["LFZO"] * p["FNOMIN"]
        self.dfz0 = (self.F0 - self.fz0p) / self.fz0p
        self.dfz2 = (self.F2 - self.fz0p) / self.fz0p
        self.V = p["LONGVL"]
        self.R0 = p["UNLOADED_RADIUS"]
        self.p0 = p["NOMPRES"]

    def dfz(self, F: _F) -> _F:
        return (F - self.fz0p) / self.fz0p


def grid_root(
    h: Callable[[np.ndarray], np.ndarray],
    grid: np.ndarray,
    refine: Callable[[_F], _F] | None = None,
    *,
    xtol: float = 1e-15,
) -> tuple[_F, _F]:
    """First sign change of ``h`` along the last axis of ``grid`` (B, N), refined by Illinois.

    ``h`` maps an array of shape (B, N) or (B,) to the same shape; the bracket is
    refined to the absolute width ``xtol`` (see :func:`sim.tire.shape.bracketed_root`).
    Returns ``(root, ok)`` of shape (B,).
    """
    hg = h(grid)
    fin = np.isfinite(hg)
    change = fin[:, :-1] & fin[:, 1:] & (np.sign(hg[:, :-1]) != np.sign(hg[:, 1:]))
    has = change.any(axis=1)
    k = np.argmax(change, axis=1)
    r = np.arange(grid.shape[0])
    lo = np.where(has, grid[r, k], 0.0)
    hi = np.where(has, grid[r, k + 1], 1.0)
    f1 = refine if refine is not None else h
    x, ok = bracketed_root(f1, lo, hi, xtol=xtol, f_lo=np.where(has, hg[r, k], 1.0),
                           f_hi=np.where(has, hg[r, k + 1], -1.0))  # fmt: skip
    ok = ok & has
    return np.where(ok, x, np.nan), ok


def two_load_linear(v0: _F, v2: _F, dfz0: _F, dfz2: _F) -> tuple[_F, _F]:
    """``(c1, c2)`` with ``c1 + c2 dfz_i = v_i`` at the two loads."""
    c2 = (v2 - v0) / (dfz2 - dfz0)
    return v0 - c2 * dfz0, c2


# ============================================================================ feasibility
class Feasibility:
    """Per-individual feasibility flags with human-readable reasons."""

    def __init__(self, b: int) -> None:
        self.ok = np.ones(b, dtype=bool)
        self.msgs: list[list[str]] = [[] for _ in range(b)]

    def fail(self, mask: np.ndarray, message: Callable[[int], str]) -> None:
        """Mark ``mask`` infeasible; ``message(i)`` formats the reason of individual ``i``."""
        mask = np.asarray(mask, dtype=bool) & self.ok
        for i in np.flatnonzero(mask):  # only the failing individuals, for the text
            self.msgs[i].append(message(int(i)))
        self.ok &= ~mask

    def reasons(self) -> list[str]:
        return ["; ".join(m) for m in self.msgs]


def scaling_ok(feas: Feasibility, active: _F, p: Mapping[str, _F], names: Sequence[str],
               block: str) -> None:  # fmt: skip
    for n in names:
        v = p[n]
        feas.fail(active & ~(np.isfinite(v) & (v != 0)), lambda i, n=n: (
            f"base scaling factor {n} = 0 cannot carry the {block} CVs"))  # fmt: skip


class Work(dict):
    """Working parameter dict (name -> (B,) array) that remembers the base values."""

    base: Mapping[str, _F]


#: Relative difference below which a recomputed coefficient keeps the base value bit for bit
#: (round-off of an unchanged CV; keeps untouched coefficients identical to the base).
_SNAP_RTOL = 1e-9


def write(p: dict[str, _F], new: Mapping[str, _F], feas: Feasibility, active: _F) -> None:
    """Write ``new`` coefficients into ``p`` for active rows; NaN/inf marks a row infeasible.

    Values that differ from the base tire's only by round-off are snapped to the base value.
    """
    finite = np.ones(np.shape(feas.ok), dtype=bool)
    for k, v in new.items():
        v = np.broadcast_to(np.asarray(v, dtype=float), feas.ok.shape)
        bad = ~np.isfinite(v)
        feas.fail(active & bad, lambda i, k=k: f"{k} would not be finite")
        finite &= ~bad
    use = active & feas.ok & finite
    base = getattr(p, "base", None)
    for k, v in new.items():
        v = np.broadcast_to(np.asarray(v, dtype=float), feas.ok.shape)
        if base is not None and k in base:
            b0 = base[k]
            v = np.where(np.abs(v - b0) <= _SNAP_RTOL * np.abs(b0), b0, v)
        p[k] = np.where(use, v, p[k])
