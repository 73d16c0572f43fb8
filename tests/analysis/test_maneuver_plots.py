"""Maneuver plots: every PNG is written and valid, the FFT estimator recovers a known system,
units and legends are right, and NaN tails (ended or failed individuals) break nothing."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from scipy import signal

from analysis import maneuver_plots as mp
from sim.maneuvers.catalogue import maneuver_settings
from sim.maneuvers.run import ManeuverRun
from sim.maneuvers.runner import run_maneuvers
from sim.tire.tir_io import read_tir
from sim.vehicle.parameters import VehicleParameters
from tests.paths import MF61_TIR

LABELS = ["base tire", "LKY x 0.7"]
#: Short settings: the whole set simulates in well under a second.
SPECS = [
    ("ramp_steer", {"rate_deg_s": 8, "delta_h_max_deg": 60}),
    ("step_steer", {"hold_s": 2}),
    ("single_sine", {"after_s": 2}),
    ("frequency_response", {"sweep_s": 10, "delta_h_deg": 10}),
    ("straight_braking", {"speed_kmh": 60}),
    ("braking_in_turn", {"t_brake_s": 2}),
    ("weave", {"cycles": 1}),
]
ALL_PLOTS = {name for name, _ in SPECS}
RAD = np.pi / 180.0


@pytest.fixture(scope="module")
def runs() -> dict[str, ManeuverRun]:
    """All seven maneuvers for two tires that differ in cornering stiffness."""
    tires = read_tir(MF61_TIR).to_batch().tile(2)
    tires = tires.replace(LKY=tires["LKY"] * np.array([1.0, 0.7]))
    return run_maneuvers(tires, VehicleParameters(), SPECS)


def _assert_png(path: Path) -> None:
    assert path.is_file() and path.suffix == ".png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[2] in (3, 4)
    assert 400 <= img.shape[0] <= 2000 and 800 <= img.shape[1] <= 2000
    assert img[..., :3].std() > 0.05  # not a blank canvas


def _line(fig, label_prefix: str):
    """The first line of ``fig`` whose label starts with ``label_prefix``."""
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_label().startswith(label_prefix):
                return line
    raise AssertionError(f"no line labelled {label_prefix!r}")


def _with_nan_tails(run: ManeuverRun) -> ManeuverRun:
    """Three individuals: 0 intact, 1 fails at 60 % of the record, 2 never ran (all NaN)."""
    n = run.t.size
    cut = int(0.6 * n)
    signals = {}
    for k, v in run.signals.items():
        failed = v[1].copy()
        failed[cut:] = np.nan
        signals[k] = np.stack([v[0], failed, np.full(n, np.nan)])
    reasons = ["", "state became non-finite", "not run: a_y never reached 4 m/s^2"]
    return dataclasses.replace(run, signals=signals, status=np.array([0, 1, 10]), reasons=reasons)


def test_write_standard_plots_writes_a_valid_png_per_maneuver(runs, tmp_path):
    paths = mp.write_standard_plots(runs, tmp_path / "plots", labels=LABELS)
    assert [p.stem for p in paths] == list(runs)
    assert {p.stem for p in paths} == ALL_PLOTS
    for p in paths:
        assert p.parent == tmp_path / "plots"
        _assert_png(p)


def test_single_plot_functions_return_their_path(runs, tmp_path):
    writers = {
        "ramp_steer": mp.plot_ramp_steer,
        "step_steer": mp.plot_step_steer,
        "single_sine": mp.plot_single_sine,
        "frequency_response": mp.plot_frequency_response,
        "straight_braking": mp.plot_straight_braking,
        "braking_in_turn": mp.plot_braking_in_turn,
        "weave": mp.plot_weave,
    }
    assert set(writers) == set(mp.FIGURES) == ALL_PLOTS
    path = tmp_path / "sub" / "weave.png"
    assert writers["weave"](runs["weave"], path) == path
    _assert_png(path)


def test_only_available_maneuvers_are_plotted(runs, tmp_path):
    other = dataclasses.replace(runs["step_steer"], maneuver="straight_running")
    paths = mp.write_standard_plots(
        {"ramp_steer": runs["ramp_steer"], "straight_running": other}, tmp_path
    )
    assert paths == [tmp_path / "ramp_steer.png"]


@pytest.mark.parametrize("name", sorted(ALL_PLOTS))
def test_labels_appear_in_the_legend(runs, name):
    texts = mp.legend_labels(mp.FIGURES[name](runs[name], LABELS))
    for label in LABELS:
        assert label in texts
    default = mp.legend_labels(mp.FIGURES[name](runs[name], None))
    assert "individual 0" in default and "individual 1" in default


def test_wrong_number_of_labels_is_an_error(runs):
    with pytest.raises(ValueError, match="labels: 1 given for 2 individuals"):
        mp.figure_step_steer(runs["step_steer"], ["only one"])


@pytest.mark.filterwarnings("error")
def test_nan_tails_break_no_plot(runs, tmp_path):
    broken = {name: _with_nan_tails(run) for name, run in runs.items()}
    labels = ["ok", "failed", "not run"]
    paths = mp.write_standard_plots(broken, tmp_path, labels=labels)
    assert {p.stem for p in paths} == ALL_PLOTS
    for p in paths:
        _assert_png(p)
    texts = mp.legend_labels(mp.figure_step_steer(broken["step_steer"], labels))
    assert "ok" in texts
    assert "failed (state became non-finite)" in texts
    assert any(t.startswith("not run (not run: a_y never") for t in texts)
    f, H = mp.transfer_function(broken["frequency_response"])
    assert np.isfinite(H[0]).all()
    assert np.isnan(H[1:]).all()
    assert f.size == H.shape[1]


def test_plotted_values_are_in_display_units(runs):
    run = runs["step_steer"]
    fig = mp.figure_step_steer(run, LABELS)
    dh, r = fig.axes[0].get_lines()[0], fig.axes[1].get_lines()[0]
    assert np.nanmax(dh.get_ydata()) == pytest.approx(run.meta["delta_h_amplitude"][0] / RAD)
    assert np.nanmax(r.get_ydata()) == pytest.approx(np.nanmax(run.signals["r"][0]) / RAD)
    tau = dh.get_xdata()
    assert tau[0] == pytest.approx(-run.meta["t_event"])  # time relative to 50 % of the step
    assert "[deg]" in fig.axes[0].get_ylabel() and "[deg/s]" in fig.axes[1].get_ylabel()


def test_ramp_steer_ackermann_line(runs):
    run = runs["ramp_steer"]
    veh, v = run.vehicle, run.meta["speed"]
    assert mp.ackermann_steer(veh, v, 4.0) == pytest.approx(
        veh.steering_ratio * veh.length * 4.0 / v**2
    )
    fig = mp.figure_ramp_steer(run, LABELS)
    line = _line(fig, "Ackermann")
    ay, dh_deg = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    np.testing.assert_allclose(dh_deg, veh.steering_ratio * veh.length * ay / v**2 / RAD)
    assert ay.max() >= 7.0  # the 7 m/s² mark is always inside the line's range
    # the understeering car needs more than the Ackermann angle at 4 m/s²
    swa = _line(fig, LABELS[0])
    assert np.interp(4.0, swa.get_xdata(), swa.get_ydata()) > np.interp(4.0, ay, dh_deg)


def _first_order_run(K: np.ndarray, T: np.ndarray, offset: np.ndarray) -> ManeuverRun:
    """A sweep run whose yaw rate is K/(1 + sT) applied to the catalogue's log chirp."""
    dt = 0.01
    settings = maneuver_settings(
        "frequency_response", {"sweep_s": 20, "delta_h_deg": 10, "f_end_hz": 2}
    )
    program = settings.program(dt)
    dh = program.delta_h[0]
    t = np.arange(dh.size) * dt
    r = np.stack(
        [signal.lsim(([k], [tc, 1.0]), dh, t)[1] + c for k, tc, c in zip(K, T, offset, strict=True)]
    )
    signals = {"delta_h": np.tile(dh, (K.size, 1)), "r": r, "ay": program.v0 * r}
    return ManeuverRun("frequency_response", t, signals, np.zeros(K.size, dtype=int),
                       [""] * K.size, VehicleParameters(), {}, dict(program.meta))  # fmt: skip


