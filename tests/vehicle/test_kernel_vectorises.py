"""Every loop of the vehicle model's time step over a chunk's lanes compiles to SIMD code.

The speed of the batched simulation (ADR 0022) rests on it: a loop that LLVM leaves scalar costs
about 8x per lane on AVX-512. The loops are compiled afresh (a function loaded from numba's
cache carries no IR) with the module's own options and the array types the time loop passes;
the test counts LLVM vector types in the result. It fails when a change (a conditional load, a
library call, a new row written without the memory-check threshold of :mod:`sim.vmath`, a
reduction over wheels inside the lane loop) stops a loop from vectorising.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from numba import njit

from sim import vmath
from sim.vehicle import dt_kernel as kern
from tests.test_vmath import _simd_cpu

NB = 16
NS = kern.N_STATE


def _fresh(dispatcher):
    return njit(fastmath=vmath.FASTMATH, error_model="numpy",
                pipeline_class=vmath.NoAliasCompiler)(dispatcher.py_func)  # fmt: skip


def _vector_ops(fn) -> int:
    return len(re.findall(r"<(?:2|4|8) x double>", "".join(fn.inspect_llvm().values())))


def _rows(*shape):
    return np.ones(shape)


CASES = {
    "wheel kinematics": (kern._wheel_kinematics, lambda: (
        NB, 1, _rows(NS, NB), _rows(NB), 1.2, 0.8, 0.0, 0.1, _rows(NB), _rows(NB), _rows(NB),
        _rows(6, NB), _rows(kern.N_KIN, NB))),
    "wheel forces": (kern._wheel_forces, lambda: (
        NB, 1, _rows(NS, NB), _rows(NS, NB), _rows(kern.N_SIGNAL, NB), _rows(kern.N_JAC, NB),
        _rows(5, NB), _rows(kern.N_KIN, NB), _rows(NB), _rows(NB), 1.2, 0.8, 0.5, 0.6, 20.0, 0.0,
        1500.0, 1.0, True, _rows(3, NB))),
    "body motion": (kern._body_motion, lambda: (
        NB, _rows(NS, NB), _rows(NS, NB), _rows(kern.N_SIGNAL, NB), _rows(3, NB), _rows(NB), 20.0,
        0.0, _rows(kern.N_VEH))),
    "block functions": (kern._wheel_block_functions, lambda: (
        NB, _rows(kern.N_JAC, NB), _rows(kern.N_FUN, 4, NB), _rows(kern.N_FUN, NB), 0.005)),
    "stiff scalar stage": (kern._scalar_stage, lambda: (
        2, NB, 7, *[_rows(NS, NB) for _ in range(7)], *[_rows(NB) for _ in range(6)], 0.005)),
    "state update": (kern._kutta, lambda: (
        NB, _rows(NS, NB), _rows(NS, NB), 0.005, _rows(NS, NB), _rows(NS, NB), _rows(NS, NB))),
}  # fmt: skip


@pytest.mark.skipif(not _simd_cpu(), reason="the CPU has no AVX (no SIMD doubles beyond SSE2)")
@pytest.mark.parametrize("name", list(CASES))
def test_lane_loop_vectorises(name):
    dispatcher, make_args = CASES[name]
    fn = _fresh(dispatcher)
    fn(*make_args())
    assert _vector_ops(fn) > 40, f"the {name} loop over lanes did not vectorise"
