"""The method's error-driven schedules of mutation rate and population size.

``p_M(t+1) = (p_M0 − p_Mmin) · (Err(t)/Err0)^β + p_Mmin`` and
``N(t+1) = round((N0 − N_min) · (Err(t)/Err0)^α + N_min)``, with Err(t) the best error of
generation t and Err0 that of generation 0 (the ratio is clipped to [0, 1]; with elitist
survival it never exceeds 1).
"""

from __future__ import annotations

from ga.settings import GASettings


def _ratio(err: float, err0: float) -> float:
    if not err0 > 0:
        return 0.0
    return min(max(err / err0, 0.0), 1.0)


def mutation_rate(err: float, err0: float, s: GASettings) -> float:
    """p_M for the next generation."""
    return (s.p_mutation0 - s.p_mutation_min) * _ratio(err, err0) ** s.beta + s.p_mutation_min


def population_size(err: float, err0: float, s: GASettings) -> int:
    """N for the next generation (rounded half to even, as Python's ``round``)."""
    return round((s.pop0 - s.pop_min) * _ratio(err, err0) ** s.alpha + s.pop_min)
