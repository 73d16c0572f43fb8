"""Variation and survival operators of the binary GA, vectorised over the population.

Every function takes the generator of the current generation, so a generation's offspring
depend only on (seed, generation) and the population (exact resume).
"""

from __future__ import annotations

import numpy as np


def mating_pairs(n_parents: int, n_children: int, rng: np.random.Generator) -> np.ndarray:
    """Parent indices (m, 2), ``m = ceil(n_children/2)``: uniform random pairing.

    Parents are drawn as successive random permutations, so every parent mates before any
    mates twice; the method applies its selection pressure at survival, not at mating.
    """
    m = (n_children + 1) // 2
    reps = -(-2 * m // n_parents)
    order = np.concatenate([rng.permutation(n_parents) for _ in range(reps)])[: 2 * m]
    return order.reshape(m, 2)


def tournament_pairs(
    errors: np.ndarray, n_children: int, rng: np.random.Generator, size: int = 2
) -> np.ndarray:
    """Parent indices (m, 2), ``m = ceil(n_children/2)``, each the fittest of ``size`` drawn
    uniformly with replacement (tournament selection; ties to the lower index)."""
    m = (n_children + 1) // 2
    cand = rng.integers(0, errors.size, size=(2 * m, size))
    best = cand[np.arange(2 * m), np.argmin(errors[cand], axis=1)]
    return best.reshape(m, 2)


def n_point_crossover(
    a: np.ndarray, b: np.ndarray, n_points: int, p_crossover: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """n-point crossover of gene rows ``a``, ``b`` (m, L) → two children each.

    Each pair is crossed with probability ``p_crossover`` at ``n_points`` distinct cut
    positions in 1 .. L−1 (segments alternate between the parents); otherwise the children
    are copies. At every locus the two children hold the two parents' genes (conserved).
    """
    m, length = a.shape
    n = min(n_points, length - 1)
    swap = np.zeros((m, length), dtype=bool)
    if n > 0:
        keys = rng.random((m, length - 1))
        cuts = np.argpartition(keys, n - 1, axis=1)[:, :n] + 1 if n < length - 1 else None
        marks = np.zeros((m, length), dtype=np.int8)
        if cuts is None:
            marks[:, 1:] = 1
        else:
            np.put_along_axis(marks, cuts, 1, axis=1)
        swap = (np.cumsum(marks, axis=1) % 2).astype(bool)
    crossed = rng.random(m) < p_crossover
    swap &= crossed[:, None]
    return np.where(swap, b, a), np.where(swap, a, b)


def mutate(
    genes: np.ndarray, p: float, unit: str, d: int, bits: int, rng: np.random.Generator
) -> np.ndarray:
    """Bit-flip mutation with rate ``p``.

    ``unit="variable"``: each design variable mutates with probability ``p`` by flipping one
    of its bits chosen uniformly; ``unit="bit"``: every bit flips with probability ``p``.
    """
    m = genes.shape[0]
    if unit == "bit":
        flips = rng.random(genes.shape) < p
    else:
        hit = rng.random((m, d)) < p
        pos = rng.integers(0, bits, size=(m, d))
        flips = np.zeros((m, d, bits), dtype=bool)
        np.put_along_axis(flips, pos[..., None], hit[..., None], axis=2)
        flips = flips.reshape(m, d * bits)
    return genes ^ flips.astype(np.uint8)


def survivors(errors: np.ndarray, codes: np.ndarray, n: int) -> np.ndarray:
    """Indices of the ``n`` fittest distinct genomes (ascending error, stable).

    Elitist (μ + λ) survival: parents and children compete; a genome that occurs twice keeps
    only its first (fittest, earliest) copy, so duplicates do not crowd out diversity. If
    fewer than ``n`` distinct genomes exist, duplicates fill up in order.
    """
    order = np.argsort(errors, kind="stable")
    _, first = np.unique(codes[order], axis=0, return_index=True)
    keep = np.zeros(order.size, dtype=bool)
    keep[first] = True
    return np.concatenate([order[keep], order[~keep]])[:n]