def test_transfer_function_recovers_a_first_order_lag():
    K = np.array([0.45, 0.30])  # [1/s]
    T = np.array([0.08, 0.20])  # [s]
    offset = np.array([0.0, 0.003])  # straight-running yaw-rate drift [rad/s]
    run = _first_order_run(K, T, offset)
    f, H = mp.transfer_function(run, "r")
    assert H.shape == (2, f.size)
    assert f.min() >= run.meta["f_start"] and f.max() <= run.meta["f_end"]
    assert f.min() < 0.12 and f.max() > 1.98
    for f0 in (0.5, 1.0):
        exact = K / (1.0 + 2j * np.pi * f0 * T)
        h = np.array([np.interp(f0, f, H[b].real) + 1j * np.interp(f0, f, H[b].imag)
                      for b in range(2)])  # fmt: skip
        np.testing.assert_allclose(np.abs(h), np.abs(exact), rtol=0.02)
        np.testing.assert_allclose(np.angle(h, deg=True), np.angle(exact, deg=True), atol=2.0)
    # the whole band, not just two points
    exact = K[:, None] / (1.0 + 2j * np.pi * f[None, :] * T[:, None])
    np.testing.assert_allclose(np.abs(H), np.abs(exact), rtol=0.02)
    _, H_ay = mp.transfer_function(run, "ay")
    np.testing.assert_allclose(H_ay, run.meta["speed"] * H, rtol=1e-9)


