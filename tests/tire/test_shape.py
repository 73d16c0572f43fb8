"""Tests of the Magic Formula shape-function relations (sim.tire.shape, notes §1.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.tire.shape import (
    asymptote,
    bracketed_root,
    curvature_from_peak,
    inverse_rising_branch,
    magic_formula,
    peak_position,
    phi,
    shape_from_asymptote,
    shape_from_limit,
    slope_at_origin,
    solve_phi,
)

# The worked check of the tire-model notes §1.2
B, C, D, E = 10.0, 1.45, 4000.0, -0.5


def test_notes_check_slope_is_bcd() -> None:
    h = 1e-6
    fd = (magic_formula(h, B, C, D, E) - magic_formula(-h, B, C, D, E)) / (2 * h)
    assert fd == pytest.approx(58000.0, rel=1e-9)
    assert slope_at_origin(B, C, D) == pytest.approx(58000.0, rel=1e-15)


def test_notes_check_peak_position_and_value() -> None:
    xm = peak_position(B, C, E)
    assert xm == pytest.approx(0.15943, abs=5e-6)
    assert magic_formula(xm, B, C, D, E) == pytest.approx(D, rel=1e-14)
    # independent: the maximum of a dense curve
    x = np.linspace(0.0, 1.0, 2_000_001)
    y = magic_formula(x, B, C, D, E)
    assert y.max() == pytest.approx(D, rel=1e-10)
    assert x[np.argmax(y)] == pytest.approx(float(xm), abs=1e-6)


def test_notes_check_curvature_from_peak() -> None:
    assert curvature_from_peak(B, C, 0.15943338390571282) == pytest.approx(-0.5, abs=1e-12)
    assert curvature_from_peak(B, C, 0.15943) == pytest.approx(-0.5, abs=1e-4)


def test_notes_check_asymptote_and_shape_factor() -> None:
    ya = asymptote(C, D)
    assert ya == pytest.approx(3041.62, abs=5e-3)
    assert shape_from_asymptote(ya, D) == pytest.approx(1.45, abs=1e-12)
    assert shape_from_asymptote(asymptote(0.8, D), D, peak=False) == pytest.approx(0.8, abs=1e-12)
    # the curve really tends to the asymptote (E < 1)
    assert magic_formula(1e7, B, C, D, E) == pytest.approx(ya, rel=1e-5)


def test_shape_factor_from_finite_limit_slip() -> None:
    xm = peak_position(B, C, E)
    x_lim = math.radians(15.0) * 1.7
    y_lim = magic_formula(x_lim, B, C, D, E)
    Cr, Br, Er, ok = shape_from_limit(B * C * D, D, xm, x_lim, y_lim)
    assert ok
    assert Cr == pytest.approx(C, abs=1e-8)
    assert Br == pytest.approx(B, abs=1e-7)
    assert Er == pytest.approx(E, abs=1e-7)


def test_shape_from_limit_vectorised_and_infeasible() -> None:
    K = np.array([58000.0, 58000.0, 58000.0])
    Dv = np.array([4000.0, 4000.0, 4000.0])
    xm = np.array([0.15943338390571282, 0.15943338390571282, 0.6])
    x_lim = np.array([0.45, 0.45, 0.9])
    # a value above the peak and a fall-off a late peak cannot produce (needs E > 1)
    y = np.array([magic_formula(0.45, B, C, D, E), 4100.0, 1000.0])
    Cr, _Br, Er, ok = shape_from_limit(K, Dv, xm, x_lim, y)
    assert ok.tolist() == [True, False, False]
    assert Cr[0] == pytest.approx(C, abs=1e-8)
    assert np.isnan(Cr[1:]).all() and np.isnan(Er[1:]).all()


@settings(max_examples=200, deadline=None)
@given(
    target=st.floats(0.0, 30.0),
    e=st.floats(-60.0, 1.0),
)
def test_solve_phi_inverts_phi(target: float, e: float) -> None:
    u = solve_phi(target, e)
    if e == 1.0 and target >= math.pi / 2:
        assert np.isnan(u)
        return
    # phi(u) = u - E (u - atan u) cancels for E -> 1 (root u ~ target/(1-E) grows without
    # bound): evaluating it in floating point is only accurate to a few ulp of u.
    tol = max(1e-12 * target, 8 * np.finfo(float).eps * max(abs(float(u)), 1.0))
    assert abs(float(phi(u, e)) - target) <= tol
    assert float(solve_phi(-target, e)) == pytest.approx(-float(u), abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(
    b=st.floats(0.5, 50.0),
    c=st.floats(1.02, 1.98),
    xm=st.floats(0.01, 0.5),
)
def test_peak_position_and_curvature_are_inverse(b: float, c: float, xm: float) -> None:
    e = float(curvature_from_peak(b, c, xm))
    if e > 1.0:  # infeasible combination: late peak with large C
        assert math.atan(b * xm) > math.tan(math.pi / (2 * c)) - 1e-12
        return
    assert float(peak_position(b, c, e)) == pytest.approx(xm, rel=1e-9)
    # the curve has zero slope there and value D
    h = 1e-7 * xm
    y = magic_formula(np.array([xm - h, xm, xm + h]), b, c, 1.0, e)
    assert y[1] == pytest.approx(1.0, abs=1e-12)
    assert y[1] >= y[0] - 1e-15 and y[1] >= y[2] - 1e-15


def test_peak_position_undefined_without_peak() -> None:
    assert np.isnan(peak_position(10.0, 0.9, 0.0))  # C < 1: monotone curve
    assert np.isnan(peak_position(10.0, 1.4, 1.2))  # E > 1
    assert np.isnan(peak_position(10.0, 1.3, 1.0))  # E = 1 and tan(pi/2C) > pi/2


@settings(max_examples=100, deadline=None)
@given(frac=st.floats(-0.999, 0.999), ep=st.floats(-20.0, 0.9), en=st.floats(-20.0, 0.9))
def test_inverse_rising_branch(frac: float, ep: float, en: float) -> None:
    x = inverse_rising_branch(frac * D, B, C, D, ep, en)
    e = ep if frac >= 0 else en
    assert float(magic_formula(x, B, C, D, e)) == pytest.approx(frac * D, rel=1e-10, abs=1e-9)
    assert abs(float(x)) <= float(peak_position(B, C, e)) + 1e-12


def test_bracketed_root_vectorised() -> None:
    k = np.array([1.0, 2.0, 3.0, 0.5])

    def f(x: np.ndarray) -> np.ndarray:
        return np.cos(x) - k * x

    lo = np.zeros(4)
    hi = np.array([1.0, 1.0, 1.0, 0.1])  # last bracket holds no root
    x, ok = bracketed_root(f, lo, hi)
    assert ok.tolist() == [True, True, True, False]
    assert np.allclose(np.cos(x[:3]) - k[:3] * x[:3], 0.0, atol=1e-14)
    assert x[0] == pytest.approx(0.7390851332151607, abs=1e-15)
    assert np.isnan(x[3])
