"""Correlation matrices (analytic and scipy references, NaN handling), the greedy minimal
independent set, group means and the simulator design of experiments."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import pearsonr, spearmanr

from analysis.correlation import (
    correlation_matrices,
    doe_omc,
    group_correlations,
    groups_by_maneuver,
    heatmap_png,
    minimal_independent_set,
)
from sim.tire.cv_catalogue import default_bounds
from sim.tire.tir_io import read_tir
from tests.paths import MF61_TIR


def _cols(seed: int, n: int = 200) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=n)
    return np.column_stack([x, x.copy(), rng.normal(size=n)])  # a, copy of a, independent


def test_identical_columns_correlate_exactly_one_and_one_is_dropped():
    X = _cols(0)
    names = ["a", "a_copy", "indep"]
    c = correlation_matrices(X, names)
    assert c["pearson"][0, 1] == 1.0 and c["spearman"][0, 1] == 1.0
    assert c["pearson"][1, 0] == 1.0 and c["spearman"][1, 0] == 1.0
    assert np.all(np.diag(c["pearson"]) == 1.0) and np.all(np.diag(c["spearman"]) == 1.0)
    for kind in ("pearson", "spearman"):
        s = minimal_independent_set(c[kind], names, threshold=0.9)
        assert s.kept == ("a", "indep")  # the earlier of the pair and the independent one
        assert [(d.name, d.kept, d.r) for d in s.dropped] == [("a_copy", "a", 1.0)]


def test_priority_decides_which_of_a_pair_survives():
    X = _cols(1)
    c = correlation_matrices(X, ["a", "a_copy", "indep"])["pearson"]
    s = minimal_independent_set(c, ["a", "a_copy", "indep"], 0.9, priority=["a_copy"])
    assert s.kept == ("a_copy", "indep")
    assert [(d.name, d.kept) for d in s.dropped] == [("a", "a_copy")]


def test_dropped_partner_is_the_kept_variable_of_largest_abs_r():
    m = np.array([[1.0, 0.0, 0.92], [0.0, 1.0, -0.97], [0.92, -0.97, 1.0]])
    s = minimal_independent_set(m, ["p", "q", "r"], 0.9)
    assert s.kept == ("p", "q")
    assert (s.dropped[0].name, s.dropped[0].kept, s.dropped[0].r) == ("r", "q", -0.97)
    # |r| exactly at the threshold is not redundant ("> threshold")
    assert minimal_independent_set(m, ["p", "q", "r"], 0.97).kept == ("p", "q", "r")


def test_linear_relation_matches_analytic_coefficients():
    """y = 2 x + e, x ~ N(0, 1), e ~ N(0, 1): Pearson rho = 2 / sqrt(5); for a bivariate
    normal, Spearman rho_s = (6 / pi) asin(rho / 2) (Pearson 1907)."""
    rng = np.random.default_rng(42)
    n = 20000
    x = rng.normal(size=n)
    y = 2.0 * x + rng.normal(size=n)
    rho = 2.0 / math.sqrt(5.0)
    rho_s = 6.0 / math.pi * math.asin(rho / 2.0)
    c = correlation_matrices(np.column_stack([x, y]), ["x", "y"])
    # standard error of r ~ (1 - rho^2) / sqrt(n) = 0.0014; allow ~7 SE
    assert c["pearson"][0, 1] == pytest.approx(rho, abs=0.01)
    assert c["spearman"][0, 1] == pytest.approx(rho_s, abs=0.01)
    assert abs(c["pearson"][0, 1] - c["spearman"][0, 1]) > 0.005  # the two really differ


def test_agrees_with_scipy_without_missing_values():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(60, 4))
    X[:, 1] += X[:, 0] ** 3
    X[:, 3] = np.round(X[:, 3])  # ties -> average ranks
    c = correlation_matrices(X, list("abcd"))
    np.testing.assert_allclose(c["pearson"], np.corrcoef(X, rowvar=False), atol=1e-12)
    np.testing.assert_allclose(c["spearman"], spearmanr(X).statistic, atol=1e-12)
    assert np.all(c["n_pairs"] == 60)


def test_pairwise_complete_rows_with_missing_values():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(80, 3))
    X[:, 1] += X[:, 0]
    X[rng.choice(80, 15, replace=False), 1] = np.nan
    X[5, 2] = np.inf
    c = correlation_matrices(X, ["a", "b", "c"])
    m01 = np.isfinite(X[:, 0]) & np.isfinite(X[:, 1])
    m02 = np.isfinite(X[:, 2])
    assert c["n_pairs"][0, 1] == 65 and c["n_pairs"][0, 2] == 79 and c["n_pairs"][0, 0] == 80
    assert c["pearson"][0, 1] == pytest.approx(pearsonr(X[m01, 0], X[m01, 1]).statistic, abs=1e-12)
    assert c["spearman"][0, 1] == pytest.approx(
        spearmanr(X[m01, 0], X[m01, 1]).statistic, abs=1e-12
    )
    assert c["pearson"][0, 2] == pytest.approx(pearsonr(X[m02, 0], X[m02, 2]).statistic, abs=1e-12)
    assert np.all(np.isfinite(c["pearson"])) and np.allclose(c["pearson"], c["pearson"].T)


def test_constant_or_sparse_columns_are_undefined_and_kept():
    rng = np.random.default_rng(5)
    X = np.column_stack([rng.normal(size=30), np.full(30, 2.5), np.full(30, np.nan)])
    X[:2, 2] = [1.0, 2.0]  # two values: fewer than MIN_PAIRS
    c = correlation_matrices(X, ["a", "const", "sparse"])
    assert np.isnan(c["pearson"][0, 1]) and np.isnan(c["spearman"][1, 1])
    assert np.isnan(c["pearson"][0, 2]) and c["pearson"][0, 0] == 1.0
    assert minimal_independent_set(c["pearson"], ["a", "const", "sparse"]).kept == (
        "a", "const", "sparse",
    )  # fmt: skip


def test_group_correlations_hand_matrix():
    m = np.array(
        [
            [1.0, 0.8, 0.1, -0.3],
            [0.8, 1.0, 0.5, np.nan],
            [0.1, 0.5, 1.0, -0.6],
            [-0.3, np.nan, -0.6, 1.0],
        ]
    )
    g = group_correlations(m, ["a", "b", "c", "d"], {"G1": ["a", "b"], "G2": ["c", "d"]})
    assert g["groups"] == ["G1", "G2"]
    out = g["mean_abs_r"]
    assert out[0, 0] == pytest.approx(0.8) and out[1, 1] == pytest.approx(0.6)
    assert out[0, 1] == pytest.approx((0.1 + 0.3 + 0.5) / 3) and out[1, 0] == out[0, 1]
    single = group_correlations(m, list("abcd"), {"one": ["a"], "rest": ["b", "c", "d"]})
    assert np.isnan(single["mean_abs_r"][0, 0])
    with pytest.raises(ValueError, match="'zz' is not among"):
        group_correlations(m, list("abcd"), {"G": ["zz"]})


def test_bad_inputs():
    with pytest.raises(ValueError, match="names"):
        correlation_matrices(np.zeros((5, 2)), ["a"])
    with pytest.raises(ValueError, match="threshold"):
        minimal_independent_set(np.eye(2), ["a", "b"], 1.5)
    with pytest.raises(ValueError, match="priority"):
        minimal_independent_set(np.eye(2), ["a", "b"], 0.9, priority=["c"])


def test_heatmap_png():
    c = correlation_matrices(_cols(6), ["a", "b", "c"])
    png = heatmap_png(c["spearman"], ["a", "b", "c"], "test")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 3000


RAMP = [("ramp_steer", {"rate_deg_s": 8.0, "delta_h_max_deg": 120.0})]


def test_doe_omc_on_the_simulator():
    base = read_tir(MF61_TIR).to_batch()
    cvs = ["ky_nom", "mu_y_nom"]
    doe = doe_omc(base, cvs, RAMP, n=32, seed=3, omc=["beta_delta_4", "dbeta_day", "ay_max"])
    lb, ub = default_bounds(cvs)
    assert doe.designs.shape == (32, 2) and doe.omc.shape == (32, 3)
    assert np.all((doe.designs >= lb) & (doe.designs <= ub))
    # Sobol' stratification: each half of each CV range holds exactly 16 of 32 points
    half = (doe.designs - lb) / (ub - lb) < 0.5
    assert list(half.sum(axis=0)) == [16, 16]
    again = doe_omc(base, cvs, RAMP, n=32, seed=3, omc=["beta_delta_4", "dbeta_day", "ay_max"])
    np.testing.assert_array_equal(doe.designs, again.designs)
    assert np.isfinite(doe.omc).all()
    c = correlation_matrices(doe.omc, list(doe.names))
    # two side-slip measures of the same ramp move together; peak a_y is its own criterion
    assert c["spearman"][0, 1] > 0.95
    assert abs(c["spearman"][0, 2]) < 0.7
    assert groups_by_maneuver(doe.names) == {"ramp_steer": ["beta_delta_4", "dbeta_day", "ay_max"]}
    with pytest.raises(ValueError, match="n: must be an integer >= 2"):
        doe_omc(base, cvs, RAMP, n=1)
