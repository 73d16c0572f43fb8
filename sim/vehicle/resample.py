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
output inside the steps next to it.
"""

from __future__ import annotations

import numpy as np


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
    nodes = np.asarray(nodes, dtype=np.int64)
    n = nodes.size
    u = np.arange(nodes[-1] + 1)
    if n == u.size:  # every step is dt
        return np.array(y, dtype=float)
    j = np.clip(np.searchsorted(nodes, u, side="right") - 1, 0, n - 2)
    at = np.minimum(np.searchsorted(nodes, u), n - 1)
    on_node = nodes[at] == u
    k = min(4, n)
    first = np.clip(j - 1, 0, n - k)
    x = nodes.astype(float)
    uf = u.astype(float)
    out = np.zeros((y.shape[0], u.size))
    for c in range(k):
        w = np.ones(u.size)
        xc = x[first + c]
        for d in range(k):
            if d != c:
                xd = x[first + d]
                w *= (uf - xd) / (xc - xd)
        out += w * y[:, first + c]
    return np.where(on_node, y[:, at], out)
