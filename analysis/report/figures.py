"""The report's figures as PNG bytes (matplotlib Agg canvas, no pyplot state, no files).

* :func:`convergence_png` -- best and median Err [%] (log), population size and
  mutation rate per generation;
* :func:`maneuver_pngs` -- the standard maneuver plots of
  :mod:`analysis.maneuver_plots` with the reference and found tires overlaid (the
  ramp steer is the analogue of the method's Fig. 3, the single sine of its Fig. 4);
* :func:`tire_curves_png` -- pure-slip F_y(α), F_x(κ), M_z(α) of both tires at the
  loads of :func:`analysis.validation.compare.curve_loads`.

Signals are SI; degrees and km/h only on the labelled plot axes.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from analysis.maneuver_plots import FIGURES
from analysis.tire_curves import pure_curves
from analysis.validation.compare import curve_loads
from sim.maneuvers.run import ManeuverRun
from sim.tire.parameters import MFParameterBatch

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Resolution of the embedded PNGs [dots per inch].
DPI = 100
#: The first eight bytes of every PNG file.
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Default legend labels of the two overlaid tires.
DEFAULT_LABELS = ("reference", "found")
#: Figure captions of the maneuver overlays.
CAPTIONS: dict[str, str] = {
    "ramp_steer": "Ramp steer (steady-state cornering) vs lateral acceleration "
    "(analogue of the method's Fig. 3).",
    "single_sine": "Single sine steer, time histories (analogue of the method's Fig. 4).",
    "step_steer": "Step steer, time histories.",
    "frequency_response": "Frequency response (Bode plot) of yaw rate and lateral acceleration.",
    "straight_braking": "Straight-line braking: speed, deceleration, wheel slip, distance.",
    "braking_in_turn": "Braking in a turn.",
    "weave": "On-centre weave.",
}


def _new_figure(
    nrows: int, ncols: int, figsize: tuple[float, float], sharex: bool = False
) -> tuple[Figure, np.ndarray]:
    """A figure on the Agg canvas (no pyplot) with a 2-D array of axes."""
    # deferred: start-up: matplotlib loads only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=sharex)
    return fig, np.asarray(axes)


def figure_png(fig: Figure, dpi: int = DPI) -> bytes:
    """The figure rendered as PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _positive(values: Sequence[float | None]) -> np.ndarray:
    """Floats with None, non-finite and non-positive entries as NaN (for a log axis)."""
    out = np.array([math.nan if v is None else float(v) for v in values], dtype=float)
    out[~(np.isfinite(out) & (out > 0))] = math.nan
    return out


def convergence_png(generations: Sequence[Mapping], title: str = "") -> bytes:
    """Convergence of a job: three stacked panels vs generation number.

    Top: best and median Err [%] of each generation and the best so far (log y, the
    1 % line marked); middle: population size; bottom: mutation rate (where the
    strategy reports one).

    Parameters
    ----------
    generations:
        ``[{number, best_error, median_error, size, mutation_rate}]``; errors in %,
        ``mutation_rate`` may be None.

    Raises
    ------
    ValueError
        No generations.
    """
    if not generations:
        raise ValueError("convergence_png: no generations")
    g = np.array([float(x["number"]) for x in generations])
    best = _positive([x.get("best_error") for x in generations])
    median = _positive([x.get("median_error") for x in generations])
    so_far = np.fmin.accumulate(np.where(np.isnan(best), np.inf, best))
    so_far[~np.isfinite(so_far)] = math.nan
    fig, axes = _new_figure(3, 1, (9.0, 8.0), sharex=True)
    ax_err, ax_size, ax_mut = axes[:, 0]
    if np.isfinite(best).any() or np.isfinite(median).any():
        ax_err.plot(g, so_far, "-", color="C0", lw=1.6, label="best so far")
        ax_err.plot(g, best, ".", color="C0", ms=4, label="best of generation")
        ax_err.plot(g, median, "--", color="C1", lw=1.2, label="median of generation")
        ax_err.set_yscale("log")
        ax_err.axhline(1.0, color="0.4", ls=":", lw=1.0, label="Err = 1 %")
        ax_err.legend(fontsize=8, loc="upper right")
    else:
        ax_err.text(0.5, 0.5, "no finite Err reported", ha="center", transform=ax_err.transAxes)
    ax_err.set_ylabel("Err [%]")
    sizes = np.array([math.nan if x.get("size") is None else x["size"] for x in generations])
    ax_size.step(g, sizes, where="mid", color="C2")
    ax_size.set_ylabel("population size [-]")
    if np.isfinite(sizes).any():
        ax_size.set_ylim(0.0, 1.15 * np.nanmax(sizes))
    rates = [x.get("mutation_rate") for x in generations]
    rate = np.array([math.nan if r is None else float(r) for r in rates])
    if np.isfinite(rate).any():
        ax_mut.plot(g, rate, "-", color="C3", lw=1.4)
    else:
        ax_mut.text(0.5, 0.5, "mutation rate not reported by this strategy", ha="center",
                    va="center", transform=ax_mut.transAxes)  # fmt: skip
    ax_mut.set_ylabel("mutation rate [-]")
    ax_mut.set_xlabel("generation [-]")
    for ax in axes[:, 0]:
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title or "Convergence")
    return figure_png(fig)


