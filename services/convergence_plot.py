"""Convergence plot of a job: best and median Err per generation, population size."""

from __future__ import annotations

from pathlib import Path


def phase_changes(generations: list[dict]) -> list[tuple[int, str]]:
    """``(number, label)`` of each generation that begins a phase or a least-squares start
    (composite strategies: ``phase``/``lsq_start`` of the rows; none for the others)."""
    out, last = [], (None, None)
    for x in generations:
        key = (x.get("phase"), x.get("lsq_start"))
        if key[0] is not None and key != last:
            out.append((x["number"], key[0] if key[1] is None else f"lsq start {key[1]}"))
        last = key
    return out


def _mark_phases(ax, generations: list[dict]) -> None:
    for number, label in phase_changes(generations):
        ax.axvline(number - 0.5, color="tab:purple", lw=0.8, alpha=0.6)
        ax.annotate(label, (number - 0.5, 1.0), xycoords=("data", "axes fraction"),
                    rotation=90, va="top", ha="right", fontsize=7, color="tab:purple")  # fmt: skip


def write_convergence_plot(generations: list[dict], path: Path, title: str = "") -> Path:
    """PNG of ``[{number, best_error, median_error, size}]``: Err [%] (log) and population;
    a composite strategy's phases and least-squares starts as labelled vertical lines."""
    # deferred: start-up: matplotlib loads only when a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = [x["number"] for x in generations]
    best_so_far, run = [], float("inf")
    for x in generations:
        run = min(run, x["best_error"])
        best_so_far.append(run)
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.semilogy(g, best_so_far, "-o", ms=3, label="best so far")
    ax.semilogy(g, [x["best_error"] for x in generations], ".", label="best of generation")
    ax.semilogy(g, [x["median_error"] for x in generations], "--", label="median of generation")
    ax.axhline(1.0, color="grey", lw=0.8, ls=":", label="Err = 1 %")
    _mark_phases(ax, generations)
    ax.set_xlabel("generation")
    ax.set_ylabel("Err [%]")
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.step(g, [x["size"] for x in generations], where="mid", color="tab:green", alpha=0.5)
    ax2.set_ylim(0, 1.15 * max(x["size"] for x in generations))
    ax2.set_ylabel("population", color="tab:green")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title or "convergence")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
