"""Binary coding of design vectors: an integer grid of 2^bits levels per variable, Gray-coded.

Variable j with bounds [lb_j, ub_j] is represented by the integer ``c ∈ {0 .. 2^bits − 1}``,
``x = lb + c (ub − lb) / (2^bits − 1)``; the resolution is ``(ub − lb)/(2^bits − 1)`` (16 bits:
1.5e-5 of the range). The integer is stored as ``bits`` genes, most significant first, either
in plain binary or in reflected Gray code ``g = c XOR (c >> 1)``.

Why Gray by default: neighbouring grid values differ in exactly one bit, so a single bit flip
can always move a variable by one step; in plain binary the step from 0111…1 to 1000…0 needs
every bit to flip (a "Hamming cliff"), which stalls the fine convergence to Err < 1 % that the
method needs. Crossover cut points inside a gene recombine high-order and low-order bits as
in plain binary.
"""

from __future__ import annotations

import numpy as np


def levels(bits: int) -> int:
    """Largest grid integer 2^bits − 1."""
    return (1 << bits) - 1


def quantise(x: np.ndarray, lb: np.ndarray, ub: np.ndarray, bits: int) -> np.ndarray:
    """Nearest grid integers of designs ``x`` (n, d), clipped into the box (uint32)."""
    u = (np.asarray(x, dtype=float) - lb) / (ub - lb)
    c = np.rint(np.clip(u, 0.0, 1.0) * levels(bits))
    return c.astype(np.uint32)


def decode(codes: np.ndarray, lb: np.ndarray, ub: np.ndarray, bits: int) -> np.ndarray:
    """Designs of grid integers ``codes`` (n, d): ``lb + c (ub − lb) / (2^bits − 1)``."""
    return lb + codes.astype(float) / levels(bits) * (ub - lb)


def to_gray(c: np.ndarray) -> np.ndarray:
    """Reflected binary Gray code of unsigned integers."""
    return c ^ (c >> 1)


def from_gray(g: np.ndarray) -> np.ndarray:
    """Inverse of :func:`to_gray` (prefix XOR, 5 shifts cover 32 bits)."""
    c = g.copy()
    shift = 1
    while shift < 32:
        c ^= c >> shift
        shift <<= 1
    return c


def codes_to_bits(codes: np.ndarray, bits: int, coding: str) -> np.ndarray:
    """Gene matrix (n, d·bits) of uint8, variable by variable, most significant bit first."""
    c = to_gray(codes) if coding == "gray" else codes
    shifts = np.arange(bits - 1, -1, -1, dtype=np.uint32)
    b = (c[..., None] >> shifts) & np.uint32(1)
    return b.astype(np.uint8).reshape(codes.shape[0], -1)


def bits_to_codes(genes: np.ndarray, d: int, bits: int, coding: str) -> np.ndarray:
    """Grid integers (n, d) of a gene matrix from :func:`codes_to_bits`."""
    weights = (np.uint32(1) << np.arange(bits - 1, -1, -1, dtype=np.uint32)).astype(np.uint32)
    g = (genes.reshape(genes.shape[0], d, bits).astype(np.uint32) * weights).sum(
        axis=2, dtype=np.uint32
    )
    return from_gray(g) if coding == "gray" else g
