"""Ratings → targets (:mod:`analysis.ratings`, ``tireopt ratings``): correlations and fits
against independent computations (numpy's corrcoef and least squares, ranks), the proposal
against its closed form and its defining properties, bad input named, the CLI end to end."""

from __future__ import annotations

import csv
import json
import subprocess

import numpy as np
import pytest
from scipy.stats import rankdata

from analysis.ratings import (
    RIDGE_GRID,
    RatingData,
    RatingsError,
    analyse_ratings,
    fit_linear,
    load_ratings_csv,
    propose_targets,
    rating_correlations,
    ridge_loo,
)
from services.spec import Target
from sim.evaluation import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR, MF62_TIR

OMC = ["ay_max", "beta_delta_4", "step_yaw_response_time", "understeer_gradient"]
MEAN = np.array([9.0, -0.25, 0.2, 0.002])
SD = np.array([0.4, 0.05, 0.03, 0.0005])
#: The synthetic truth: rating = 6 + 1.2 z(ay_max) - 0.8 z(step_yaw_response_time) + noise.
TRUE = np.array([1.2, 0.0, -0.8, 0.0])


def synthetic(n: int = 40, noise: float = 0.05, seed: int = 3) -> RatingData:
    rng = np.random.default_rng(seed)
    Z = rng.standard_normal((n, len(OMC)))
    X = MEAN + Z * SD
    y = 6.0 + Z @ TRUE + noise * rng.standard_normal(n)
    return RatingData(list(OMC), X, y, [f"tire {i}" for i in range(n)], "synthetic")


def test_correlations_match_numpy_and_ranks():
    d = synthetic()
    for j, c in enumerate(rating_correlations(d)):
        assert c["pearson"] == pytest.approx(np.corrcoef(d.X[:, j], d.y)[0, 1], abs=1e-12)
        rho = np.corrcoef(rankdata(d.X[:, j]), rankdata(d.y))[0, 1]
        assert c["spearman"] == pytest.approx(rho, abs=1e-12)
        assert 0 <= c["pearson_p"] <= 1
    # the two OMC the rating was built on correlate most (|r| 0.83 and 0.55 expected)
    by_r = sorted(rating_correlations(d), key=lambda c: -abs(c["pearson"]))
    assert {c["omc"] for c in by_r[:2]} == {"ay_max", "step_yaw_response_time"}
    assert (
        by_r[0]["pearson"]
        > 0
        > next(c for c in by_r if c["omc"] == "step_yaw_response_time")["pearson"]
    )


def test_linear_fit_is_least_squares_on_standardised_omc():
    d = synthetic()
    m = fit_linear(d.X, d.y, lam=0.0)
    Z = (d.X - d.X.mean(axis=0)) / d.X.std(axis=0, ddof=1)
    A = np.column_stack([np.ones(len(d.y)), Z])
    ref, *_ = np.linalg.lstsq(A, d.y, rcond=None)
    assert m.intercept == pytest.approx(ref[0], rel=1e-12)
    np.testing.assert_allclose(m.coef, ref[1:], rtol=1e-9, atol=1e-12)
    # the truth per sample sigma (the rating was built on the population sigma)
    np.testing.assert_allclose(m.coef, TRUE * d.X.std(axis=0, ddof=1) / SD, atol=0.05)


