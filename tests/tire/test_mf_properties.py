"""Physics laws and properties of the MF model (independent of the golden data)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR
from tests.symmetric_tire import symmetric

FZ0 = 6752.0
V = 16.6


@pytest.fixture(scope="module", params=[MF61_TIR, MF52_TIR], ids=["mf61", "mf52"])
def symmetric_tire(request) -> MFParameterBatch:
    tire = read_tir(request.param)
    return symmetric(tire.params)


def test_lateral_force_and_aligning_torque_are_odd_without_offsets(symmetric_tire):
    alpha = np.deg2rad(np.linspace(0.25, 15, 60))[None, :]
    fz = symmetric_tire["FNOMIN"][0]
    pos = evaluate(symmetric_tire, fz, 0.0, alpha, 0.0, V, extras=False)
    neg = evaluate(symmetric_tire, fz, 0.0, -alpha, 0.0, V, extras=False)
    np.testing.assert_allclose(neg.Fy, -pos.Fy, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(neg.Mz, -pos.Mz, rtol=1e-12, atol=1e-9)
    assert np.all(pos.Fy < 0), "ISO-W: positive slip angle gives negative Fy"


def test_longitudinal_force_is_odd_without_offsets(symmetric_tire):
    kappa = np.linspace(0.005, 0.5, 100)[None, :]
    fz = symmetric_tire["FNOMIN"][0]
    pos = evaluate(symmetric_tire, fz, kappa, 0.0, 0.0, V, extras=False)
    neg = evaluate(symmetric_tire, fz, -kappa, 0.0, 0.0, V, extras=False)
    np.testing.assert_allclose(neg.Fx, -pos.Fx, rtol=1e-12, atol=1e-9)
    assert np.all(pos.Fx > 0), "ISO-W: driving slip gives positive Fx"


@pytest.mark.parametrize("load_factor", [0.5, 1.0, 1.5])
def test_peak_of_pure_curves_equals_D(symmetric_tire, load_factor):
    """max |Fy0| = Dy = muy Fz and max |Fx0| = Dx = mux Fz (C > 1: the curve has a peak)."""
    fz = load_factor * symmetric_tire["FNOMIN"][0]
    ref = evaluate(symmetric_tire, fz, 0.0, 0.0, 0.0, V, extras=False)

    def neg_fy(a):
        return -abs(evaluate(symmetric_tire, fz, 0.0, a, 0.0, V, extras=False).Fy[0])

    def neg_fx(k):
        return -abs(evaluate(symmetric_tire, fz, k, 0.0, 0.0, V, extras=False).Fx[0])

    peak_y = -minimize_scalar(
        neg_fy, bounds=(0.01, 0.5), method="bounded", options={"xatol": 1e-10}
    ).fun
    peak_x = -minimize_scalar(
        neg_fx, bounds=(0.01, 0.5), method="bounded", options={"xatol": 1e-10}
    ).fun
    assert peak_y == pytest.approx(ref.muy[0] * fz, rel=1e-9)
    assert peak_x == pytest.approx(ref.mux[0] * fz, rel=1e-9)


def test_slopes_at_zero_slip_equal_the_reported_stiffnesses(symmetric_tire):
    fz = symmetric_tire["FNOMIN"][0]
    h = 1e-6
    out = evaluate(symmetric_tire, fz, np.array([[-h, h, 0.0]]), 0.0, 0.0, V, extras=False)
    assert (out.Fx[0, 1] - out.Fx[0, 0]) / (2 * h) == pytest.approx(out.Kxk[0, 2], rel=1e-6)
    out = evaluate(symmetric_tire, fz, 0.0, np.array([[-h, h, 0.0]]), 0.0, V, extras=False)
    assert (out.Fy[0, 1] - out.Fy[0, 0]) / (2 * h) == pytest.approx(out.Kya[0, 2], rel=1e-6)


def _grid():
    k, a = np.meshgrid(np.linspace(-0.5, 0.5, 101), np.deg2rad(np.linspace(-15, 15, 61)))
    return k.ravel()[None, :], a.ravel()[None, :]


def test_combined_slip_never_exceeds_pure_slip(symmetric_tire):
    """Weighting functions G_xa, G_yk <= 1: combined slip only reduces each force."""
    kappa, alpha = _grid()
    for fz in (0.5, 1.0, 1.5):
        fz = fz * symmetric_tire["FNOMIN"][0]
        comb = evaluate(symmetric_tire, fz, kappa, alpha, 0.0, V, extras=False)
        fx0 = evaluate(symmetric_tire, fz, kappa, 0.0, 0.0, V, extras=False).Fx
        fy0 = evaluate(symmetric_tire, fz, 0.0, alpha, 0.0, V, extras=False).Fy
        assert np.all(np.abs(comb.Fx) <= np.abs(fx0) * (1 + 1e-12))
        assert np.all(np.abs(comb.Fy) <= np.abs(fy0) * (1 + 1e-12))


def test_combined_forces_inside_friction_ellipse_with_similarity_weighting(symmetric_tire):
    """(Fx/Dx)^2 + (Fy/Dy)^2 <= 1 over the whole (kappa, alpha) grid.

    The MF weighting functions bound the resultant by the pure-slip friction
    ellipse when they follow the similarity condition (C = 1, E = 0, no shifts,
    B_xa = B_y C_y and B_yk = B_x C_x): then G_xa(alpha) falls at least as fast as
    Fy0(alpha)/Dy rises. Fitted sample tires do not always satisfy it (the MF
    6.1 sample reaches 1.16 near peak braking slip at 3.5 deg), which is why the
    neutral base of the CV translation uses this weighting.
    """
    fz0 = symmetric_tire["FNOMIN"][0]
    ref = evaluate(symmetric_tire, fz0, 0.0, 0.0, 0.0, V, extras=False)
    by_cy = abs(ref.Kya[0]) / (ref.muy[0] * fz0)
    bx_cx = ref.Kxk[0] / (ref.mux[0] * fz0)
    similar = symmetric_tire.replace(
        RBX1=by_cy,
        RBX2=0.0,
        RBX3=0.0,
        RCX1=1.0,
        REX1=0.0,
        REX2=0.0,
        RBY1=bx_cx,
        RBY2=0.0,
        RBY3=0.0,
        RBY4=0.0,
        RCY1=1.0,
        REY1=0.0,
        REY2=0.0,
        PKY3=0.0,
    )
    kappa, alpha = _grid()
    out = evaluate(similar, fz0, kappa, alpha, 0.0, V, extras=False)
    ratio = (out.Fx / (out.mux * fz0)) ** 2 + (out.Fy / (out.muy * fz0)) ** 2
    assert ratio.max() <= 1.0 + 1e-9


def test_batch_of_different_tires_equals_one_call_per_tire():
    base = read_tir(MF61_TIR).to_batch()
    rng = np.random.default_rng(7)
    b = 6
    batch = base.tile(b).replace(
        PKY1=base["PKY1"][0] * rng.uniform(0.7, 1.3, b),
        PDX1=base["PDX1"][0] * rng.uniform(0.7, 1.3, b),
        QDZ1=base["QDZ1"][0] * rng.uniform(0.7, 1.3, b),
    )
    fz = rng.uniform(2000, 9000, (b, 5))
    kappa = rng.uniform(-0.2, 0.2, (b, 5))
    alpha = rng.uniform(-0.2, 0.2, (b, 5))
    gamma = rng.uniform(-0.05, 0.05, (b, 5))
    together = evaluate(batch, fz, kappa, alpha, gamma, 20.0)
    for i in range(b):
        alone = evaluate(
            batch.take([i]),
            fz[i : i + 1],
            kappa[i : i + 1],
            alpha[i : i + 1],
            gamma[i : i + 1],
            20.0,
        )
        for name, value in alone.as_dict().items():
            if name == "iKya":
                continue
            np.testing.assert_array_equal(together.as_dict()[name][i], value[0], err_msg=name)


def test_limits_are_applied_and_reported():
    tire = read_tir(MF61_TIR)
    batch = tire.to_batch()
    alpmax, fzmax = tire.params["ALPMAX"], tire.params["FZMAX"]
    out = evaluate(
        batch,
        np.array([[FZ0, FZ0, fzmax * 1.5]]),
        0.0,
        np.array([[alpmax + 0.2, alpmax, 0.0]]),
        0.0,
        V,
    )
    assert out.Fy[0, 0] == out.Fy[0, 1], "slip angle saturated at ALPMAX"
    assert out.limits.inputs["ALPMAX"].tolist() == [1]
    assert out.limits.inputs["FZMAX"].tolist() == [1]
    assert out.Fz[0, 2] == fzmax * 1.5, "the reported load is the input load"
    assert any("ALPMAX" in m for m in out.limits.messages())
    quiet = evaluate(batch, FZ0, 0.0, 0.05, 0.0, V)
    assert not quiet.limits.any()


def test_curvature_above_one_is_clamped_and_reported():
    batch = read_tir(MF61_TIR).to_batch().replace(PEX1=1.5, PEX4=0.0)
    out = evaluate(batch, FZ0, np.array([[0.1, 0.2]]), 0.0, 0.0, V, extras=False)
    assert out.limits.coefficients["Ex"].tolist() == [2]
    clamped = read_tir(MF61_TIR).to_batch().replace(PEX1=1.0, PEX2=0.0, PEX3=0.0, PEX4=0.0)
    ref = evaluate(clamped, FZ0, np.array([[0.1, 0.2]]), 0.0, 0.0, V, extras=False)
    np.testing.assert_allclose(out.Fx, ref.Fx, rtol=1e-12)


def test_standstill_and_zero_load_give_finite_outputs():
    batch = read_tir(MF61_TIR).to_batch()
    out = evaluate(
        batch, np.array([[0.0, FZ0, FZ0, -100.0]]), 0.1, 0.1, 0.0, np.array([[V, 0.0, 0.5, V]])
    )
    for name, value in out.as_dict().items():
        if name != "iKya":
            assert np.all(np.isfinite(value)), name
    assert out.Fx[0, 0] == 0.0 and out.Fy[0, 0] == 0.0
    assert out.My[0, 1] == 0.0, "no rolling resistance at standstill"
    assert out.limits.inputs["VXLOW"].tolist() == [2]
    assert out.limits.inputs["FZ_NEGATIVE"].tolist() == [1]
    # low-speed model: forces fade towards standstill
    assert abs(out.Fy[0, 2]) < abs(evaluate(batch, FZ0, 0.1, 0.1, 0.0, V).Fy[0])


def test_mismatched_batch_axis_is_rejected():
    batch = read_tir(MF61_TIR).to_batch().tile(3)
    with pytest.raises(ValueError, match="leading axis 2"):
        evaluate(batch, np.ones((2, 4)) * FZ0, 0.0, 0.0, 0.0, V)
