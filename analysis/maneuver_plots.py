"""The standard vehicle-dynamics plots of the maneuvers, for ``B`` individuals overlaid.

One figure per maneuver (ramp steer, step steer, single sine, frequency response,
straight braking, braking in a turn, weave), built from the
:class:`~sim.maneuvers.run.ManeuverRun` objects of
:func:`sim.maneuvers.runner.run_maneuvers`. Signals are SI (ISO 8855 axes: a left
turn has δ_H > 0, r > 0, a_y > 0); angles are shown in degrees and speeds in km/h
only on the plot axes, which say so. NaN tails (an individual that ended early or
failed) leave gaps; a failed individual's legend entry carries its reason.

For each maneuver there is a ``figure_<maneuver>(run, labels)`` that returns the
:class:`matplotlib.figure.Figure` (rendered with the Agg canvas, no pyplot state,
no display) and a ``plot_<maneuver>(run, path, labels)`` that writes it as a PNG;
:func:`write_standard_plots` writes whichever the available runs allow. The
frequency-response estimator is :func:`transfer_function`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sim.maneuvers.catalogue import MANEUVERS
from sim.maneuvers.run import ManeuverRun
from sim.vehicle.parameters import VehicleParameters

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

RAD2DEG = 180.0 / math.pi
MS2KMH = 3.6
#: Lateral accelerations marked on the ramp-steer plots [m/s²].
AY_MARKS = (4.0, 7.0)
#: Steering-wheel angle below which the ramp-steer yaw gain r/δ_H is not shown [rad].
YAW_GAIN_MIN_DELTA_H = 1.0 / RAD2DEG
#: Reference SWA of the lateral-acceleration gain: (m/s²) per 100° SWA [rad].
SWA_100DEG = 100.0 / RAD2DEG
DPI = 110
LINESTYLES = ("-", "--", ":", "-.")
WHEELS = ("fl", "fr", "rl", "rr")
_REASON_CHARS = 40


# ---------------------------------------------------------------------------------- estimators
def transfer_function(run: ManeuverRun, output: str = "r") -> tuple[np.ndarray, np.ndarray]:
    """Frequency response ``output/δ_H`` of a sine-sweep run, per individual.

    Estimated as the ratio of the cross-spectrum to the input auto-spectrum,
    ``H = conj(X) Y / |X|²``, of one FFT (vectorised over ``B``) of the window from
    the sweep start ``meta["t_event"]`` to the end of the record (the run-out after
    the sweep lets the response decay). Both signals are taken relative to their
    value at the window start (the straight-running offset), zero-padded to at
    least four times the window length and not tapered, so for a linear system at
    rest at both ends of the window the ratio is exact at every frequency where the
    sweep has power; only ``meta["f_start"] <= f <= meta["f_end"]`` is returned.

    Parameters
    ----------
    run:
        A run with ``meta`` keys ``t_event`` [s], ``f_start`` and ``f_end`` [Hz]
        (the ``frequency_response`` maneuver).
    output:
        Signal name of the response, e.g. ``"r"`` [rad/s] or ``"ay"`` [m/s²].

    Returns
    -------
    f:
        Frequencies [Hz], shape ``(nf,)``.
    H:
        Complex ``(B, nf)`` in [output unit / rad]: ``1/s`` for ``r``,
        ``(m/s²)/rad`` for ``ay``. NaN rows for individuals with a non-finite
        sample in the window (failed or not run).

    Raises
    ------
    ValueError
        The run lacks the sweep ``meta`` keys, or ``output`` is not a signal.
    """
    missing = [k for k in ("t_event", "f_start", "f_end") if k not in run.meta]
    if missing:
        raise ValueError(
            f"transfer_function: run '{run.maneuver}' is not a sine sweep "
            f"(meta lacks {', '.join(missing)})"
        )
    if output not in run.signals:
        raise ValueError(f"transfer_function: unknown signal '{output}'")
    t = np.asarray(run.t, dtype=float)
    dt = float(t[1] - t[0])
    k0 = int(np.searchsorted(t, float(run.meta["t_event"]) - 1e-6 * dt))
    x = np.asarray(run.signals["delta_h"], dtype=float)[:, k0:]
    y = np.asarray(run.signals[output], dtype=float)[:, k0:]
    ok = np.isfinite(x).all(axis=1) & np.isfinite(y).all(axis=1)
    x = np.where(ok[:, None], x - x[:, :1], 0.0)
    y = np.where(ok[:, None], y - y[:, :1], 0.0)
    n = x.shape[1]
    nfft = 1 << max(math.ceil(math.log2(4 * n)), 1)
    f = np.fft.rfftfreq(nfft, dt)
    band = (f >= float(run.meta["f_start"])) & (f <= float(run.meta["f_end"]))
    X = np.fft.rfft(x, nfft, axis=1)[:, band]
    Y = np.fft.rfft(y, nfft, axis=1)[:, band]
    sxx = (X.conj() * X).real
    sxy = X.conj() * Y
    H = np.full(sxy.shape, np.nan + 0j)
    good = ok[:, None] & (sxx > 0)
    np.divide(sxy, sxx, out=H, where=good)
    return f[band], H


def ackermann_steer(vehicle: VehicleParameters, speed: float, ay: np.ndarray) -> np.ndarray:
    """Kinematic (Ackermann) steering-wheel angle δ_H,A = i_s L a_y / v² [rad].

    ``speed`` [m/s], ``ay`` [m/s²]; ``i_s`` steering ratio [-], ``L`` wheelbase [m].
    """
    return vehicle.steering_ratio * vehicle.length * np.asarray(ay, dtype=float) / speed**2


# ---------------------------------------------------------------------------------- helpers
def _new_figure(nrows: int, ncols: int, figsize: tuple[float, float]) -> tuple[Figure, np.ndarray]:
    """A figure on the Agg canvas (no pyplot) with a 2-D array of axes."""
    # deferred: start-up: matplotlib loads only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(np.asarray(fig.subplots(nrows, ncols, squeeze=False)))
    return fig, axes


def _labels(run: ManeuverRun, labels: Sequence[str] | None) -> list[str]:
    """One legend entry per individual; a failed one gets its reason appended."""
    if labels is None:
        labels = [f"individual {b}" for b in range(run.size)]
    elif len(labels) != run.size:
        raise ValueError(f"labels: {len(labels)} given for {run.size} individuals")
    out = []
    for b, lab in enumerate(labels):
        why = run.reasons[b] if b < len(run.reasons) else ""
        if why:
            short = why if len(why) <= _REASON_CHARS else why[: _REASON_CHARS - 1] + "…"
            lab = f"{lab} ({short})"
        out.append(str(lab))
    return out


def _style(b: int) -> dict[str, object]:
    """Colour and line style of individual ``b`` (10 colours x 4 styles)."""
    return {"color": f"C{b % 10}", "ls": LINESTYLES[(b // 10) % len(LINESTYLES)], "lw": 1.4}


def _title(run: ManeuverRun) -> str:
    cls = MANEUVERS.get(run.maneuver)
    title = cls.title if cls is not None else run.maneuver
    speed = run.meta.get("speed")
    return f"{title}, v = {float(speed) * MS2KMH:.0f} km/h" if speed is not None else title


def _finish(axes: np.ndarray, xlabels: Sequence[str], ylabels: Sequence[str]) -> None:
    for ax, xl, yl in zip(axes.flat, xlabels, ylabels, strict=True):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)


def _legend(ax: Axes, n: int) -> None:
    ax.legend(fontsize=7, ncol=max(1, math.ceil(n / 12)))


def _t_event(run: ManeuverRun) -> float:
    return float(run.meta.get("t_event", 0.0))


def _save(fig: Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


# ---------------------------------------------------------------------------------- figures
def figure_ramp_steer(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Ramp steer, 2×2 vs a_y [m/s²]: δ_H with the Ackermann line, β, roll φ, yaw gain r/δ_H.

    Only ``t >= t_event`` (the ramp) is shown; a_y = 4 and 7 m/s² are marked.
    """
    names = _labels(run, labels)
    fig, axes = _new_figure(2, 2, (11.0, 8.0))
    keep = run.t >= _t_event(run) - 1e-9
    s = {k: run.signals[k][:, keep] for k in ("ay", "delta_h", "beta", "roll", "r")}
    gain = np.full(s["r"].shape, np.nan)
    np.divide(s["r"], s["delta_h"], out=gain, where=np.abs(s["delta_h"]) >= YAW_GAIN_MIN_DELTA_H)
    ys = (s["delta_h"] * RAD2DEG, s["beta"] * RAD2DEG, s["roll"] * RAD2DEG, gain)
    for b, name in enumerate(names):
        for ax, y in zip(axes.flat, ys, strict=True):
            ax.plot(s["ay"][b], y[b], label=name, **_style(b))
    ay_fin = s["ay"][np.isfinite(s["ay"])]
    ay_top = max(float(ay_fin.max()) if ay_fin.size else 0.0, max(AY_MARKS))
    ay_line = np.linspace(0.0, ay_top, 50)
    speed = float(run.meta["speed"])
    axes[0, 0].plot(ay_line, ackermann_steer(run.vehicle, speed, ay_line) * RAD2DEG, color="k",
                    ls="--", lw=1.0, label="Ackermann δ_H,A = i_s L a_y / v²")  # fmt: skip
    for ax in axes.flat:
        for mark in AY_MARKS:
            ax.axvline(mark, color="0.4", ls=":", lw=1.0)
            ax.text(mark, 0.98, f" {mark:g} m/s²", transform=ax.get_xaxis_transform(),
                    va="top", ha="left", fontsize=7, color="0.3")  # fmt: skip
    _finish(
        axes,
        ["lateral acceleration a_y [m/s²]"] * 4,
        [
            "steering-wheel angle δ_H [deg]",
            "side-slip angle β [deg]",
            "roll angle φ [deg]",
            "yaw gain r/δ_H [1/s]",
        ],
    )
    _legend(axes[0, 0], len(names) + 1)
    fig.suptitle(_title(run))
    return fig


