"""Shape-function math of the generic Magic Formula, vectorised over arrays.

The generic Magic Formula (Pacejka 2012, eq. 4.6 / 4.49; notes §1.2) is

    y(x) = D sin(C atan(B x - E (B x - atan(B x))))

with stiffness factor ``B``, shape factor ``C``, peak factor ``D`` and
curvature factor ``E``. This module holds the characteristic relations the
CV <-> MF translation needs, all elementwise on NumPy arrays (any common
broadcast shape, typically ``(B,)`` = one value per tire) and without Python
loops over elements:

* :func:`magic_formula`, :func:`slope_at_origin` (``K = B C D``),
  :func:`asymptote` (``y_a = D sin(pi C / 2)``) and its inverse
  :func:`shape_from_asymptote`;
* :func:`peak_position` ``x_m(B, C, E)`` (where ``C atan(phi) = pi/2``) and the
  inverse :func:`curvature_from_peak` ``E(B, C, x_m)`` (notes §1.2 table);
* :func:`inverse_rising_branch`: the ``x`` with ``y(x) = y`` on the rising
  branch ``|x| < x_m``;
* :func:`shape_from_limit`: the shape factor ``C`` that makes the curve with
  slope ``K``, peak ``D`` at ``x_m`` pass through ``(x_lim, y_lim)`` -- a
  bracketed 1-D root in ``C`` (notes §1.2, "force at the limit slip");
* :func:`solve_phi` (``u (1 - E) + E atan(u) = phi``) and the generic
  vectorised root finder :func:`bracketed_root` (Illinois regula falsi with
  bisection safeguard) used here and in :mod:`sim.tire.cv_translate`.

The curvature relations assume ``E <= 1`` (MFeval clamps ``E`` to 1), for which
``phi(u) = u - E (u - atan u)`` is strictly increasing. Units are whatever the
caller uses (slip in rad or [-], force in N); ``B`` has the inverse unit of
``x``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ArrayLike = np.ndarray | float

#: Largest |phi| handled by :func:`solve_phi` for ``E = 1`` (``tan`` of it must stay finite).
_HALF_PI = 0.5 * np.pi
#: Machine epsilon of float64.
_EPS = float(np.finfo(float).eps)


def _arr(x: ArrayLike) -> np.ndarray:
    return np.asarray(x, dtype=float)


def phi(u: ArrayLike, E: ArrayLike) -> np.ndarray:
    """Inner argument ``phi = u - E (u - atan u)`` of the Magic Formula, ``u = B x``."""
    u = _arr(u)
    return u - _arr(E) * (u - np.arctan(u))


def magic_formula(
    x: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, E: ArrayLike
) -> np.ndarray:
    """``y = D sin(C atan(B x - E (B x - atan(B x))))`` [Pacejka 2012 eq. 4.49]."""
    return _arr(D) * np.sin(_arr(C) * np.arctan(phi(_arr(B) * _arr(x), E)))


def slope_at_origin(B: ArrayLike, C: ArrayLike, D: ArrayLike) -> np.ndarray:
    """Slope ``dy/dx`` at ``x = 0``: ``K = B C D`` (cornering / slip stiffness, eq. 4.E25)."""
    return _arr(B) * _arr(C) * _arr(D)


def asymptote(C: ArrayLike, D: ArrayLike) -> np.ndarray:
    """Large-slip asymptote ``y_a = D sin(pi C / 2)`` (``x -> inf``, valid for ``E < 1``)."""
    return _arr(D) * np.sin(0.5 * np.pi * _arr(C))


def shape_from_asymptote(ya: ArrayLike, D: ArrayLike, peak: bool = True) -> np.ndarray:
    """Inverse of :func:`asymptote`: ``C = 1 +- (1 - (2/pi) asin(y_a / D))``.

    ``peak=True`` gives the branch ``1 <= C < 2`` (curve with a peak), otherwise
    ``0 < C <= 1``. NaN where ``|y_a / D| > 1``.
    """
    with np.errstate(invalid="ignore"):
        r = 1.0 - (2.0 / np.pi) * np.arcsin(_arr(ya) / _arr(D))
    return 1.0 + r if peak else 1.0 - r


# ---------------------------------------------------------------------------- root finders
def bracketed_root(
    f: Callable[[np.ndarray], np.ndarray],
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    xtol: float = 1e-15,
    rtol: float = 4e-16,
    maxiter: int = 200,
    f_lo: np.ndarray | None = None,
    f_hi: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Elementwise root of ``f`` in ``[lo, hi]`` (Illinois regula falsi + bisection).

    ``f`` maps an array of trial points (shape of ``lo``/``hi`` broadcast) to an
    array of the same shape; all elements are iterated together. Every fourth
    step is a bisection so the bracket at least halves every four steps even
    where the secant stalls.

    Returns
    -------
    (x, ok):
        The root estimate and a boolean mask: ``False`` where ``f(lo)`` and
        ``f(hi)`` had the same sign (or were not finite); ``x`` is NaN there.
    """
    a, b = np.broadcast_arrays(_arr(lo), _arr(hi))
    a, b = a.astype(float).copy(), b.astype(float).copy()
    fa = _arr(f(a)).copy() if f_lo is None else np.broadcast_to(f_lo, a.shape).astype(float)
    fb = _arr(f(b)).copy() if f_hi is None else np.broadcast_to(f_hi, a.shape).astype(float)
    ok = np.isfinite(fa) & np.isfinite(fb) & (np.sign(fa) * np.sign(fb) <= 0)
    x = np.where(np.abs(fa) <= np.abs(fb), a, b)
    done = ~ok | (fa == 0) | (fb == 0)
    for it in range(maxiter):
        if np.all(done):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        lo_, hi_ = np.minimum(a, b), np.maximum(a, b)
        bisect = ~np.isfinite(c) | (c <= lo_) | (c >= hi_) | (it % 4 == 3)
        c = np.where(bisect, 0.5 * (a + b), c)
        c = np.where(done, x, c)
        fc = np.where(done, 0.0, _arr(f(c)))
        same_b = np.sign(fc) == np.sign(fb)
        # Illinois: the end a is kept -> halve its value (not after a bisection step)
        fa = np.where(same_b, np.where(bisect, fa, 0.5 * fa), fb)
        a = np.where(same_b, a, b)
        b, fb = c, fc
        x = np.where(done, x, c)
        done = done | (fc == 0) | (np.abs(b - a) <= xtol + rtol * np.abs(x))
    x = np.where(ok, x, np.nan)
    return x, ok


