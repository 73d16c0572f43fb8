"""Vectorised signal primitives: crossings, peaks, smoothing, masked fits."""

from __future__ import annotations

import numpy as np
import pytest

from sim.omc import signal_ops as so

pytestmark = pytest.mark.filterwarnings("error")


def test_first_crossing_interpolates_and_respects_the_window():
    x = np.array([[0.0, 1.0, 2.0, 3.0, 4.0], [5.0, 0.0, 1.0, 2.0, np.nan], [0, 0, 0, 0, 0.0]])
    f, found = so.first_crossing(x, 2.5, np.array([0, 1, 0]), np.array([5, 5, 5]))
    assert found.tolist() == [True, False, False]
    assert f[0] == pytest.approx(2.5)
    f, found = so.first_crossing(
        x, np.array([0.5, 0.5, 0.5]), np.array([0, 1, 0]), np.array([5] * 3)
    )
    assert found.tolist() == [True, True, False]
    assert f[:2] == pytest.approx([0.5, 1.5])
    # already above at the window start: the start sample itself
    f, found = so.first_crossing(x, 1.5, np.array([2, 0, 0]), np.array([5, 5, 5]))
    assert f[0] == 2.0 and found[0]


def test_parabolic_vertex_of_a_sampled_parabola_is_exact():
    k = np.arange(20.0)
    x = np.array([3.0 - 0.2 * (k - 7.3) ** 2, 1.0 - (k - 0.0) ** 2])
    idx = np.argmax(x, axis=1)
    p, v = so.parabolic_vertex(x, idx)
    assert idx[0] + p[0] == pytest.approx(7.3) and v[0] == pytest.approx(3.0)
    assert p[1] == 0.0 and v[1] == 1.0  # at the record edge: the sample itself


def test_moving_average_never_mixes_with_nan():
    x = np.array([np.arange(10.0)])
    x[0, 7] = np.nan
    m = so.moving_average(x, 1)
    assert np.isnan(m[0, [0, 6, 7, 8, 9]]).all()
    np.testing.assert_allclose(m[0, 1:6], np.arange(1.0, 6.0))


def test_masked_slope_mean_and_argmax():
    x = np.tile(np.arange(6.0), (2, 1))
    y = np.array([2.0 * x[0] + 1.0, -(x[1] ** 2)])
    mask = np.array([[True] * 6, [False, False, True, True, False, False]])
    slope, cnt = so.masked_slope(x, y, mask)
    assert slope == pytest.approx([2.0, -5.0]) and cnt.tolist() == [6, 2]
    mean, _ = so.masked_mean(y, mask)
    assert mean == pytest.approx([6.0, -6.5])
    _, found = so.masked_argmax(y, np.zeros_like(mask))
    assert not found.any()
    empty, cnt = so.masked_slope(x, y, np.zeros_like(mask))
    assert np.isnan(empty).all() and cnt.tolist() == [0, 0]


def test_interpolation_at_a_sample_ignores_a_nan_neighbour():
    x = np.array([[0.0, 2.0, 4.0, np.nan], [0.0, 1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(so.at_index(x, np.array([2.0, 3.0])), [4.0, 3.0])
    assert so.at_index(x, np.array([0.25, 2.5]))[0] == pytest.approx(0.5)
    assert so.at_time(x, np.array([0.15, 0.25]), 0.0, 0.1)[1] == pytest.approx(2.5)


def test_valid_until_and_last_true():
    x = np.array([[1.0, 2.0, np.nan, np.nan], [1.0, 1.0, 1.0, 1.0]])
    assert so.valid_until(x).tolist() == [2, 4]
    idx, found = so.last_true(np.isfinite(x))
    assert idx.tolist() == [1, 3] and found.all()


def test_uniform_step_rejects_bad_time():
    assert so.uniform_step(np.arange(5) * 0.1) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="uniformly"):
        so.uniform_step(np.array([0.0, 0.1, 0.3, 0.4]))
    with pytest.raises(ValueError, match=">= 3"):
        so.uniform_step(np.array([0.0, 0.1]))
