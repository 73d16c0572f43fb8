"""Signals computed at the ends of scheduled steps, onto the uniform output grid.

A step schedule (:meth:`sim.maneuvers.catalogue.ManeuverSettings.schedule`) takes steps of
whole multiples of the output step ``dt``. The integrator records the signals at the step
ends; the OMC extractors read a uniform grid ``t = k dt``. :func:`onto_grid` fills it:

* at a step end the recorded value itself (so wherever the schedule steps by ``dt``, the
  signals are exactly those of a uniform run);
* inside a longer step the cubic through the four nearest step ends (Lagrange form on the
  non-uniform nodes; error O(h⁴ y⁗), i.e. far below the integrator's own error, which
  is O(h³), in the slowly varying phases where the schedule takes long steps).

The interpolation is local, so a non-finite sample (a run that ended early) only removes the
output inside the steps next to it. The weights depend on the schedule only, so they are
computed once per call and every signal of every individual is filled by one compiled loop
(:func:`onto_grid_all`; a NumPy gather per signal cost 26 ms per signal at B = 120 for the
frequency response, more than a third of what its schedule saved).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sim import jit_runtime  # noqa: F401  (before the first @njit: the cache folder)


def grid_weights(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where each output point ``u = 0 .. nodes[-1]`` takes its value from.

    Returns ``(at, first, w)``: ``at[u]`` the index of the node at ``u`` (-1 if ``u`` lies
    inside a step), ``first[u]`` the first of the ``k = min(4, n)`` nodes of its cubic and
    ``w[u, c]`` the Lagrange weight of node ``first[u] + c`` at ``u``.
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    n = nodes.size
    u = np.arange(nodes[-1] + 1)
    j = np.clip(np.searchsorted(nodes, u, side="right") - 1, 0, n - 2)
    at = np.minimum(np.searchsorted(nodes, u), n - 1)
    at = np.where(nodes[at] == u, at, -1)
    k = min(4, n)
    first = np.clip(j - 1, 0, n - k)
    x = nodes.astype(float)
    uf = u.astype(float)
    w = np.ones((u.size, k))
    for c in range(k):
        xc = x[first + c]
        for d in range(k):
            if d != c:
                xd = x[first + d]
                w[:, c] *= (uf - xd) / (xc - xd)
    return at, first, w


@njit(cache=True, error_model="numpy")
def _fill(y, at, first, w, out):
    """``out[s, b, u]`` from ``y[b, :, s]`` by the weights of :func:`grid_weights`."""
    n_b, _, n_s = y.shape
    k = w.shape[1]
    for b in range(n_b):  # one individual's samples stay in cache for all its signals
        for s in range(n_s):  # each output row written contiguously
            for u in range(at.size):
                a = at[u]
                if a >= 0:
                    out[s, b, u] = y[b, a, s]
                else:
                    f = first[u]
                    acc = 0.0
                    for c in range(k):
                        acc += w[u, c] * y[b, f + c, s]
                    out[s, b, u] = acc


def onto_grid_all(nodes: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Every signal of ``y`` ``(B, n, S)`` (samples at ``nodes``, the step ends in units of
    ``dt`` starting at 0) on the uniform grid: ``(S, B, nodes[-1] + 1)``."""
    y = np.ascontiguousarray(y, dtype=float)
    if y.shape[1] == int(nodes[-1]) + 1:  # every step is dt: the samples are the grid
        return np.ascontiguousarray(np.moveaxis(y, 2, 0))
    at, first, w = grid_weights(nodes)
    out = np.empty((y.shape[2], y.shape[0], at.size))
    _fill(y, at, first, w, out)
    return out


def onto_grid(nodes: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Values of ``y`` on the uniform grid ``k = 0 .. nodes[-1]`` (in units of ``dt``).

    Parameters
    ----------
    nodes:
        ``(n,)`` strictly increasing integers, the step ends in units of ``dt``, starting at 0.
    y:
        ``(B, n)`` samples at ``nodes``.

    Returns
    -------
    numpy.ndarray
        ``(B, nodes[-1] + 1)``.
    """
    return onto_grid_all(nodes, np.asarray(y, dtype=float)[:, :, None])[0]
