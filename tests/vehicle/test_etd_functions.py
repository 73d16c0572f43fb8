"""The φ-functions of the ETD3RK scheme against an independent reference (scipy's expm)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from sim.vehicle.dt_kernel import N_FUN, block_functions


def reference(m: np.ndarray) -> list[np.ndarray]:
    """φ1(M/2), e^M, φ1(M), φ2(M), φ3(M) from the exponential of an augmented matrix.

    exp([[M, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]) holds φ1, φ2, φ3 in its
    first block row (Al-Mohy & Higham 2011, Thm. 2.1 / Saad 1992); no closed forms involved.
    """

    def phis(a: np.ndarray) -> tuple[np.ndarray, ...]:
        n = a.shape[0]
        big = np.zeros((4 * n, 4 * n))
        big[:n, :n] = a
        for k in range(3):
            big[k * n : (k + 1) * n, (k + 1) * n : (k + 2) * n] = np.eye(n)
        e = expm(big)
        return e[:n, :n], e[:n, n : 2 * n], e[:n, 2 * n : 3 * n], e[:n, 3 * n :]

    half = phis(m / 2)[1]
    ex, p1, p2, p3 = phis(m)
    return [half, ex, p1, p2, p3]


CASES = {
    "tire-wheel mode (complex pair)": [[0.0, -260.0], [0.84, -0.48]],
    "ABS active (triangular, real)": [[-0.5, 0.0], [0.84, -0.48]],
    "real distinct": [[-1.2, 0.3], [0.5, -0.2]],
    "diagonal": [[-0.7, 0.0], [0.0, -1.9]],
    "equal diagonal": [[-0.7, 0.0], [0.0, -0.7]],
    "nearly confluent": [[-1.0, 1e-9], [1e-9, -1.0 + 1e-12]],
    "tiny (series branch)": [[-0.004, -0.002], [0.001, -0.003]],
    "standstill": [[0.0, 0.0], [0.0, 0.0]],
}


@pytest.mark.parametrize("name", list(CASES))
def test_block_functions_match_expm(name):
    m = np.array(CASES[name])
    out = np.empty((N_FUN, 4))
    block_functions(m[0, 0], m[0, 1], m[1, 0], m[1, 1], out)
    for f, ref in enumerate(reference(m)):
        np.testing.assert_allclose(out[f].reshape(2, 2), ref, rtol=1e-8, atol=1e-10,
                                   err_msg=f"function {f}")  # fmt: skip