def maneuver_pngs(
    runs: Mapping[str, ManeuverRun], labels: Sequence[str] = DEFAULT_LABELS
) -> dict[str, bytes]:
    """The standard plot of every run whose maneuver has one, both tires overlaid.

    ``labels`` name the individuals of each run (row 0 = reference, row 1 = found
    for runs of :func:`analysis.validation.compare.simulate_pair`). Returns
    ``run name -> PNG bytes`` in the order of ``runs``.
    """
    out = {}
    for name, run in runs.items():
        builder = FIGURES.get(run.maneuver)
        if builder is not None:
            out[name] = figure_png(builder(run, list(labels)))
    return out


def tire_curves_png(
    reference: MFParameterBatch,
    found: MFParameterBatch | tuple[MFParameterBatch, MFParameterBatch],
    labels: Sequence[str] = DEFAULT_LABELS,
    loads: Sequence[float] | None = None,
) -> bytes:
    """Pure-slip F_y(α), F_x(κ), M_z(α) of both tires (γ = 0, ISO-W), one panel each.

    Line style per tire, colour per load; ``loads`` default to FNOMIN and
    0.5 FNOMIN of the reference tire (the loads of
    :func:`analysis.validation.compare.tire_curve_distance`). A ``(front, rear)`` pair
    as ``found`` (a per-axle design) draws both found tires.
    """
    loads = curve_loads(reference) if loads is None else tuple(loads)
    curves = {labels[0]: pure_curves(reference, loads)}
    if isinstance(found, tuple):
        for axle, tire in zip(("front", "rear"), found, strict=True):
            curves[f"{labels[1]} ({axle})"] = pure_curves(tire, loads)
    else:
        curves[labels[1]] = pure_curves(found, loads)
    fig, axes = _new_figure(1, 3, (13.0, 4.4))
    axes = axes[0]
    for (label, c), ls in zip(curves.items(), ("-", "--", ":"), strict=False):
        for j, fz in enumerate(c.loads):
            kw = {"color": f"C{j}", "ls": ls, "lw": 1.4, "label": f"{label}, Fz = {fz:.0f} N"}
            axes[0].plot(np.rad2deg(c.alpha), c.Fy[j], **kw)
            axes[1].plot(c.kappa, c.Fx[j], **kw)
            axes[2].plot(np.rad2deg(c.alpha), c.Mz[j], **kw)
    names = (
        ("slip angle α [deg]", "lateral force F_y [N]"),
        ("slip ratio κ [-]", "longitudinal force F_x [N]"),
        ("slip angle α [deg]", "aligning torque M_z [N m]"),
    )
    for ax, (xl, yl) in zip(axes, names, strict=True):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
    axes[0].legend(fontsize=7)
    fig.suptitle("Pure-slip characteristics (ISO-W, γ = 0, p = INFLPRES, V_x = LONGVL)")
    return figure_png(fig)
