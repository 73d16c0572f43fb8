"""Meta-model quality figures (hand-computed and library references), k-fold pooling, the
quality gate on analytic and simulator data, persistence, and the ``metamodel`` CLI."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import linregress, pearsonr
from sklearn.dummy import DummyRegressor
from sklearn.linear_model import LinearRegression
from sklearn.metrics import r2_score
from sklearn.model_selection import KFold

from analysis.correlation import doe_omc, sobol_design
from analysis.metamodel import (
    BoundsScaler,
    Quality,
    QualityGate,
    cross_validate_quality,
    fit_metamodel,
    load,
    make_model,
    out_of_sample_quality,
    regression_quality,
    train,
)
from sim.tire.tir_io import read_tir
from tests.paths import MF61_TIR, REPO_ROOT

FAST_RAMP = ("ramp_steer", {"rate_deg_s": 8, "delta_h_max_deg": 120})
SIM_CVS = ["ky_nom", "mu_y_nom"]
SIM_OMC = ["understeer_gradient", "ay_max", "delta_h_4"]
LB, UB = np.zeros(3), np.ones(3)


def smooth(X: np.ndarray) -> np.ndarray:
    """Two smooth outputs of three inputs on [0, 1]^3."""
    return np.column_stack([
        np.sin(2 * X[:, 0]) + X[:, 1] ** 2 + 0.5 * np.cos(3 * X[:, 2]) + X[:, 0] * X[:, 2],
        np.exp(X[:, 1] - X[:, 2]) + 3.0,
    ])  # fmt: skip


# ------------------------------------------------------------------------ figures on arrays
def test_perfect_predictions():
    a = np.array([3.0, -1.0, 2.5, 7.0, 0.0])
    q = regression_quality(a, a.copy())
    assert (q.r, q.slope, q.intercept, q.intercept_frac, q.r2, q.nrmse, q.rmse) == (
        1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0)  # fmt: skip
    assert q.n == 5 and q.n_missing == 0 and q.actual_range == 8.0


def test_doubled_predictions_have_slope_two():
    a = np.linspace(1.0, 5.0, 9)  # range 4, mean 3
    q = regression_quality(a, 2.0 * a)
    assert q.slope == pytest.approx(2.0, abs=1e-14)
    assert q.intercept == pytest.approx(0.0, abs=1e-13)
    assert q.r == pytest.approx(1.0, abs=1e-14)  # R is blind to the scale error ...
    ss_tot = np.sum((a - 3.0) ** 2)  # ... R² and NRMSE are not
    assert q.r2 == pytest.approx(1.0 - np.sum(a**2) / ss_tot, rel=1e-12)
    assert q.r2 < 0  # worse than predicting the mean
    assert q.nrmse == pytest.approx(math.sqrt(np.mean(a**2)) / 4.0, rel=1e-12)
    # b* = (b + (m - 1) a_min) / range = (0 + 1 * 1) / 4
    assert q.intercept_frac == pytest.approx(0.25, rel=1e-12)
    assert not QualityGate().verdict(q).accepted


def test_hand_computed_four_points():
    """a = 1..4, p = 1.5, 1.5, 3.5, 3.5: Σda² = 5, Σdp² = 4, Σda·dp = 4 -> R = 4/√20,
    m = 0.8, b = 2.5 - 0.8·2.5 = 0.5, b* = (0.5 - 0.2·1)/3 = 0.1; residuals ±0.5 ->
    SS_res = 1, R² = 1 - 1/5, RMSE 0.5, NRMSE 0.5/3."""
    q = regression_quality(np.array([1.0, 2, 3, 4]), np.array([1.5, 1.5, 3.5, 3.5]))
    assert q.r == pytest.approx(4 / math.sqrt(20), rel=1e-12)
    assert q.slope == pytest.approx(0.8, rel=1e-12)
    assert q.intercept == pytest.approx(0.5, rel=1e-12)
    assert q.intercept_frac == pytest.approx(0.1, rel=1e-12)
    assert q.r2 == pytest.approx(0.8, rel=1e-12)
    assert q.rmse == pytest.approx(0.5, rel=1e-12)
    assert q.nrmse == pytest.approx(0.5 / 3, rel=1e-12)


def test_offset_predictions_show_in_intercept_not_in_r():
    a = np.linspace(10.0, 12.0, 11)  # range 2, far from 0
    q = regression_quality(a, a + 0.1)
    assert q.r == pytest.approx(1.0) and q.slope == pytest.approx(1.0)
    assert q.intercept == pytest.approx(0.1) and q.intercept_frac == pytest.approx(0.05)
    assert q.nrmse == pytest.approx(0.05)
    reasons = QualityGate().verdict(q).reasons
    assert any(r.startswith("|b*|") for r in reasons)
    assert any(r.startswith("NRMSE") for r in reasons)
    assert not any(r.startswith(("R ", "slope")) for r in reasons)


def test_figures_agree_with_scipy_and_sklearn_and_drop_nan_pairs():
    rng = np.random.default_rng(5)
    a = rng.normal(3.0, 2.0, 200)
    p = 0.9 * a + 0.4 + rng.normal(0, 0.5, 200)
    a_nan, p_nan = a.copy(), p.copy()
    a_nan[[3, 50]] = np.nan
    p_nan[7] = np.inf
    q = regression_quality(a_nan, p_nan)
    keep = np.ones(200, dtype=bool)
    keep[[3, 50, 7]] = False
    a, p = a[keep], p[keep]
    lr = linregress(a, p)  # p = slope·a + intercept
    assert q.n == 197 and q.n_missing == 3
    assert q.r == pytest.approx(pearsonr(a, p).statistic, rel=1e-12)
    assert q.slope == pytest.approx(lr.slope, rel=1e-12)
    assert q.intercept == pytest.approx(lr.intercept, rel=1e-10)
    assert q.r2 == pytest.approx(r2_score(a, p), rel=1e-12)
    assert q.nrmse == pytest.approx(np.sqrt(np.mean((p - a) ** 2)) / np.ptp(a), rel=1e-12)


def test_undefined_figures_are_nan_and_rejected():
    q = regression_quality(np.full(20, 2.0), np.linspace(0, 1, 20))  # constant actual
    assert math.isnan(q.r) and math.isnan(q.r2) and math.isnan(q.nrmse)
    v = QualityGate().verdict(q)
    assert not v.accepted and any(r.startswith("R ") for r in v.reasons)
    q2 = regression_quality(np.array([1.0, 2.0]), np.array([1.0, 2.0]))  # too few pairs
    assert q2.n == 2 and math.isnan(q2.r)
    assert not QualityGate().verdict(q2).accepted
    assert q.to_dict()["r"] is None  # JSON: NaN -> null


# ------------------------------------------------------------------------------ the gate
def _q(**kw: float) -> Quality:
    base = {"n": 64, "n_missing": 0, "r": 0.999, "slope": 1.0, "intercept": 0.0,
            "intercept_frac": 0.0, "r2": 0.998, "nrmse": 0.01, "rmse": 0.01,
            "actual_range": 1.0}  # fmt: skip
    return Quality(**{**base, **kw})


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        ({"r": 0.985}, "R 0.985 < 0.99"),
        ({"r2": 0.975}, "R² 0.975 < 0.98"),
        ({"nrmse": 0.031}, "NRMSE 0.031 > 0.03"),
        ({"slope": 0.94}, "slope 0.94 outside [0.95, 1.05]"),
        ({"slope": 1.06}, "slope 1.06 outside [0.95, 1.05]"),
        ({"intercept_frac": -0.04}, "|b*| 0.04 > 0.03"),
        ({"n": 15}, "n 15 < 16 finite rows"),
        ({"n": 60, "n_missing": 8}, "missing 8/68 > 10%"),
    ],
)
def test_gate_names_each_violated_threshold(change, reason):
    gate = QualityGate()
    assert gate.verdict(_q()).accepted and gate.verdict(_q()).reasons == ()
    v = gate.verdict(_q(**change))
    assert not v.accepted and v.reasons == (reason,)
    assert gate.accepts({"x": _q(**change), "y": _q()}) == {"x": False, "y": True}
    assert gate.reasons({"x": _q(**change)}) == {"x": [reason]}


def test_gate_limits_are_inclusive():
    q = _q(r=0.99, r2=0.98, nrmse=0.03, slope=0.95, intercept_frac=0.03, n=16)
    assert QualityGate().verdict(q).accepted


# ------------------------------------------------------------------------------ pipelines
def test_bounds_scaler_and_model_construction():
    s = BoundsScaler((1.0, -2.0), (3.0, 2.0)).fit(np.zeros((1, 2)))
    np.testing.assert_allclose(s.transform(np.array([[1.0, -2.0], [3.0, 2.0], [2.0, 0.0]])),
                               [[-1, -1], [1, 1], [0, 0]])  # fmt: skip
    pipe = make_model("gp", lb=[0, 0, 0], ub=[1, 1, 1])
    assert pipe[-1].regressor.kernel.k1.k2.length_scale.shape == (3,)  # anisotropic RBF
    assert make_model("mlp", max_iter=7)[-1].regressor.max_iter == 7
    assert make_model("mlp")[-1].regressor.solver == "lbfgs"
    with pytest.raises(ValueError, match="kind"):
        make_model("svm")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="n_inputs"):
        make_model("gp")


# --------------------------------------------------------------------------- cross-validation
def test_cross_validation_pools_out_of_fold_predictions_and_excludes_nan_rows():
    """DummyRegressor (training mean): the out-of-fold predictions are hand-computable."""
    X = sobol_design(LB, UB, 40, seed=3)
    Y = smooth(X)
    Y[[2, 11, 30], 1] = np.nan
    res = cross_validate_quality(DummyRegressor(), X, Y, ["y", "z"], k=4, seed=9)
    for j, name in enumerate(("y", "z")):
        ok = np.isfinite(Y[:, j])
        y = Y[ok, j]
        pred = np.empty_like(y)
        fold_r2 = []
        for train_idx, test_idx in KFold(4, shuffle=True, random_state=9).split(X[ok]):
            pred[test_idx] = y[train_idx].mean()
            fold_r2.append(r2_score(y[test_idx], pred[test_idx]))
        q = res[name]
        assert (q.n, q.n_missing, q.folds) == (int(ok.sum()), int((~ok).sum()), 4)
        assert q.r == pytest.approx(pearsonr(y, pred).statistic, rel=1e-9)
        assert q.r2 == pytest.approx(r2_score(y, pred), rel=1e-9)
        assert q.nrmse == pytest.approx(np.sqrt(np.mean((pred - y) ** 2)) / np.ptp(y), rel=1e-9)
        assert q.fold_r2_min == pytest.approx(min(fold_r2), rel=1e-9)
        assert q.fold_r2_mean == pytest.approx(np.mean(fold_r2), rel=1e-9)
        assert q.r2 < 0.1  # the mean knows nothing
    assert res["z"].n == 37 and res["z"].n_missing == 3


def test_exact_model_of_a_linear_function_is_perfect_out_of_fold():
    X = sobol_design(LB, UB, 32, seed=1)
    y = 2.0 * X[:, 0] - X[:, 1] + 0.5 * X[:, 2] + 3.0
    q = cross_validate_quality(LinearRegression(), X, y, ["lin"], k=5, seed=0)["lin"]
    assert q.r == pytest.approx(1.0, abs=1e-12) and q.r2 == pytest.approx(1.0, abs=1e-12)
    assert q.slope == pytest.approx(1.0, abs=1e-12) and q.nrmse < 1e-12


# ------------------------------------------------------------------ gate on trained models
def test_gate_rejects_undertrained_mlp_and_accepts_gp_on_a_smooth_function():
    X = sobol_design(LB, UB, 64, seed=1)
    Y = smooth(X)
    bad = fit_metamodel(X, Y, ["a", "b", "c"], ["y", "z"], kind="mlp", lb=LB, ub=UB, max_iter=2)
    assert bad.gated == ()
    for name in ("y", "z"):
        assert bad.quality[name].r2 < 0.95
        assert any(r.startswith("R²") for r in bad.verdicts[name].reasons)
    good = fit_metamodel(X, Y, ["a", "b", "c"], ["y", "z"], kind="gp", lb=LB, ub=UB)
    assert good.gated == ("y", "z")
    for name in ("y", "z"):
        assert good.quality[name].r2 > 0.999 and good.quality[name].nrmse < 0.005
    mlp = fit_metamodel(X, Y, ["a", "b", "c"], ["y", "z"], kind="mlp", lb=LB, ub=UB)
    assert mlp.gated == ("y", "z")  # the default network, trained, also passes
    fresh = sobol_design(LB, UB, 64, seed=2)  # out of sample
    oos = out_of_sample_quality(good, fresh, smooth(fresh))
    assert all(QualityGate().accepts(oos).values())
    assert not any(QualityGate().accepts(out_of_sample_quality(bad, fresh, smooth(fresh))).values())


def test_missing_outputs_per_omc_and_the_missing_share_limit():
    X = sobol_design(LB, UB, 64, seed=4)
    Y = smooth(X)
    Y[:10, 1] = np.nan  # 10/64 = 16 % missing
    m = fit_metamodel(X, Y, ["a", "b", "c"], ["y", "z"], kind="gp", lb=LB, ub=UB)
    assert (m.quality["y"].n, m.quality["z"].n, m.quality["z"].n_missing) == (64, 54, 10)
    assert m.quality["z"].r2 > 0.999  # the model itself is fine on its rows ...
    assert m.gated == ("y",)  # ... but a criterion missing that often is not delegated
    assert m.verdicts["z"].reasons == ("missing 10/64 > 10%",)
    assert np.isfinite(m.predict(X[:3])).all()


# ---------------------------------------------------------------------------- on the simulator
@pytest.fixture(scope="module")
def sim_model():
    base = read_tir(MF61_TIR).to_batch()
    return base, train(base, SIM_CVS, SIM_OMC, [FAST_RAMP], n=32, seed=0, kind="gp")


def test_gate_on_simulator_omc(sim_model):
    """2 CVs, short ramp steer: the GP passes the gate on k-fold and on a fresh DoE; the same
    DoE with a 2-iteration network, and an 8-point DoE, do not."""
    base, model = sim_model
    assert model.n_doe == 32 and model.meta["status_counts"]["ok"] == 32
    assert model.gated == tuple(SIM_OMC), {o: model.verdicts[o].reasons for o in SIM_OMC}
    fresh = doe_omc(base, SIM_CVS, [FAST_RAMP], n=32, seed=1, omc=SIM_OMC)
    oos = out_of_sample_quality(model, fresh.designs, fresh.omc)
    assert all(model.gate.accepts(oos).values()), model.gate.reasons(oos)
    under = fit_metamodel(model.X, model.Y, SIM_CVS, SIM_OMC, kind="mlp", lb=model.lb,
                          ub=model.ub, max_iter=2)  # fmt: skip
    assert under.gated == ()
    tiny = train(base, SIM_CVS, SIM_OMC, [FAST_RAMP], n=8, seed=0, kind="gp", k=4)
    assert tiny.gated == ()
    assert all("n 8 < 16 finite rows" in tiny.verdicts[o].reasons for o in SIM_OMC)


def test_save_and_load_roundtrip(sim_model, tmp_path):
    _, model = sim_model
    model_path, report_path = model.save(tmp_path / "m")
    again = load(tmp_path / "m")
    X = sobol_design(model.lb, model.ub, 5, seed=7)
    np.testing.assert_array_equal(again.predict(X), model.predict(X))
    report = json.loads(report_path.read_text())
    assert report["gated"] == SIM_OMC and report["n_doe"] == 32 and report["kind"] == "gp"
    q = report["quality"]["ay_max"]
    assert q["r"] == model.quality["ay_max"].r and q["accepted"] is True
    assert report["gate"]["slope"] == [0.95, 1.05]
    assert report["meta"]["maneuvers"][0][0] == "ramp_steer"
    assert report["meta"]["maneuvers"][0][1]["rate_deg_s"] == 8
    with pytest.raises(ValueError, match="not a tireopt meta-model"):
        load(report_path)
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "nothing.pkl")
    assert model_path.name == "model.pkl"


def test_refit_adds_rows_and_keeps_settings(sim_model):
    _, model = sim_model
    X = sobol_design(model.lb, model.ub, 8, seed=11)
    new = model.refit(X, model.predict(X), cross_validate=False)
    assert new.X.shape[0] == 40 and new.kind == "gp" and new.gated == model.gated
    assert replace(new.quality["ay_max"]) == model.quality["ay_max"]


# ------------------------------------------------------------------------------------- CLI
PREFIX = [sys.executable, "-m", "cli.main", "metamodel"]
FAST = ["--set", "ramp_steer.rate_deg_s=8", "--set", "ramp_steer.delta_h_max_deg=120"]


def _run(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([*PREFIX, *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=REPO_ROOT)  # fmt: skip


def _one_line_error(res: subprocess.CompletedProcess) -> str:
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tireopt: error: "), res.stderr
    return lines[0]


def test_cli_train_and_check(tmp_path):
    out = tmp_path / "mm"
    res = _run("train", "--tire", MF61_TIR, "--cvs", ",".join(SIM_CVS), "--omc",
               ",".join(SIM_OMC), *FAST, "--n", 32, "--kind", "gp", "--out", out)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "gate accepts 3 of 3 OMC" in res.stdout
    report = json.loads((out / "quality.json").read_text())
    assert report["gated"] == SIM_OMC and report["meta"]["tire"] == str(MF61_TIR)
    assert set(report["quality"]["understeer_gradient"]) >= {"r", "slope", "intercept",
                                                             "r2", "nrmse", "accepted"}  # fmt: skip
    res = _run("check", "--model", out / "model.pkl", "--tire", MF61_TIR, "--n", 32,
               "--out", tmp_path / "chk")  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "3 out of sample" in res.stdout
    chk = json.loads((tmp_path / "chk" / "check.json").read_text())
    assert chk["seed"] == 1 and chk["n"] == 32
    assert all(v["accepted"] for v in chk["out_of_sample"].values())
    err = _one_line_error(_run("check", "--model", out / "quality.json", "--tire", MF61_TIR))
    assert err.endswith("not a tireopt meta-model (KeyError)")


def _run_in_process(*args: object) -> subprocess.CompletedProcess:
    """The same command through typer's runner in this process (bad-input cases)."""
    from tests.cli.test_analysis_cli import run_in_process

    return run_in_process("metamodel", *args)


def test_cli_one_line_errors(tmp_path):
    common = ["--tire", MF61_TIR, "--cvs", "ky_nom", "--omc", "ay_max", "--out", tmp_path]
    assert "--kind" in _one_line_error(_run_in_process("train", *common, "--kind", "svm"))
    assert "--folds" in _one_line_error(_run_in_process("train", *common, "--folds", 1))
    assert "--cvs" in _one_line_error(_run_in_process("train", *common[:2], "--cvs", "nope",
                                                      *common[4:]))  # fmt: skip
    err = _one_line_error(
        _run_in_process("check", "--model", tmp_path / "x.pkl", "--tire", MF61_TIR)
    )
    # one case through a real interpreter: the exit code and stderr of the installed command
    assert "--kind" in _one_line_error(_run("train", *common, "--kind", "svm"))
    assert "--model: no such file" in err
