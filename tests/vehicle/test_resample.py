"""Signals at scheduled step ends onto the uniform output grid (sim/vehicle/resample.py)."""

from __future__ import annotations

import numpy as np

from sim.vehicle.resample import onto_grid, onto_grid_all

#: A schedule like the maneuvers' (ADR 0022): coarse, fine, growing, coarse (units of dt).
UNITS = np.array([6, 6, 6, 1, 1, 1, 1, 2, 2, 3, 6, 6, 1, 4])
NODES = np.concatenate([[0], np.cumsum(UNITS)])


def _cubic(u: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Rows of cubic polynomials with coefficients ``c`` (B, 4) at points ``u``."""
    return sum(c[:, [p]] * u[None, :] ** p for p in range(4))


def test_values_at_step_ends_are_kept_and_cubics_are_reproduced_exactly():
    """The Lagrange cubic through four nodes is exact for any cubic (error term y'''' = 0)."""
    c = np.random.default_rng(0).normal(size=(5, 4)) * [1.0, 0.3, 0.02, 0.001]
    u = np.arange(NODES[-1] + 1, dtype=float)
    out = onto_grid(NODES, _cubic(NODES.astype(float), c))
    assert out.shape == (5, NODES[-1] + 1)
    np.testing.assert_allclose(out, _cubic(u, c), rtol=0, atol=1e-12 * np.abs(_cubic(u, c)).max())
    y = np.random.default_rng(1).normal(size=(5, NODES.size))
    np.testing.assert_array_equal(onto_grid(NODES, y)[:, NODES], y)


def test_a_smooth_signal_is_interpolated_to_at_least_fourth_order():
    """sin(ω t) through the schedule's steps: halving ω (the same as halving every step)
    cuts the largest error at least ~16x (fourth order)."""
    errs = []
    u = np.arange(NODES[-1] + 1, dtype=float)
    for w in (0.04, 0.02):  # rad per dt
        out = onto_grid(NODES, np.sin(w * NODES)[None, :].astype(float))
        errs.append(np.abs(out[0] - np.sin(w * u)).max())
    assert errs[0] / errs[1] > 14
    assert errs[0] < 1e-4  # (ω h)^4 / 4! scale for the 6-dt steps


def test_uniform_steps_give_the_samples_back_and_many_signals_match_one_at_a_time():
    y = np.random.default_rng(2).normal(size=(3, 40, 4))
    uniform = np.arange(40)
    np.testing.assert_array_equal(onto_grid_all(uniform, y), np.moveaxis(y, 2, 0))
    many = onto_grid_all(NODES, np.random.default_rng(3).normal(size=(3, NODES.size, 4)))
    ys = np.random.default_rng(3).normal(size=(3, NODES.size, 4))
    for s in range(4):
        np.testing.assert_array_equal(many[s], onto_grid(NODES, ys[:, :, s]))


def test_a_missing_sample_removes_only_the_output_of_the_steps_next_to_it():
    """An individual that ended early has NaN at its last nodes: the output stays finite (and
    unchanged) except inside steps whose cubic uses a NaN node; values at nodes are kept."""
    y = np.random.default_rng(4).normal(size=(2, NODES.size))
    clean = onto_grid(NODES, y)
    y[1, 9] = np.nan
    out = onto_grid(NODES, y)
    np.testing.assert_array_equal(out[0], clean[0])
    bad = ~np.isfinite(out[1])
    assert bad.any()
    assert NODES[9] in np.flatnonzero(bad)
    # NaN only between the nodes two steps either side (the four-node stencils containing 9)
    assert np.flatnonzero(bad).min() > NODES[9 - 3] and np.flatnonzero(bad).max() < NODES[9 + 3]
    keep = np.arange(NODES.size) != 9
    np.testing.assert_array_equal(out[1, NODES[keep]], y[1, keep])
    np.testing.assert_array_equal(out[1, ~bad], clean[1, ~bad])