def solve_phi(target: ArrayLike, E: ArrayLike, *, maxiter: int = 60) -> np.ndarray:
    """Solve ``u (1 - E) + E atan(u) = target`` for ``u`` (``E <= 1``), elementwise.

    ``phi(u)`` is odd and strictly increasing for ``E <= 1``, so the root is
    unique. Bracket: ``[min, max](target, target/(1-E))`` for ``E < 1``; for
    ``E = 1`` the root is ``tan(target)`` (NaN if ``|target| >= pi/2``).

    Safeguarded Newton from the better of two starts (the small-``u`` series
    and the large-``u`` asymptote ``u = (target - E pi/2) / (1 - E)``). An
    element stops once its residual is at round-off level (4 ulp of the
    terms' magnitude) or its step is below 2 ulp; the bracket is only narrowed
    by residuals above that level, so round-off cannot cut the root out of it.
    NaN where ``E > 1``.
    """
    t, E = np.broadcast_arrays(_arr(target), _arr(E))
    s = np.where(t < 0, -1.0, 1.0)
    t = np.abs(t)
    one = E >= 1.0
    c = 1.0 - E
    with np.errstate(divide="ignore", invalid="ignore"):
        alt = np.where(one, t, t / c)
        lo = np.minimum(t, alt)
        hi = np.maximum(t, alt)
        small = np.where(E < 0, t / np.abs(c) ** (1.0 / 3.0), t)
        large = (t - E * _HALF_PI) / c

        def resid(u: np.ndarray) -> np.ndarray:
            return u * c + E * np.arctan(u) - t

        small = np.clip(small, lo, hi)
        large = np.where(np.isfinite(large), np.clip(large, lo, hi), small)
        u = np.where(np.abs(resid(large)) < np.abs(resid(small)), large, small)
        done = one | (E > 1.0) | ~np.isfinite(u)
        for _ in range(maxiter):
            fu = resid(u)
            tol = 4.0 * _EPS * (t + np.abs(E * np.arctan(u)) + np.abs(u * c))
            done |= np.abs(fu) <= tol
            if np.all(done):
                break
            lo = np.where(fu < -tol, u, lo)
            hi = np.where(fu > tol, u, hi)
            un = u - fu / (c + E / (1.0 + u * u))
            outside = ~np.isfinite(un) | (un <= lo) | (un >= hi)
            un = np.where(outside, 0.5 * (lo + hi), un)
            done |= np.abs(un - u) <= 2.0 * _EPS * np.maximum(np.abs(u), 1.0)
            u = np.where(done, u, un)
    exact_one = one & (t < _HALF_PI)
    u = np.where(exact_one, np.tan(np.where(exact_one, t, 0.0)), u)
    u = np.where((one & ~exact_one) | (E > 1.0), np.nan, u)
    return s * u