def test_ridge_term_has_the_least_brute_force_leave_one_out_error():
    d = synthetic(n=14, noise=0.4, seed=5)
    Z = (d.X - d.X.mean(axis=0)) / d.X.std(axis=0, ddof=1)
    n, k = Z.shape

    def loo(lam):  # refit without each tire in turn (numpy least squares, augmented rows)
        err = []
        for i in range(n):
            keep = np.arange(n) != i
            Zi, yi = Z[keep], d.y[keep]
            mu, zm = yi.mean(), Zi.mean(axis=0)
            A = np.vstack([Zi - zm, np.sqrt(lam) * np.eye(k)])
            b = np.linalg.lstsq(A, np.concatenate([yi - mu, np.zeros(k)]), rcond=None)[0]
            err.append(d.y[i] - (mu + (Z[i] - zm) @ b))
        return float(np.mean(np.square(err)))

    grid = [g * n for g in RIDGE_GRID]
    for lam in (grid[0], grid[len(grid) // 2], grid[-1]):
        assert ridge_loo(Z, d.y, lam) == pytest.approx(loo(lam), rel=1e-9)
    assert fit_linear(d.X, d.y).ridge == min(grid, key=loo)


def test_redundant_omc_are_set_aside_keeping_the_one_tied_to_the_rating():
    d = synthetic()
    twin = 2.0 * d.X[:, 0] + 1e-3 * np.random.default_rng(1).standard_normal(len(d.y))
    noisy = d.X[:, 0] + 0.4 * np.random.default_rng(2).standard_normal(len(d.y))
    X = np.column_stack([d.X, twin, noisy])
    names = [*OMC, "tb_value", "characteristic_speed"]  # stand-ins for two more OMC
    a = analyse_ratings(RatingData(names, X, d.y, d.labels), desired=6.2)
    dropped = {x["name"]: x["kept"] for x in a["independent"]["dropped"]}
    r = {c["omc"]: abs(c["pearson"]) for c in a["correlations"]}
    assert set(dropped) == {"tb_value"} or dropped == {"ay_max": "tb_value"}
    loser = next(iter(dropped))
    assert r[loser] <= r[dropped[loser]]
    assert loser not in a["models"]["linear"]["omc"]
    assert loser not in [t["omc"] for t in a["proposal"]["targets"]]
    assert "characteristic_speed" in a["models"]["linear"]["omc"]  # |r| with ay_max < 0.9


def test_proposal_is_the_closed_form_projection_and_rated_as_asked():
    d = synthetic()
    m = fit_linear(d.X, d.y)
    desired = float(m.predict(d.X.mean(axis=0)[None, :])[0]) + 0.4
    p = propose_targets(m.predict, d, desired)
    assert p.predicted == pytest.approx(desired, abs=1e-6 * np.ptp(d.y))
    sd = d.X.std(axis=0, ddof=1)
    z = d.X.mean(axis=0) / sd + (desired - m.intercept) * m.coef / (m.coef @ m.coef)
    np.testing.assert_allclose(p.values / sd, z, rtol=0, atol=1e-5)
    assert not p.active_bounds
    assert np.all(p.values >= d.X.min(axis=0)) and np.all(p.values <= d.X.max(axis=0))
    # any other point rated the same is farther from the reference (in sigmas)
    rng = np.random.default_rng(0)
    for _ in range(20):
        v = rng.standard_normal(len(OMC))
        v -= (v @ m.coef) / (m.coef @ m.coef) * m.coef  # keeps the rating
        other = p.values / sd + 0.05 * v
        ref = d.X.mean(axis=0) / sd
        assert np.sum((other - ref) ** 2) > np.sum((p.values / sd - ref) ** 2)


def test_proposal_from_a_reference_tire_and_at_a_bound():
    d = synthetic()
    m = fit_linear(d.X, d.y)
    best = int(np.argmax(d.y))
    p = propose_targets(m.predict, d, float(d.y.max()), reference=d.labels[best])
    assert p.reference == d.labels[best]
    assert p.predicted == pytest.approx(float(d.y.max()), abs=1e-6 * np.ptp(d.y))
    # a rating only reachable at the edge of the data: the model's highest rating in the box
    # (every OMC at the bound its coefficient's sign points to), less a little
    corner = np.where(m.coef > 0, d.X.max(axis=0), d.X.min(axis=0))
    edge = propose_targets(m.predict, d, float(m.predict(corner[None, :])[0]) - 1e-3)
    assert "ay_max" in edge.active_bounds or "step_yaw_response_time" in edge.active_bounds


def test_unreachable_rating_and_unknown_reference_are_named():
    d = synthetic()
    m = fit_linear(d.X, d.y)
    with pytest.raises(RatingsError, match=r"--desired: a rating of 99 is not reachable .* to"):
        propose_targets(m.predict, d, 99.0)
    with pytest.raises(RatingsError, match="--reference: no tire labelled 'nope'"):
        propose_targets(m.predict, d, 6.0, reference="nope")


def test_analysis_ranks_the_carrying_omc_in_both_models():
    d = synthetic(n=48)
    a = analyse_ratings(d, desired=6.5, kind="mlp", seed=1)
    lin = a["models"]["linear"]
    top = sorted(lin["shares"], key=lin["shares"].get, reverse=True)[:2]
    assert set(top) == {"ay_max", "step_yaw_response_time"}
    assert lin["out_of_sample"]["r2"] > 0.99 and lin["out_of_sample"]["scheme"] == "5-fold"
    st = a["models"]["mlp"]["sobol"]["ST"]
    assert min(st["ay_max"], st["step_yaw_response_time"]) > max(
        st["beta_delta_4"], st["understeer_gradient"]
    )
    assert a["models"]["mlp"]["out_of_sample"]["r2"] > 0.8
    prop = a["proposal"]
    assert prop["model"] == "mlp" and prop["predicted"] == pytest.approx(6.5, abs=1e-3)
    # the linear model agrees on the ANN's proposal to within the data's noise
    assert prop["predicted_by_other_model"] == pytest.approx(6.5, abs=0.3)


# ---------------------------------------------------------------------------- CSV input
def _write(path, header, rows):
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_csv_errors_name_line_column_or_option(tmp_path):
    d = synthetic(n=6)
    rows = [[*x, y] for x, y in zip(d.X.tolist(), d.y.tolist(), strict=True)]
    good = _write(tmp_path / "r.csv", [*OMC, "score"], rows)
    assert load_ratings_csv(good, "score").names == OMC
    with pytest.raises(RatingsError, match="no column 'rating'"):
        load_ratings_csv(good)
    bad = [r[:] for r in rows]
    bad[2][1] = "fast"
    with pytest.raises(RatingsError, match=r"line 4, column 'beta_delta_4': 'fast' is not a num"):
        load_ratings_csv(_write(tmp_path / "b.csv", [*OMC, "score"], bad), "score")
    with pytest.raises(RatingsError, match="column 'grip' is not an OMC name"):
        load_ratings_csv(_write(tmp_path / "c.csv", ["grip", "score"], [[1, 2]] * 5), "score")
    with pytest.raises(RatingsError, match="at least 4"):
        load_ratings_csv(_write(tmp_path / "d.csv", [*OMC, "score"], rows[:3]), "score")
    with pytest.raises(RatingsError, match="--omc: 'tb_value' is not a column"):
        load_ratings_csv(good, "score", omc=["tb_value"])


def test_tire_column_is_simulated_like_evaluate(tmp_path):
    tires = [MF61_TIR, MF62_TIR, MF52_TIR, MF61_TIR]
    rows = [[str(t), r, f"t{i}"] for i, (t, r) in enumerate(zip(tires, [7, 6.5, 5, 7.2],
                                                                 strict=True))]  # fmt: skip
    path = _write(tmp_path / "tires.csv", ["tire", "rating", "label"], rows)
    d = load_ratings_csv(path, omc=["ay_max", "step_yaw_gain"])
    assert d.labels == ["t0", "t1", "t2", "t3"]
    for i, t in enumerate(tires):
        one = evaluate(MFParameterBatch.from_dict(dict(read_tir(t).params)),
                       omc=["ay_max", "step_yaw_gain"])  # fmt: skip
        np.testing.assert_allclose(d.X[i], one.omc[0], rtol=1e-9)
    missing = _write(tmp_path / "m.csv", ["tire", "rating"], [["nope.tir", 1]] * 4)
    with pytest.raises(RatingsError, match=r"m.csv line 2, column 'tire'"):
        load_ratings_csv(missing)


def test_cli_writes_analysis_and_a_usable_targets_block(tmp_path):
    from tests.cli.test_analysis_cli import PREFIX, run_in_process
    from tests.paths import REPO_ROOT

    d = synthetic(n=16)
    rows = [[*x, y] for x, y in zip(d.X.tolist(), d.y.tolist(), strict=True)]
    data = _write(tmp_path / "r.csv", [*OMC, "rating"], rows)
    out = tmp_path / "out"
    res = subprocess.run([*PREFIX, "ratings", "--data", str(data), "--desired", "6.3",
                          "--out", str(out)], capture_output=True, text=True, cwd=REPO_ROOT,
                         timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr
    result = json.loads((out / "ratings.json").read_text())
    assert result["proposal"]["predicted"] == pytest.approx(6.3, abs=1e-4)
    targets = json.loads((out / "targets.json").read_text())["targets"]
    assert [Target.model_validate(t).omc for t in targets] == OMC
    assert (out / "ratings.png").read_bytes()[:4] == b"\x89PNG"
    assert "proposal for rating 6.3" in res.stdout
    bad = run_in_process("ratings", "--data", data, "--desired", "40", "--out", out)
    assert bad.returncode == 2
    assert bad.stderr.strip().startswith("tireopt: error: --desired: a rating of 40")
    bad = run_in_process("ratings", "--data", data, "--kind", "svm", "--out", out)
    assert bad.returncode == 2 and "--kind" in bad.stderr