def _time_histories(run: ManeuverRun, labels: Sequence[str] | None) -> Figure:
    """2×2 vs t − t_event: δ_H [deg], r [deg/s], a_y [m/s²], β [deg]."""
    names = _labels(run, labels)
    fig, axes = _new_figure(2, 2, (11.0, 8.0))
    tau = run.t - _t_event(run)
    sig = run.signals
    ys = (sig["delta_h"] * RAD2DEG, sig["r"] * RAD2DEG, sig["ay"], sig["beta"] * RAD2DEG)
    for b, name in enumerate(names):
        for ax, y in zip(axes.flat, ys, strict=True):
            ax.plot(tau, y[b], label=name, **_style(b))
    for ax in axes.flat:
        ax.axvline(0, color="0.4", ls=":", lw=1.0)
    _finish(
        axes,
        ["time t − t_event [s]"] * 4,
        [
            "steering-wheel angle δ_H [deg]",
            "yaw rate r [deg/s]",
            "lateral acceleration a_y [m/s²]",
            "side-slip angle β [deg]",
        ],
    )
    _legend(axes[0, 0], len(names))
    fig.suptitle(_title(run))
    return fig


def figure_step_steer(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Step steer: δ_H [deg], r [deg/s], a_y [m/s²], β [deg] vs t − t_event (50 % of the step)."""
    return _time_histories(run, labels)


def figure_single_sine(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Single sine: δ_H [deg], r [deg/s], a_y [m/s²], β [deg] vs t − t_event (sine start)."""
    return _time_histories(run, labels)


def figure_frequency_response(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Bode plot (linear frequency axis 0 … f_end [Hz]) of r/δ_H [1/s] and a_y/δ_H.

    Top row gains (r/δ_H in 1/s, a_y/δ_H in (m/s²) per 100° SWA), bottom row phases
    [deg], unwrapped from the lowest frequency; from :func:`transfer_function`.
    """
    names = _labels(run, labels)
    fig, axes = _new_figure(2, 2, (11.0, 8.0))
    f, h_r = transfer_function(run, "r")
    _, h_ay = transfer_function(run, "ay")
    for col, (h, scale) in enumerate(((h_r, 1.0), (h_ay, SWA_100DEG))):
        phase = np.unwrap(np.angle(h), axis=1) * RAD2DEG
        phase -= 360.0 * np.round(phase[:, :1] / 360.0)
        for b, name in enumerate(names):
            axes[0, col].plot(f, np.abs(h[b]) * scale, label=name, **_style(b))
            axes[1, col].plot(f, phase[b], label=name, **_style(b))
    f_end = float(run.meta["f_end"])
    for ax in axes.flat:
        ax.set_xlim(0.0, f_end)
    _finish(
        axes,
        ["frequency f [Hz]"] * 4,
        [
            "yaw-rate gain |r/δ_H| [1/s]",
            "gain |a_y/δ_H| [(m/s²)/100° SWA]",
            "phase of r/δ_H [deg]",
            "phase of a_y/δ_H [deg]",
        ],
    )
    for ax in axes[0]:
        ax.set_ylim(bottom=0.0)
    _legend(axes[0, 0], len(names))
    fig.suptitle(_title(run) + f", sweep {float(run.meta['f_start']):g}–{f_end:g} Hz")
    return fig


def figure_straight_braking(
    run: ManeuverRun, labels: Sequence[str] | None = None, individual: int = 0
) -> Figure:
    """Straight braking, 2×2: v [km/h] and −a_x [m/s²] vs t, κ per wheel vs t, s vs v.

    The slip panel shows the four wheels of ``individual``; the distance panel the
    braking distance s − s(t_event) [m] from brake onset against the speed [km/h].
    """
    names = _labels(run, labels)
    fig, axes = _new_figure(2, 2, (11.0, 8.0))
    t, sig = run.t, run.signals
    t0 = _t_event(run)
    v = np.hypot(sig["vx"], sig["vy"]) * MS2KMH
    after = t >= t0 - 1e-9
    k0 = int(np.argmax(after))
    dist = sig["s"][:, after] - sig["s"][:, k0 : k0 + 1]
    for b, name in enumerate(names):
        axes[0, 0].plot(t, v[b], label=name, **_style(b))
        axes[0, 1].plot(t, -sig["ax"][b], label=name, **_style(b))
        axes[1, 1].plot(v[b, after], dist[b], label=name, **_style(b))
    for w, ls in zip(WHEELS, LINESTYLES, strict=True):
        axes[1, 0].plot(t, sig[f"kappa_{w}"][individual], ls=ls, lw=1.4, label=w)
    for ax in axes.flat[:3]:
        ax.axvline(t0, color="0.4", ls=":", lw=1.0)
    _finish(
        axes,
        ["time t [s]", "time t [s]", "time t [s]", "speed v [km/h]"],
        [
            "speed v [km/h]",
            "deceleration −a_x [m/s²]",
            "longitudinal slip κ [-]",
            "distance from brake onset s [m]",
        ],
    )
    axes[1, 0].set_title(f"wheel slip, {names[individual]}", fontsize=9)
    axes[1, 0].legend(fontsize=7)
    _legend(axes[0, 0], len(names))
    fig.suptitle(_title(run) + f", brake onset t = {t0:g} s")
    return fig


def figure_braking_in_turn(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Braking in a turn, 2×2: r [deg/s], a_y [m/s²], β [deg] vs t − t_brake, and the path.

    The path Y vs X [m] (equal scales) marks the brake onset of each individual.
    """
    names = _labels(run, labels)
    fig, axes = _new_figure(2, 2, (11.0, 8.0))
    t0 = _t_event(run)
    tau = run.t - t0
    sig = run.signals
    k0 = int(np.argmax(run.t >= t0 - 1e-9))
    ys = (sig["r"] * RAD2DEG, sig["ay"], sig["beta"] * RAD2DEG)
    for b, name in enumerate(names):
        for ax, y in zip(axes.flat[:3], ys, strict=True):
            ax.plot(tau, y[b], label=name, **_style(b))
        axes[1, 1].plot(sig["X"][b], sig["Y"][b], label=name, **_style(b))
        axes[1, 1].plot(sig["X"][b, k0], sig["Y"][b, k0], "o", ms=4, color=_style(b)["color"])
    for ax in axes.flat[:3]:
        ax.axvline(0, color="0.4", ls=":", lw=1.0)
    axes[1, 1].set_aspect("equal", adjustable="datalim")
    _finish(
        axes,
        ["time t − t_brake [s]"] * 3 + ["X [m]"],
        [
            "yaw rate r [deg/s]",
            "lateral acceleration a_y [m/s²]",
            "side-slip angle β [deg]",
            "Y [m] (o: brake onset)",
        ],
    )
    _legend(axes[0, 0], len(names))
    fig.suptitle(_title(run) + f", brake onset t = {t0:g} s")
    return fig


def figure_weave(run: ManeuverRun, labels: Sequence[str] | None = None) -> Figure:
    """Weave loops over the analysis window t >= t_event: a_y [m/s²] and r [deg/s] vs δ_H [deg]."""
    names = _labels(run, labels)
    fig, axes = _new_figure(1, 2, (11.0, 4.8))
    keep = run.t >= _t_event(run) - 1e-9
    sig = {k: run.signals[k][:, keep] for k in ("delta_h", "ay", "r")}
    dh = sig["delta_h"] * RAD2DEG
    for b, name in enumerate(names):
        axes[0, 0].plot(dh[b], sig["ay"][b], label=name, **_style(b))
        axes[0, 1].plot(dh[b], sig["r"][b] * RAD2DEG, label=name, **_style(b))
    for ax in axes.flat:
        ax.axvline(0, color="k", lw=0.5)
    _finish(
        axes,
        ["steering-wheel angle δ_H [deg]"] * 2,
        ["lateral acceleration a_y [m/s²]", "yaw rate r [deg/s]"],
    )
    _legend(axes[0, 0], len(names))
    freq = run.meta.get("frequency")
    fig.suptitle(_title(run) + (f", {float(freq):g} Hz" if freq is not None else ""))
    return fig


FigureBuilder = Callable[[ManeuverRun, Sequence[str] | None], "Figure"]

#: Maneuver name -> figure builder (the maneuvers that have a standard plot).
FIGURES: dict[str, FigureBuilder] = {
    "ramp_steer": figure_ramp_steer,
    "step_steer": figure_step_steer,
    "single_sine": figure_single_sine,
    "frequency_response": figure_frequency_response,
    "straight_braking": figure_straight_braking,
    "braking_in_turn": figure_braking_in_turn,
    "weave": figure_weave,
}


# ---------------------------------------------------------------------------------- PNG writers
def plot_ramp_steer(run: ManeuverRun, path: Path, labels: Sequence[str] | None = None) -> Path:
    """Write :func:`figure_ramp_steer` to the PNG ``path``; returns ``path``."""
    return _save(figure_ramp_steer(run, labels), path)


def plot_step_steer(run: ManeuverRun, path: Path, labels: Sequence[str] | None = None) -> Path:
    """Write :func:`figure_step_steer` to the PNG ``path``; returns ``path``."""
    return _save(figure_step_steer(run, labels), path)


def plot_single_sine(run: ManeuverRun, path: Path, labels: Sequence[str] | None = None) -> Path:
    """Write :func:`figure_single_sine` to the PNG ``path``; returns ``path``."""
    return _save(figure_single_sine(run, labels), path)


def plot_frequency_response(
    run: ManeuverRun, path: Path, labels: Sequence[str] | None = None
) -> Path:
    """Write :func:`figure_frequency_response` (Bode plot) to the PNG ``path``; returns ``path``."""
    return _save(figure_frequency_response(run, labels), path)


def plot_straight_braking(
    run: ManeuverRun, path: Path, labels: Sequence[str] | None = None
) -> Path:
    """Write :func:`figure_straight_braking` to the PNG ``path``; returns ``path``."""
    return _save(figure_straight_braking(run, labels), path)


def plot_braking_in_turn(run: ManeuverRun, path: Path, labels: Sequence[str] | None = None) -> Path:
    """Write :func:`figure_braking_in_turn` to the PNG ``path``; returns ``path``."""
    return _save(figure_braking_in_turn(run, labels), path)


def plot_weave(run: ManeuverRun, path: Path, labels: Sequence[str] | None = None) -> Path:
    """Write :func:`figure_weave` to the PNG ``path``; returns ``path``."""
    return _save(figure_weave(run, labels), path)


def write_standard_plots(
    runs: Mapping[str, ManeuverRun], out_dir: Path, labels: Sequence[str] | None = None
) -> list[Path]:
    """Write ``<out_dir>/<name>.png`` for every run whose maneuver has a standard plot.

    ``labels`` (one per individual, the same individuals in every run) name the
    legend entries. Runs of other maneuvers (e.g. straight running) are skipped.
    Returns the written paths in the order of ``runs``.
    """
    out_dir = Path(out_dir)
    paths = []
    for name, run in runs.items():
        builder = FIGURES.get(run.maneuver)
        if builder is not None:
            paths.append(_save(builder(run, labels), out_dir / f"{name}.png"))
    return paths


def legend_labels(fig: Figure) -> list[str]:
    """All legend texts of a figure (axes and figure legends), in drawing order."""
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
    return [t.get_text() for lg in legends if lg is not None for t in lg.get_texts()]
