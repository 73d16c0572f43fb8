"""CommonRoad MB peer: tire and vehicle conversion, and the wrapper against the notes' numbers.

The tire tests call *their* formulas (``vehiclemodels.utils.tire_model``) in their own sign
convention and map the results with the conversion of ``tests/peer/commonroad_mb.py``:
our ``(κ, α, γ)`` -> their ``(s, α^c, γ) = (-κ, -α, γ)``, their ``Fx^c, Fy^c`` -> our
``Fx^c, -Fy^c``. Reference numbers of the MB runs: ``vehicle-and-maneuvers-notes.md`` §4.1.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from vehiclemodels.utils import tire_model as tm

from sim.tire.magic_formula import evaluate
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import G, VehicleParameters
from tests.peer import commonroad_mb as cm

V = 20.0  #: wheel speed of the tire comparisons [m/s] (above VXLOW: no low-speed model)
FZ = np.array([1500.0, 2700.0, 4000.0, 6000.0])
KAPPA = np.linspace(-0.3, 0.3, 25)
ALPHA = np.linspace(-0.25, 0.25, 21)
#: Camber values per branch of their sign(γ) offsets.
GAMMAS = {1: (0.02, 0.08), 0: (0.0,), -1: (-0.02, -0.08)}
RTOL = 1e-7  #: where the formulas are the same (Kya trick: u² < 1e-9; EPS terms ~1e-10)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def cr():
    return cm.commonroad_parameters()


@pytest.fixture(scope="module")
def tirs(cr, tmp_path_factory) -> dict[int, object]:
    """The converted tire for each camber branch, written to a file and read back."""
    out = {}
    for sign in (-1, 0, 1):
        path = Path(tmp_path_factory.mktemp("tir")) / f"commonroad_{sign:+d}.tir"
        path.write_text(cm.pac2002_tir_text(cr, camber_sign=sign), encoding="utf-8")
        out[sign] = read_tir(path)
    return out


@pytest.fixture(scope="module")
def ramp(cr):
    """Ramp steer 0.5 °/s from 1 s at 80 km/h, until a_y > 7 m/s² (t ≈ 5.5 s)."""
    t, d = cm.ramp_steer_input(t_end=5.8)
    return cm.run_mb(t, d, cm.V_80KMH, params=cr)


@pytest.fixture(scope="module")
def sine(cr):
    t, d = cm.single_sine_input()
    return cm.run_mb(t, d, cm.V_80KMH, params=cr)


# ----------------------------------------------------------------------------- helpers
def theirs(tp, kappa: float, alpha: float, gamma: float, fz: float) -> tuple[float, ...]:
    """Their pure and combined forces at OUR slip, mapped to OUR axes: Fx0, Fy0, Fx, Fy."""
    s, a = -kappa, -alpha
    fx0 = tm.formula_longitudinal(s, gamma, fz, tp)
    fy0, mu_y = tm.formula_lateral(a, gamma, fz, tp)
    fx = tm.formula_longitudinal_comb(s, a, fx0, tp)
    fy = tm.formula_lateral_comb(s, a, gamma, mu_y, fz, fy0, tp)
    return fx0, -fy0, fx, -fy


def theirs_svx_outside(tp, kappa: float, alpha: float, gamma: float, fz: float):
    """Their formulas with S_vx moved outside the sine (PAC2002 form): ``D sin θ + D s``.

    Built from their code: their Fx0 with ``p_vx1 = 0`` plus ``D s = p_dx1 p_vx1 Fz²``;
    their combined Fx is linear in Fx0.
    """
    tp0 = type(tp)(**{**vars(tp), "p_vx1": 0.0})
    s, a = -kappa, -alpha
    fx0 = tm.formula_longitudinal(s, gamma, fz, tp0) + tp.p_dx1 * tp.p_vx1 * fz * fz
    return fx0, tm.formula_longitudinal_comb(s, a, fx0, tp)


def ours(tir, fz, kappa, alpha, gamma):
    out = evaluate(tir.to_batch(), fz, kappa, alpha, gamma, V, extras=False)
    assert not out.limits.any(), out.limits.messages()
    return out


def grid(gamma: float):
    f, k, a = np.meshgrid(FZ, KAPPA, ALPHA, indexing="ij")
    return f.ravel()[None, :], k.ravel()[None, :], a.ravel()[None, :], np.full((1, f.size), gamma)


# ----------------------------------------------------------------------------- tire
def test_tir_text_reads_back_as_pac2002_mf52(tirs, cr):
    tir = tirs[0]
    assert (tir.fittyp, tir.version) == (6, "5.2")
    assert tir.strings["PROPERTY_FILE_FORMAT"] == "PAC2002"
    assert tir.params["UNLOADED_RADIUS"] == cr.R_w
    # the sign-mapped coefficients
    assert tir.params["PKY1"] * 2 / tir.params["PKY2"] == pytest.approx(cr.tire.p_ky1)
    assert tir.params["RHX1"] == -cr.tire.r_hx1
    assert tir.params["RBY3"] == -cr.tire.r_by3
    assert tir.params["RVY6"] == cr.tire.r_vy6
    assert tirs[1].params["PHY1"] == -cr.tire.p_hy1 and tirs[-1].params["PVY1"] == cr.tire.p_vy1


@pytest.mark.parametrize("sign", [1, 0, -1])
def test_pure_and_combined_lateral_force_reproduce_their_formulas(tirs, cr, sign):
    """Fy over Fz x κ x α for each camber branch (their sign(γ) offsets, exact per branch)."""
    for gamma in GAMMAS[sign]:
        fz, k, a, g = grid(gamma)
        out = ours(tirs[sign], fz, k, a, g)
        ref = np.array([theirs(cr.tire, *x) for x in zip(k[0], a[0], g[0], fz[0], strict=True)])
        scale = np.max(np.abs(ref[:, 3]))
        np.testing.assert_allclose(out.Fy[0], ref[:, 3], rtol=RTOL, atol=RTOL * scale)
        pure = k[0] == 0.0
        np.testing.assert_allclose(out.Fy[0, pure], ref[pure, 1], rtol=RTOL, atol=RTOL * scale)


@pytest.mark.parametrize("sign", [1, 0, -1])
def test_longitudinal_force_reproduces_their_formulas_with_svx_outside_the_sine(tirs, cr, sign):
    """Fx: identical to their formulas once their S_vx is added outside the sine (D sin θ + D s)."""
    for gamma in GAMMAS[sign]:
        fz, k, a, g = grid(gamma)
        out = ours(tirs[sign], fz, k, a, g)
        ref = np.array(
            [theirs_svx_outside(cr.tire, *x) for x in zip(k[0], a[0], g[0], fz[0], strict=True)]
        )
        scale = np.max(np.abs(ref[:, 1]))
        np.testing.assert_allclose(out.Fx[0], ref[:, 1], rtol=RTOL, atol=RTOL * scale)
        pure = a[0] == 0.0
        np.testing.assert_allclose(out.Fx[0, pure], ref[pure, 0], rtol=RTOL, atol=RTOL * scale)


def test_longitudinal_force_vs_their_svx_inside_the_sine(tirs, cr):
    """Their actual Fx0 = D sin(θ + s): same free-rolling slip, difference at most D |s|."""
    tp = cr.tire
    tir = tirs[0]
    for fz in FZ:
        d_s = tp.p_dx1 * fz * abs(tp.p_vx1 * fz)  # D |s|
        ref = np.array([theirs(tp, kk, 0.0, 0.0, fz)[0] for kk in KAPPA])
        got = ours(tir, fz, KAPPA[None, :], 0.0, 0.0).Fx[0]
        # D |sin(θ + s) - sin θ - s| ≈ D |s| |1 - cos θ|: D|s| at the peak (θ = π/2), up to
        # 1.85 D|s| at full slide (θ -> C π/2 = 2.58 rad)
        assert np.max(np.abs(got - ref)) <= 2.0 * d_s
        assert np.max(np.abs(got - ref)) > 0.9 * d_s  # the difference is real
        small = np.abs(KAPPA) <= 0.0125
        assert np.max(np.abs(got - ref)[small]) < 0.05 * d_s  # near free rolling

        def f_ours(kk, fz=fz):
            return float(ours(tir, fz, kk, 0.0, 0.0).Fx[0])

        def f_theirs(kk, fz=fz):
            return theirs(tp, kk, 0.0, 0.0, fz)[0]

        k0_ours = brentq(f_ours, -0.05, 0.05, xtol=1e-14)
        k0_theirs = brentq(f_theirs, -0.05, 0.05, xtol=1e-14)
        # ours: sin θ = -s, theirs: θ = -s -> Δθ = s³/6, Δκ = Δθ D/K (1.3e-6 at 6 kN)
        d_kappa = abs(tp.p_vx1 * fz) ** 3 / 6 * tp.p_dx1 / tp.p_kx1
        assert k0_ours == pytest.approx(k0_theirs, abs=1.5 * d_kappa + 1e-12), fz


def test_camber_branches_differ_by_their_offsets(tirs, cr):
    """A wrong branch is caught: at γ = +0.02 only camber_sign = +1 matches their Fy."""
    fz, k, a, g = grid(0.02)
    ref = np.array([theirs(cr.tire, *x)[3] for x in zip(k[0], a[0], g[0], fz[0], strict=True)])
    err = {s: np.max(np.abs(ours(tirs[s], fz, k, a, g).Fy[0] - ref)) for s in (-1, 0, 1)}
    assert err[1] < 1e-3
    assert err[0] > 0.01 * 1500 and err[-1] > 1.5 * err[0]


def test_moments_are_zero_and_rolling_radius_is_their_wheel_radius(tirs, cr):
    """They have no Mz, My, Mx; they use R_w for slip and wheel torque."""
    tir = tirs[1]
    fz, k, a, g = grid(0.05)
    out = evaluate(tir.to_batch(), fz, k, a, g, V)
    assert np.max(np.abs(out.Mz)) == 0.0 and np.max(np.abs(out.My)) == 0.0
    assert np.max(np.abs(out.Mx)) == 0.0
    np.testing.assert_allclose(out.Re, cr.R_w, rtol=1e-12)
    # relaxation lengths: short (≈ 0.05 m at the static loads), as documented
    static = np.array(cm.mb_static_axle_loads(cr)) / 2
    rel = evaluate(tir.to_batch(), static[None, :], 0.0, 0.0, 0.0, V)
    np.testing.assert_allclose(rel.sigmay, 0.05, rtol=0.01)
    np.testing.assert_allclose(rel.sigmax, 0.05, rtol=0.1)


def test_same_physical_wheel_motion_gives_the_same_body_force(tirs, cr):
    """Kinematics + forces in both conventions: body-axis forces agree (our ISO axes).

    Ours (ISO): v_l = u cos δ + v sin δ, v_s = -u sin δ + v cos δ, α = atan2(v_s, |v_l|),
    κ = (ω R - v_l)/v_l, F_X = Fx cos δ - Fy sin δ, F_Y = Fx sin δ + Fy cos δ.
    Theirs (y right): v^c = -v, δ^c = -δ, α^c = atan(v^c/u) - δ^c, u_w = u cos δ^c + v^c sin δ^c,
    s = 1 - R ω/u_w, F_X = Fx cos δ^c - Fy sin δ^c, F_Y^c = Fy cos δ^c + Fx sin δ^c = -F_Y.
    """
    tp, tir, R, fz = cr.tire, tirs[0], cr.R_w, 3000.0
    for u, v, delta, spin in ((20.0, 0.4, 0.03, 1.01), (20.0, -0.6, -0.05, 0.995)):
        omega = spin * u / R
        vl = u * math.cos(delta) + v * math.sin(delta)
        vs = -u * math.sin(delta) + v * math.cos(delta)
        o = ours(tir, fz, (omega * R - vl) / vl, math.atan2(vs, abs(vl)), 0.0)
        fx, fy = float(o.Fx[0]), float(o.Fy[0])
        ours_xy = (
            fx * math.cos(delta) - fy * math.sin(delta),
            fx * math.sin(delta) + fy * math.cos(delta),
        )
        vc, dc = -v, -delta
        ac = math.atan(vc / u) - dc
        sc = 1 - R * omega / (u * math.cos(dc) + vc * math.sin(dc))
        fx0 = tm.formula_longitudinal(sc, 0.0, fz, tp)
        fy0, mu = tm.formula_lateral(ac, 0.0, fz, tp)
        fxc = tm.formula_longitudinal_comb(sc, ac, fx0, tp)
        fyc = tm.formula_lateral_comb(sc, ac, 0.0, mu, fz, fy0, tp)
        theirs_xy = (
            fxc * math.cos(dc) - fyc * math.sin(dc),
            -(fyc * math.cos(dc) + fxc * math.sin(dc)),
        )
        assert abs(ours_xy[1]) > 100.0  # a real side force
        assert fy == pytest.approx(-fyc, rel=1e-7)  # wheel axes: Fy = -Fy^c
        # Fx: their S_vx inside the sine differs by D s (cos θ - 1), ~1 N at this small slip;
        # it enters F_Y through sin δ
        assert fx == pytest.approx(fxc, abs=3.0)
        assert ours_xy[0] == pytest.approx(theirs_xy[0], abs=3.0)
        assert ours_xy[1] == pytest.approx(theirs_xy[1], abs=3.0 * abs(math.sin(delta)) + 1e-6)


# ----------------------------------------------------------------------------- vehicle
def test_vehicle_json_validates_and_static_axle_loads_match(cr):
    car = VehicleParameters.validated(cm.vehicle_parameters_json(cr), source="commonroad")
    front, rear = car.static_axle_loads
    mb_front, mb_rear = cm.mb_static_axle_loads(cr)
    assert front / (front + rear) == pytest.approx(mb_front / (mb_front + mb_rear), rel=1e-12)
    # their m = 1093.29523 kg vs m_s + m_uf + m_ur = 1093.29518 kg (rounding in their data)
    assert (front + rear) / G == pytest.approx((mb_front + mb_rear) / cm.G_MB, rel=1e-7)
    assert car.mass == cr.m and car.length == pytest.approx(cr.a + cr.b, abs=1e-12)
    assert car.steering_ratio == 1.0 and car.drag_area == 0.0
    assert (car.roll_centre_front, car.roll_centre_rear) == (0.0, 0.0)


def test_roll_stiffness_formula(cr):
    """½ k T² - K_ts per axle (their K_ts < 0 stiffens), then tires in series."""
    rs = cm.roll_stiffness_breakdown(cr)
    assert rs["k_susp_front"] == pytest.approx(0.5 * cr.K_sf * cr.T_f**2 + abs(cr.K_tsf))
    assert rs["k_susp_rear"] == pytest.approx(0.5 * cr.K_sr * cr.T_r**2 + abs(cr.K_tsr))
    k_f = 1 / (1 / rs["k_susp_front"] + 1 / (0.5 * cr.K_zt * cr.T_f**2))
    assert rs["k_series_front"] == pytest.approx(k_f)
    for model, key in (("pendulum", "k_pendulum"), ("quasi_static", "k_quasi_static")):
        car = VehicleParameters.validated(cm.vehicle_parameters_json(cr, roll_model=model))
        assert car.roll_stiffness_front + car.roll_stiffness_rear == pytest.approx(rs[key])


# ----------------------------------------------------------------------------- MB runs
def test_wrapper_follows_the_prescribed_steer_and_holds_speed(ramp):
    np.testing.assert_allclose(ramp["delta_mb"], ramp["delta"], atol=1e-7)
    assert np.max(np.abs(ramp["vx"] - cm.V_80KMH)) < 0.05
    assert ramp["ay"][-1] > 7.0 and ramp["r"][-1] > 0 and ramp["roll"][-1] > 0  # left turn


def test_ramp_steer_reproduces_the_notes_points(ramp):
    """Notes §4.1: a_y = 4: δ = 1.267°, β/δ = -0.225, roll 3.55°; a_y = 7: β/δ = -0.364."""
    assert cm.beta_delta_at(ramp, 4.0) == pytest.approx(-0.225, rel=0.05)
    assert cm.beta_delta_at(ramp, 7.0) == pytest.approx(-0.364, rel=0.05)
    assert math.degrees(cm.value_at_ay(ramp, "delta", 4.0)) == pytest.approx(1.267, rel=0.02)
    assert math.degrees(cm.value_at_ay(ramp, "roll", 4.0)) == pytest.approx(3.55, rel=0.03)


def test_ramp_steer_gradients(ramp):
    """Gradients over a_y = 1..4 m/s² as this wrapper measures them (see README: the notes'
    -0.075 / 0.320 could not be reproduced with any controller, start time or integrator)."""
    assert cm.dbeta_day(ramp) == pytest.approx(-0.096, rel=0.05)
    assert cm.ddelta_day(ramp) == pytest.approx(0.300, rel=0.02)
    assert cm.ddelta_day(ramp) == pytest.approx(
        math.degrees((0.0 + 2.5789128) / cm.V_80KMH**2), rel=0.02
    )


@pytest.mark.xfail(strict=True, reason="notes §4.1 gradients not reproducible (README)")
def test_ramp_steer_gradients_of_the_notes(ramp):
    assert cm.dbeta_day(ramp) == pytest.approx(-0.075, rel=0.10)
    assert cm.ddelta_day(ramp) == pytest.approx(0.320, rel=0.05)


def test_single_sine_peak_yaw_rate(sine):
    """Notes §4.1: 2° road-wheel, 0.5 Hz, 80 km/h -> peak r 16.2 °/s."""
    assert math.degrees(cm.peak_yaw_rate(sine)) == pytest.approx(16.2, rel=0.05)
    assert np.max(np.abs(sine["vx"] - cm.V_80KMH)) < 0.05


def test_converted_roll_camber_and_load_transfer_match_the_mb_run(ramp, cr):
    """Quasi-static quantities of our converted vehicle against their dynamics at a_y = 4."""
    phi = cm.value_at_ay(ramp, "roll", 4.0)
    for model in ("pendulum", "quasi_static"):
        car = VehicleParameters.validated(cm.vehicle_parameters_json(cr, roll_model=model))
        k_roll = car.roll_stiffness_front + car.roll_stiffness_rear
        mh = car.mass * car.cog_height  # roll centres at 0: h' = h
        k_net = k_roll - (mh * G if model == "pendulum" else 0.0)
        assert phi == pytest.approx(mh * 4.0 / k_net, rel=0.02), model
    for axle, kg in (("f", car.camber_per_roll_front), ("r", car.camber_per_roll_rear)):
        gamma = 0.5 * sum(cm.value_at_ay(ramp, f"gamma_{axle}{s}", 4.0) for s in "lr")
        assert gamma / phi == pytest.approx(kg, rel=0.03), axle
    d_f = cm.value_at_ay(ramp, "Fz_fr", 4.0) - cm.value_at_ay(ramp, "Fz_fl", 4.0)
    d_r = cm.value_at_ay(ramp, "Fz_rr", 4.0) - cm.value_at_ay(ramp, "Fz_rl", 4.0)
    share = d_f * cr.T_f / (d_f * cr.T_f + d_r * cr.T_r)
    assert share == pytest.approx(car.roll_stiffness_front_share, abs=0.01)
    # total transfer: ours (pendulum) Σ ΔFz t = m h (a_y + g φ); theirs adds unsprung terms
    total = 0.5 * (d_f * cr.T_f + d_r * cr.T_r)
    assert total == pytest.approx(car.mass * car.cog_height * (4.0 + G * phi), rel=0.02)
