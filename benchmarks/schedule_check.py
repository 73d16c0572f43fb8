"""What the step schedules cost in accuracy: every scheduled maneuver's OMC with its default
schedule, with uniform steps ``dt_s`` and against a converged reference (a script).

For each maneuver with a step schedule (step steer, single sine, frequency response; ADR 0022)
three runs per tire set, all through :func:`sim.evaluation.evaluate` on the default car:

* **schedule**: the default settings (``dt_s`` in the transient, ``coarse_dt_s`` elsewhere);
* **uniform**: ``coarse_dt_s = None`` (``dt_s`` throughout: the values before the schedule);
* **reference**: uniform steps ``dt_s / REF_DIVISOR`` (converged: the convergence study's
  errors fall as s^2-s^3, so 1/8 of the step is 50-500x more accurate than the default).

Per OMC it reports the largest relative change schedule vs uniform (issue #25: ≤ 0.1 %) and
the largest relative error of each against the reference, over two tire sets fixed before
any measurement:

* **fit**: the three shared passenger-car samples (MF 5.2, 6.1, 6.2) and 48 tires of
  ``bench_sim.tire_batch`` (the MF 6.1 sample with ±10 % scalings of K_y, μ_y, K_x, μ_x;
  seeds 3 and 11) — the cases the defaults were chosen on;
* **held-out**: 48 tires, each of the three samples with ±25 % scalings of the same four
  factors (seed 2026), and a second such set (seed 2027) drawn after the first had been
  looked at once (the frequency response's ``coarse_below_hz`` went from 0.5 to 0.4 Hz on
  it: ADR 0022).
* **corpus**: the real tires of issue 12's corpus (``corpus/split.json``, split fixed before
  any tuning), its tuning part and its held-out part separately, each tire on the default car.

Run: ``.venv/bin/python benchmarks/schedule_check.py [--maneuvers frequency_response ...]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "benchmarks"))

from bench_sim import tire_batch  # noqa: E402

from sim.evaluation import evaluate  # noqa: E402
from sim.maneuvers.catalogue import MANEUVERS, ScheduledManeuver  # noqa: E402
from sim.tire.tir_io import read_tir  # noqa: E402

TIRES = REPO.parent / "shared" / "tires"
SAMPLES = ("MagicFormula52_Paramerters.tir", "MagicFormula61_Paramerters.tir",
           "MagicFormula62_Paramerters.tir")  # fmt: skip
REF_DIVISOR = 8
LIMIT = 1e-3  #: issue #25: every OMC within 0.1 % of the uniform-step values


def fit_sets() -> list:
    """The tire sets the schedule defaults were chosen on."""
    sets = [read_tir(TIRES / f).to_batch() for f in SAMPLES]
    return [*sets, tire_batch(24, seed=3), tire_batch(24, seed=11)]


def held_out_sets(n_per_sample: int = 16, seed: int = 2026) -> list:
    """Tires never used to choose a default: each sample with ±25 % scalings."""
    rng = np.random.default_rng(seed)
    out = []
    for f in SAMPLES:
        base = read_tir(TIRES / f).to_batch().tile(n_per_sample)
        scale = {k: rng.uniform(0.75, 1.25, n_per_sample) for k in ("LKY", "LMUY", "LKX", "LMUX")}
        out.append(base.replace(**{k: base[k] * v for k, v in scale.items()}))
    return out


def corpus_sets(part: str) -> list:
    """The tires of one part (``tuning`` or ``held-out``) of issue 12's corpus, one set each."""
    split = json.loads((REPO / "corpus" / "split.json").read_text(encoding="utf-8"))
    return [read_tir(REPO / t["file"]).to_batch() for t in split["tires"] if t["part"] == part]


def omc(tires, settings, dt_scale: float = 1.0) -> tuple[tuple[str, ...], np.ndarray]:
    ev = evaluate(tires, maneuvers=[settings], dt_scale=dt_scale)
    return ev.names, ev.omc


def rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest |a - b| / |b| per column over the rows present in both (NaN if none)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.abs(a - b) / np.abs(b)
    r = np.where(np.isfinite(r), r, -1.0)
    worst = r.max(axis=0)
    return np.where(worst < 0, np.nan, worst)


def check(name: str, sets: list) -> tuple[tuple[str, ...], dict[str, np.ndarray], dict]:
    cls = MANEUVERS[name]
    default, uniform = cls(), cls(coarse_dt_s=None)
    steps = {"schedule": int(default.schedule().size), "uniform": int(uniform.schedule().size)}
    parts: dict[str, list[np.ndarray]] = {"sched_vs_uniform": [], "sched_vs_ref": [],
                                          "uniform_vs_ref": []}  # fmt: skip
    names: tuple[str, ...] = ()
    for tires in sets:
        names, s = omc(tires, default)
        _, u = omc(tires, uniform)
        _, r = omc(tires, uniform, 1.0 / REF_DIVISOR)
        parts["sched_vs_uniform"].append(rel(s, u))
        parts["sched_vs_ref"].append(rel(s, r))
        parts["uniform_vs_ref"].append(rel(u, r))
    worst = {k: np.fmax.reduce(np.stack(v), axis=0) for k, v in parts.items()}
    return names, worst, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    scheduled = [n for n, c in MANEUVERS.items() if issubclass(c, ScheduledManeuver)]
    parser.add_argument("--maneuvers", nargs="+", default=scheduled, choices=scheduled)
    parser.add_argument("--held-out-seeds", nargs="+", type=int, default=[2026, 2027],
                        help="seeds of the held-out tire sets (2027 was drawn after 2026 had "
                        "been used once, ADR 0022)")  # fmt: skip
    args = parser.parse_args()
    failed = []
    groups = [("fit", fit_sets())]
    groups += [(f"held-out {s}", held_out_sets(seed=s)) for s in args.held_out_seeds]
    groups += [(f"corpus {p}", corpus_sets(p)) for p in ("tuning", "held-out")]
    for label, sets in groups:
        n_tires = sum(int(t.size) for t in sets)
        for name in args.maneuvers:
            t0 = time.perf_counter()
            names, worst, steps = check(name, sets)
            print(
                f"\n{name} ({label}, {n_tires} tires): {steps['schedule']} steps with the "
                f"schedule, {steps['uniform']} uniform ({time.perf_counter() - t0:.0f} s)"
            )
            print(f"  {'OMC':28s} {'sched vs uniform':>17s} {'sched vs ref':>13s} "
                  f"{'uniform vs ref':>15s}")  # fmt: skip
            for j, n in enumerate(names):
                su = worst["sched_vs_uniform"][j]
                flag = "" if not su > LIMIT else "  > 0.1 %"
                if flag:
                    failed.append(f"{name}/{label}/{n}")
                print(f"  {n:28s} {su:16.2e}  {worst['sched_vs_ref'][j]:12.2e}  "
                      f"{worst['uniform_vs_ref'][j]:14.2e}{flag}")  # fmt: skip
    print(
        "\nevery OMC within 0.1 % of the uniform-step value: "
        + ("yes" if not failed else "NO: " + ", ".join(failed))
    )


if __name__ == "__main__":
    main()