# ---------------------------------------------------------------------------- peak relations
def peak_position(B: ArrayLike, C: ArrayLike, E: ArrayLike) -> np.ndarray:
    """Slip ``x_m > 0`` of the peak ``y = D`` (``C atan(phi) = pi/2``), for ``B > 0``.

    ``u_m = B x_m`` solves ``phi(u_m) = tan(pi / (2 C))``. NaN where there is no
    peak: ``C <= 1``, ``E > 1``, or ``E = 1`` with ``tan(pi/(2C)) >= pi/2``
    (i.e. ``C <= 1.565``).
    """
    B, C, E = np.broadcast_arrays(_arr(B), _arr(C), _arr(E))
    has = C > 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        target = np.where(has, np.tan(0.5 * np.pi / np.where(has, C, 2.0)), np.nan)
        u = solve_phi(target, E)
        return np.where(has, u / B, np.nan)


def curvature_from_peak(B: ArrayLike, C: ArrayLike, x_m: ArrayLike) -> np.ndarray:
    """Curvature ``E`` that puts the peak at ``x_m`` (notes §1.2, derived from eq. 4.49).

    ``E = (B x_m - tan(pi/(2C))) / (B x_m - atan(B x_m))``. ``E <= 1`` holds iff
    ``atan(B x_m) <= tan(pi/(2C))``.
    """
    u = _arr(B) * _arr(x_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (u - np.tan(0.5 * np.pi / _arr(C))) / (u - np.arctan(u))


def inverse_rising_branch(
    y: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, E_pos: ArrayLike, E_neg: ArrayLike
) -> np.ndarray:
    """The ``x`` on the rising branch with ``y(x) = y`` (``|y| < |D|``, ``B, C, D > 0``).

    ``C atan(phi) = asin(y / D)`` -> ``phi`` -> ``u`` by :func:`solve_phi` ->
    ``x = u / B``. The curvature is ``E_pos`` for ``x >= 0`` and ``E_neg`` for
    ``x < 0`` (MF sign-dependent curvature, eqs. 4.E14/4.E24). NaN for ``|y| >= D``.
    """
    with np.errstate(invalid="ignore"):
        v = _arr(y) / _arr(D)
        inside = np.abs(v) < 1.0
        target = np.tan(np.arcsin(np.where(inside, v, 0.0)) / _arr(C))
    E = np.where(v >= 0, _arr(E_pos), _arr(E_neg))
    u = solve_phi(target, E)
    return np.where(inside, u / _arr(B), np.nan)


def shape_from_limit(
    K: ArrayLike,
    D: ArrayLike,
    x_m: ArrayLike,
    x_lim: ArrayLike,
    y_lim: ArrayLike,
    *,
    eps: float = 0.0,
    c_max: float = 2.0,
    n_grid: int = 48,
    c_ref: ArrayLike | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Shape factor ``C`` from the value ``y_lim`` at a finite limit slip ``x_lim > x_m``.

    For trial ``C``: ``B = K / (C D + eps)``, ``E = E(B, C, x_m)`` (peak kept at
    ``x_m``), and ``y(x_lim) - y_lim = 0`` is solved for ``C`` in ``(1, c_max)``
    (notes §1.2). ``K, D, x_m, x_lim > 0`` and ``0 < y_lim < D``. ``eps`` is the
    model's singularity guard in ``B = K/(C D + eps)`` (MFeval: 1e-6 N).
    Only ``C`` with ``E <= 1`` are admissible; an admissible sign change on a
    grid of ``n_grid`` points is refined with :func:`bracketed_root`. For late
    peaks with ``C`` near 2 the limit value is not monotone in ``C`` (two
    solutions); then the one nearest to ``c_ref`` is taken (default: the
    smallest ``C``).

    Returns
    -------
    (C, B, E, ok):
        ``ok`` is False where no admissible ``C`` exists (then ``C, B, E`` are NaN).
    """
    K, D, x_m, x_lim, y_lim = np.broadcast_arrays(*(_arr(v) for v in (K, D, x_m, x_lim, y_lim)))
    shape = K.shape

    def residual(
        c: np.ndarray, k=K, d=D, xm=x_m, xl=x_lim, yl=y_lim
    ) -> tuple[np.ndarray, np.ndarray]:
        b = k / (c * d + eps)
        e = curvature_from_peak(b, c, xm)
        return magic_formula(xl, b, c, d, e) - yl, e

    # grid of C values in (1, c_max): finer near 1 where E varies fastest
    s = np.linspace(0.0, 1.0, n_grid + 2)[1:-1]
    cg = 1.0 + (c_max - 1.0) * s**1.5
    cgrid = np.broadcast_to(cg, (*shape, n_grid))
    ex = (..., None)
    rg, eg = residual(cgrid, K[ex], D[ex], x_m[ex], x_lim[ex], y_lim[ex])
    admissible = (eg <= 1.0) & np.isfinite(rg)
    change = (
        admissible[..., :-1] & admissible[..., 1:] & (np.sign(rg[..., :-1]) != np.sign(rg[..., 1:]))
    )
    has = change.any(axis=-1)
    if c_ref is None:
        first = np.argmax(change, axis=-1)
    else:
        mid = 0.5 * (cgrid[..., :-1] + cgrid[..., 1:])
        dist = np.where(change, np.abs(mid - np.asarray(c_ref, dtype=float)[..., None]), np.inf)
        first = np.argmin(dist, axis=-1)
    lo = np.take_along_axis(cgrid, first[..., None], axis=-1)[..., 0]
    hi = np.take_along_axis(cgrid, (first + 1)[..., None], axis=-1)[..., 0]
    lo = np.where(has, lo, 1.5)
    hi = np.where(has, hi, 1.5)
    C, ok = bracketed_root(lambda c: residual(c)[0], lo, hi)
    ok = ok & has
    C = np.where(ok, C, np.nan)
    B = K / (C * D + eps)
    E = curvature_from_peak(B, C, x_m)
    ok = ok & (E <= 1.0)
    return np.where(ok, C, np.nan), np.where(ok, B, np.nan), np.where(ok, E, np.nan), ok
