"""Pure-slip characteristic curves of tires, as arrays and as plots.

Fy(alpha), Mz(alpha) and Fx(kappa) at chosen loads, gamma = 0, p = INFLPRES,
Vx = LONGVL (ISO-W axes; the plots show slip angles in degrees, labelled).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch

ALPHA_DEG = np.linspace(-15.0, 15.0, 121)
KAPPA = np.linspace(-0.5, 0.5, 101)


@dataclass(frozen=True)
class PureCurves:
    """Curves of one tire: arrays of shape (n_loads, n_points)."""

    loads: np.ndarray  # [N]
    alpha: np.ndarray  # [rad]
    kappa: np.ndarray  # [-]
    Fy: np.ndarray  # [N] vs alpha
    Mz: np.ndarray  # [N m] vs alpha
    Fx: np.ndarray  # [N] vs kappa


def pure_curves(
    tire: MFParameterBatch,
    loads: Sequence[float],
    alpha_deg: np.ndarray = ALPHA_DEG,
    kappa: np.ndarray = KAPPA,
) -> PureCurves:
    """Evaluate the pure-slip curves of a one-tire batch at each load (one call per curve)."""
    if tire.size != 1:
        raise ValueError("pure_curves takes a batch of one tire")
    loads = np.asarray(loads, dtype=float)
    rows = tire.tile(len(loads))
    alpha = np.deg2rad(alpha_deg)
    v = tire["LONGVL"][0]
    lat = evaluate(rows, loads[:, None], 0.0, alpha[None, :], 0.0, v, extras=False)
    lon = evaluate(rows, loads[:, None], kappa[None, :], 0.0, 0.0, v, extras=False)
    return PureCurves(loads, alpha, kappa, lat.Fy, lat.Mz, lon.Fx)


def plot_pure_curves(curves: Mapping[str, PureCurves], path: Path, title: str = "") -> Path:
    """Three panels Fy(alpha), Fx(kappa), Mz(alpha); one line style per tire, colour per load."""
    # deferred: start-up: matplotlib loads only when a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    styles = ["-", "--", ":", "-."]
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    for (label, c), ls in zip(curves.items(), styles, strict=False):
        for j, fz in enumerate(c.loads):
            kw = dict(color=colours[j % len(colours)], ls=ls, label=f"{label}, Fz = {fz:.0f} N")
            axes[0].plot(np.rad2deg(c.alpha), c.Fy[j], **kw)
            axes[1].plot(c.kappa, c.Fx[j], **kw)
            axes[2].plot(np.rad2deg(c.alpha), c.Mz[j], **kw)
    labels = [
        ("slip angle α [deg]", "lateral force Fy [N]"),
        ("slip ratio κ [-]", "longitudinal force Fx [N]"),
        ("slip angle α [deg]", "aligning torque Mz [N m]"),
    ]
    for ax, (xl, yl) in zip(axes, labels, strict=True):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
    axes[0].legend(fontsize=7)
    fig.suptitle(title or "Pure-slip characteristics (ISO-W, γ = 0)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