def test_bode_plot_shows_the_estimate(tmp_path):
    run = _first_order_run(np.array([0.45]), np.array([0.1]), np.array([0.0]))
    fig = mp.figure_frequency_response(run, ["lag"])
    f, H = mp.transfer_function(run, "r")
    gain, phase = fig.axes[0].get_lines()[0], fig.axes[2].get_lines()[0]
    np.testing.assert_allclose(gain.get_xdata(), f)
    np.testing.assert_allclose(gain.get_ydata(), np.abs(H[0]))
    np.testing.assert_allclose(phase.get_ydata(), np.angle(H[0], deg=True), atol=1e-9)
    assert fig.axes[0].get_xlim() == (0.0, 2.0)
    # a_y gain per 100 deg SWA
    np.testing.assert_allclose(
        fig.axes[1].get_lines()[0].get_ydata(), run.meta["speed"] * np.abs(H[0]) * 100 * RAD
    )
    _assert_png(mp.plot_frequency_response(run, tmp_path / "bode.png", ["lag"]))


def test_transfer_function_of_the_simulated_car(runs):
    """Low-frequency limits of the real sweep: small lag, and a_y ≈ v r (steady cornering)."""
    run = runs["frequency_response"]
    f, H_r = mp.transfer_function(run, "r")
    _, H_ay = mp.transfer_function(run, "ay")
    assert np.isfinite(H_r).all() and np.isfinite(H_ay).all()
    lo = f < 0.15
    assert (np.abs(np.angle(H_r[:, lo], deg=True)) < 10.0).all()
    ratio = np.abs(H_ay[:, lo]) / (run.meta["speed"] * np.abs(H_r[:, lo]))
    np.testing.assert_allclose(ratio, 1.0, atol=0.03)
    # the lower cornering stiffness gives the smaller yaw gain over the whole band
    assert (np.abs(H_r[1]) < np.abs(H_r[0])).all()


def test_transfer_function_needs_a_sweep(runs):
    with pytest.raises(ValueError, match="not a sine sweep"):
        mp.transfer_function(runs["step_steer"])
    with pytest.raises(ValueError, match="unknown signal"):
        mp.transfer_function(runs["frequency_response"], "nope")
