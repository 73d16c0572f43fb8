"""Vectorised, NaN-robust operations on batched time signals ``(B, n)``.

Every function works on all ``B`` individuals at once (no Python loop over
rows). Conventions:

* a *fractional index* ``f`` denotes the time ``t0 + f dt`` of a uniformly
  sampled signal; values at fractional indices are linear interpolations;
* per-row bounds ``start``/``stop`` are ``(B,)`` integer sample indices of a
  half-open window ``start <= k < stop``;
* a ``found`` flag accompanies every search; where it is False the returned
  index or value is a harmless placeholder (0 or NaN) that the caller must mask;
* non-finite samples never raise: callers run under ``np.errstate(all="ignore")``
  and mask them explicitly.
"""

from __future__ import annotations

import numpy as np

#: Relative tolerance on the spacing of a "uniform" time vector.
UNIFORM_RTOL = 1e-6


def uniform_step(t: np.ndarray) -> float:
    """Sample interval ``dt`` [s] of a uniformly spaced, increasing time vector.

    Raises
    ------
    ValueError
        If ``t`` is not 1-D with at least 3 finite, uniformly increasing samples.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError(f"time vector must be 1-D with >= 3 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("time vector contains non-finite values")
    d = np.diff(t)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if dt <= 0 or np.max(np.abs(d - dt)) > UNIFORM_RTOL * dt + 1e-12:
        raise ValueError("time vector is not uniformly increasing")
    return dt


def rows(x: np.ndarray) -> np.ndarray:
    """Row indices ``0..B-1`` of a ``(B, n)`` array, for fancy indexing."""
    return np.arange(x.shape[0])


def time_index(tq: np.ndarray, t0: float, dt: float, n: int, mode: str = "ceil") -> np.ndarray:
    """Sample index of times ``tq`` (B,): the first sample at/after (``ceil``), the last
    at/before (``floor``) or the nearest (``round``), clipped to ``[0, n-1]``.

    Non-finite times map to 0 (the caller masks those rows).
    """
    f = (np.asarray(tq, dtype=float) - t0) / dt
    f = np.nan_to_num(f, nan=0.0, posinf=n - 1, neginf=0.0)
    eps = 1e-9
    if mode == "ceil":
        k = np.ceil(f - eps)
    elif mode == "floor":
        k = np.floor(f + eps)
    elif mode == "round":
        k = np.rint(f)
    else:
        raise ValueError(f"unknown rounding mode {mode!r}")
    return np.clip(k, 0, n - 1).astype(np.intp)


def first_true(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the first True per row and whether one exists."""
    idx = np.argmax(mask, axis=1)
    return idx, mask[rows(mask), idx]


