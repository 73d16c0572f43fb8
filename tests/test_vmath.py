"""The vectorisable elementary functions (:mod:`sim.vmath`) against the C library.

Each function is compiled into a loop over an array, as the kernels use it, and compared with
NumPy's (correctly rounded to within 1 ulp) results over wide, log-spaced ranges of both signs;
the special values follow C99. The loop must also vectorise (AVX/AVX-512 where the CPU has it).
"""

from __future__ import annotations

import re

import numba
import numpy as np
import pytest
from numba import njit

from sim import vmath

RNG = np.random.default_rng(20261225)


def _simd_cpu() -> bool:
    features = numba.config.ENABLE_AVX and numba.core.config.CPU_FEATURES  # "" if unset
    import llvmlite.binding as llvm

    return "+avx" in (features or llvm.get_host_cpu_features().flatten())


def _spread(lo_exp: float, hi_exp: float, n: int = 200_000, signed: bool = True) -> np.ndarray:
    x = 10.0 ** RNG.uniform(lo_exp, hi_exp, n)
    return x * RNG.choice([-1.0, 1.0], n) if signed else x


def _loop1(f):
    """A compiled loop ``out[i] = f(x[i])``, as the kernels use these functions."""

    @njit(fastmath=vmath.FASTMATH, error_model="numpy")
    def loop(x, out):
        for i in range(x.size):
            out[i] = f(x[i])

    return loop


def _loop2(f):
    """A compiled loop ``out[i] = f(a[i], b[i])``."""

    @njit(fastmath=vmath.FASTMATH, error_model="numpy")
    def loop(a, b, out):
        for i in range(a.size):
            out[i] = f(a[i], b[i])

    return loop


_loop_atan, _loop_sin, _loop_cos = _loop1(vmath.atan), _loop1(vmath.sin), _loop1(vmath.cos)
_loop_tan, _loop_exp, _loop_log = _loop1(vmath.tan), _loop1(vmath.exp), _loop1(vmath.log)
_loop_atan2, _loop_pow = _loop2(vmath.atan2), _loop2(vmath.pow_pos)


def _apply(loop, *args):
    out = np.empty_like(args[0])
    loop(*args, out)
    return out


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


@pytest.mark.parametrize(
    ("loop", "ref", "x", "tol"),
    [
        (_loop_atan, np.arctan, _spread(-12, 12), 4e-16),
        (_loop_sin, np.sin, _spread(-8, 5), 1e-15),
        (_loop_cos, np.cos, _spread(-8, 5), 1e-15),
        (_loop_tan, np.tan, _spread(-8, 3), 2e-15),
        (_loop_exp, np.exp, RNG.uniform(-708, 709, 200_000), 4e-16),
        (_loop_log, np.log, _spread(-300, 300, signed=False), 4e-16),
    ],
    ids=["atan", "sin", "cos", "tan", "exp", "log"],
)
def test_matches_the_c_library(loop, ref, x, tol):
    assert _rel(_apply(loop, x), ref(x)) < tol


def test_sin_cos_near_their_zeros_are_accurate_in_absolute_terms():
    """Near kπ the relative error of sin is unbounded for any method; the absolute error
    stays at the rounding level of the argument."""
    k = np.arange(-2000, 2001, dtype=float)
    x = k * np.pi + RNG.uniform(-1e-6, 1e-6, k.size)
    assert np.max(np.abs(_apply(_loop_sin, x) - np.sin(x))) < 1e-15 * np.max(np.abs(x))
    assert np.max(np.abs(_apply(_loop_cos, x + np.pi / 2) - np.cos(x + np.pi / 2))) < 2e-12


def test_log_near_one_and_subnormals():
    x = 1.0 + RNG.uniform(-1e-3, 1e-3, 100_000)
    assert np.max(np.abs(_apply(_loop_log, x) - np.log(x))) < 2e-19 + 1e-16 * 1e-3
    sub = 10.0 ** RNG.uniform(-320, -308, 10_000)
    assert _rel(_apply(_loop_log, sub), np.log(sub)) < 4e-16


def test_atan2_all_quadrants():
    y, x = RNG.standard_normal(100_000) * 10, RNG.standard_normal(100_000) * 10
    assert np.max(np.abs(_apply(_loop_atan2, y, x) - np.arctan2(y, x))) < 1e-15
    axes = np.array([0.0, 1.0, 0.0, -1.0]), np.array([1.0, 0.0, -1.0, 0.0])
    np.testing.assert_array_equal(_apply(_loop_atan2, *axes), np.arctan2(*axes))


def test_pow_pos():
    x = _spread(-5, 5, signed=False)
    y = RNG.uniform(-3, 3, x.size)
    got = _apply(_loop_pow, x, y)
    bound = 4e-16 * (1.0 + np.abs(y * np.log(x))) * 4
    assert np.all(np.abs(got - x**y) <= bound * np.abs(x**y))
    zero = np.zeros(3)
    np.testing.assert_array_equal(_apply(_loop_pow, zero, np.array([0.5, 0.0, -0.5])),
                                  [0.0, 1.0, np.inf])  # fmt: skip


def test_special_values_follow_c99():
    nan, inf = np.nan, np.inf
    cases = {
        _loop_atan: ([nan, inf, -inf, 0.0], [nan, np.pi / 2, -np.pi / 2, 0.0]),
        _loop_sin: ([nan, inf, -inf, 0.0], [nan, nan, nan, 0.0]),
        _loop_cos: ([nan, inf, -inf, 0.0], [nan, nan, nan, 1.0]),
        _loop_exp: ([nan, inf, -inf, 0.0, 710.0, -746.0, 1e4], [nan, inf, 0.0, 1.0, inf, 0.0, inf]),
        _loop_log: ([nan, inf, -inf, 0.0, -1.0, 1.0], [nan, inf, nan, -inf, nan, 0.0]),
    }
    for loop, (x, want) in cases.items():
        np.testing.assert_array_equal(_apply(loop, np.array(x)), np.array(want), err_msg=str(loop))


def _vector_ops(dispatcher) -> int:
    ir = "".join(dispatcher.inspect_llvm().values())
    return len(re.findall(r"<(?:2|4|8) x double>", ir))


@pytest.mark.skipif(not _simd_cpu(), reason="the CPU has no AVX (no SIMD doubles beyond SSE2)")
def test_the_loops_vectorise():
    """The point of the module: loops over these functions, and the vehicle model's loop over
    the Magic Formula at every wheel, compile to SIMD instructions (LLVM's vector types)."""
    _apply(_loop_atan, np.linspace(-2, 2, 64))
    assert _vector_ops(_loop_atan) > 20, "the atan loop did not vectorise"
    from sim.vehicle import dt_kernel

    # a fresh compilation (a function loaded from numba's cache has no IR to inspect)
    _tires = njit(fastmath=vmath.FASTMATH, error_model="numpy",
                  pipeline_class=vmath.NoAliasCompiler)(dt_kernel._tires.py_func)  # fmt: skip
    n = 16
    pt = np.ones((164, n))
    args = [np.full(n, 1.0) for _ in range(11)]
    _tires(pt, np.zeros(n, dtype=np.bool_), *args)
    assert _vector_ops(_tires) > 500, "the tire loop of the vehicle model did not vectorise"