def last_true(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the last True per row and whether one exists."""
    n = mask.shape[1]
    idx = n - 1 - np.argmax(mask[:, ::-1], axis=1)
    return idx, mask[rows(mask), idx]


def valid_until(*signals: np.ndarray) -> np.ndarray:
    """Per row the first index at which any of ``signals`` is non-finite (``n`` if none).

    Samples ``0 <= k < valid_until`` are the individual's usable data: the finite
    record before a failure or before a braking run's normal end.
    """
    fin = np.logical_and.reduce([np.isfinite(s) for s in signals])
    k, found = first_true(~fin)
    return np.where(found, k, fin.shape[1])


def window(n: int, start: np.ndarray, stop: np.ndarray) -> np.ndarray:
    """Boolean ``(B, n)`` mask of ``start <= k < stop`` per row."""
    k = np.arange(n)
    return (k >= np.asarray(start)[:, None]) & (k < np.asarray(stop)[:, None])


def take(x: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``x[b, idx[b]]`` per row (``idx`` clipped into range)."""
    i = np.clip(np.asarray(idx, dtype=np.intp), 0, x.shape[1] - 1)
    return x[rows(x), i]


def at_index(x: np.ndarray, fidx: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``x`` at fractional sample indices ``fidx`` (B,).

    At an integer index the sample itself is returned (a NaN neighbour does not matter).
    """
    n = x.shape[1]
    f = np.clip(np.nan_to_num(np.asarray(fidx, dtype=float)), 0.0, n - 1.0)
    k = np.floor(f).astype(np.intp)
    w = f - k
    r = rows(x)
    x0 = x[r, k]
    x1 = x[r, np.minimum(k + 1, n - 1)]
    return np.where(w > 0, x0 + w * (x1 - x0), x0)


def at_time(x: np.ndarray, tq: np.ndarray, t0: float, dt: float) -> np.ndarray:
    """Linear interpolation of ``x`` at times ``tq`` (B,) [s]."""
    return at_index(x, (np.asarray(tq, dtype=float) - t0) / dt)


def first_crossing(
    x: np.ndarray, level: np.ndarray | float, start: np.ndarray, stop: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """First upward reach of ``level`` inside ``[start, stop)``, at sub-sample resolution.

    The first sample ``k`` with ``x[k] >= level`` is located; if the preceding
    sample lies inside the window and below the level, the crossing is placed by
    linear interpolation between ``k-1`` and ``k``, otherwise at ``k``. For a
    downward crossing pass ``-x`` and ``-level``.

    Returns
    -------
    fidx, found:
        Fractional index of the crossing (B,) and whether it exists.
    """
    n = x.shape[1]
    lev = np.broadcast_to(np.asarray(level, dtype=float), (x.shape[0],))
    w = window(n, start, stop)
    k, found = first_true(w & (x >= lev[:, None]))
    x1 = take(x, k)
    x0 = take(x, k - 1)
    interp = found & (k - 1 >= np.asarray(start)) & (x0 < lev)
    frac = np.where(interp, (lev - x0) / np.where(interp, x1 - x0, 1.0), 0.0)
    return np.where(interp, k - 1 + frac, k).astype(float), found


def masked_mean(x: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``x`` over ``mask`` per row (NaN if empty) and the sample count."""
    m = mask & np.isfinite(x)
    cnt = m.sum(axis=1)
    s = np.where(m, x, 0.0).sum(axis=1)
    return np.where(cnt > 0, s / np.maximum(cnt, 1), np.nan), cnt


def masked_slope(x: np.ndarray, y: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares slope ``dy/dx`` of ``y = a + b x`` over ``mask`` per row.

    Closed form on centred sums, ``b = sum(dx dy) / sum(dx^2)`` with
    ``dx = x - mean(x)``; NaN where fewer than 2 samples or no spread in ``x``.

    Returns
    -------
    slope, count:
        ``(B,)`` slope and number of samples used.
    """
    m = mask & np.isfinite(x) & np.isfinite(y)
    mx, cnt = masked_mean(x, m)
    my, _ = masked_mean(y, m)
    dx = np.where(m, x - mx[:, None], 0.0)
    dy = np.where(m, y - my[:, None], 0.0)
    sxx = (dx * dx).sum(axis=1)
    ok = (cnt >= 2) & (sxx > 0)
    return np.where(ok, (dx * dy).sum(axis=1) / np.where(ok, sxx, 1.0), np.nan), cnt


def masked_argmax(x: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the maximum of ``x`` over ``mask`` per row and whether the mask is non-empty."""
    m = mask & np.isfinite(x)
    idx = np.argmax(np.where(m, x, -np.inf), axis=1)
    return idx, m[rows(x), idx]


def parabolic_vertex(x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sub-sample refinement of a local extremum at sample ``idx`` (B,).

    Fits the parabola through samples ``idx-1, idx, idx+1`` and returns its vertex:
    offset ``p = (x[-1] - x[+1]) / (2 (x[-1] - 2 x[0] + x[+1]))`` (|p| <= 1/2 for a
    true local extremum) and value ``x[0] - (x[-1] - x[+1]) p / 4``. At the ends of
    the record or for a flat triple the sample itself is returned (p = 0).
    """
    n = x.shape[1]
    i = np.clip(np.asarray(idx, dtype=np.intp), 1, n - 2)
    r = rows(x)
    y0, y1, y2 = x[r, i - 1], x[r, i], x[r, i + 1]
    den = y0 - 2.0 * y1 + y2
    inner = (np.asarray(idx) >= 1) & (np.asarray(idx) <= n - 2) & (den != 0) & np.isfinite(den)
    p = np.where(inner, 0.5 * (y0 - y2) / np.where(inner, den, 1.0), 0.0)
    p = np.clip(p, -0.5, 0.5)
    val = np.where(inner, y1 - 0.25 * (y0 - y2) * p, take(x, idx))
    return p, val


def moving_average(x: np.ndarray, half: int) -> np.ndarray:
    """Centred moving average over ``2 half + 1`` samples (B, n).

    NaN where the window leaves the record or contains a non-finite sample, so
    the smoothed signal never mixes data with a failure tail.
    """
    b, n = x.shape
    w = 2 * half + 1
    out = np.full((b, n), np.nan)
    if n < w:
        return out
    fin = np.isfinite(x)
    c = np.zeros((b, n + 1))
    np.cumsum(np.where(fin, x, 0.0), axis=1, out=c[:, 1:])
    cnt = np.zeros((b, n + 1), dtype=np.intp)
    np.cumsum(fin, axis=1, out=cnt[:, 1:])
    s = c[:, w:] - c[:, :-w]
    full = (cnt[:, w:] - cnt[:, :-w]) == w
    out[:, half : n - half] = np.where(full, s / w, np.nan)
    return out


def central_rate(x: np.ndarray, half: int, dt: float) -> np.ndarray:
    """Time derivative by the central difference ``(x[k+h] - x[k-h]) / (2 h dt)``.

    Equals the ``2h``-sample moving average of the derivative; NaN at the record ends.
    """
    out = np.full(x.shape, np.nan)
    h = max(int(half), 1)
    if x.shape[1] > 2 * h:
        out[:, h:-h] = (x[:, 2 * h :] - x[:, : -2 * h]) / (2 * h * dt)
    return out


def fundamental(x: np.ndarray, mask: np.ndarray, t: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Complex Fourier coefficient ``sum_k x_k exp(-j omega t_k)`` over ``mask`` (B,).

    Over a whole number of periods, ``x = A sin(omega t - phi)`` gives a coefficient
    of magnitude proportional to ``A`` and argument ``-phi - pi/2``; ratios and
    differences of arguments between two signals are therefore gain and phase.
    """
    ph = np.asarray(omega, dtype=float)[:, None] * t[None, :]
    m = mask & np.isfinite(x)
    xm = np.where(m, x, 0.0)
    return (xm * np.cos(ph)).sum(axis=1) - 1j * (xm * np.sin(ph)).sum(axis=1)
