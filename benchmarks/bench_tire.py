"""Speed of the batched Magic Formula evaluation (a script, not a test).

Measures, in one run on this machine:

1. **batched**: combined-slip evaluation of 120 different tires x 4 wheels
   (480 operating points, every tire its own parameter set) in ONE call of
   :func:`sim.tire.magic_formula.evaluate` -> microseconds per tire-wheel;
2. **loop baseline**: the same 480 evaluations, one call per tire-wheel in a
   Python loop (the way a one-parameter-set-per-call tool such as MFeval is
   used) -> microseconds per tire-wheel, and the ratio loop / batched;
3. one tire at 48,000 points (per point), for comparison with MFeval's figure;
4. the CV -> MF translation of one GA generation (120 random CV vectors, all
   CVs of the catalogue, default bounds) and the MF -> CV read-back;
5. the translation's cost per batch of 1, 60 and 120 tires for bench_scale's job (3 lateral
   CVs): a fixed cost per batch makes two batches of 60 dearer than one of 120 and eats into
   the 1 -> 2 process speed-up (issue #6). 2026-12-13, this machine, three runs interleaved
   with a worktree of the commit before the root-finder changes (da579c9), the best case of
   each: before 91 / 292 / 360 ms, after 55 / 145 / 220 ms (the other runs: 137-156 /
   336-344 / 473-527 before, 83-92 / 183-200 / 303-306 after; the machine was noisy).

Each figure is the best of several repetitions (the minimum is the least
disturbed by other load on the machine). Run: ``make bench`` or
``.venv/bin/python benchmarks/bench_tire.py [--threads N]``.
Targets (issue #2): batched <= 2 us per tire-wheel, ratio >= 50.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numba
import numpy as np

from sim.tire.cv_catalogue import cv_names, default_bounds
from sim.tire.cv_translate import cv_to_mf, mf_to_cv
from sim.tire.magic_formula import evaluate
from sim.tire.tir_io import read_tir

TIRE = (
    Path(__file__).resolve().parents[1].parent
    / "shared"
    / "tires"
    / ("MagicFormula61_Paramerters.tir")
)
N_TIRES, N_WHEELS = 120, 4
PERTURBED = (
    "PKY1",
    "PKY2",
    "PDY1",
    "PDY2",
    "PEY1",
    "PCY1",
    "PKX1",
    "PDX1",
    "PEX1",
    "QDZ1",
    "QBZ1",
    "RBX1",
    "RBY1",
)


def best_time(fn, repeat: int, number: int) -> float:
    """Minimum over ``repeat`` runs of the mean time of ``number`` calls [s]."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    args = ap.parse_args()
    if args.threads:
        numba.set_num_threads(args.threads)

    rng = np.random.default_rng(2026)
    base = read_tir(TIRE).to_batch()
    tires = base.tile(N_TIRES).replace(
        **{k: base[k][0] * rng.uniform(0.85, 1.15, N_TIRES) for k in PERTURBED}
    )
    wheels = tires.repeat(N_WHEELS)  # 480 parameter sets: tire i on its 4 wheels
    n = N_TIRES * N_WHEELS
    fz = rng.uniform(2500.0, 9000.0, n)
    kappa = rng.uniform(-0.15, 0.15, n)
    alpha = rng.uniform(-0.15, 0.15, n)
    gamma = rng.uniform(-0.04, 0.04, n)
    vx = np.full(n, 27.8)

    def batched():
        evaluate(wheels, fz, kappa, alpha, gamma, vx, extras=False)

    singles = [wheels.take([i]) for i in range(n)]
    inputs = [
        (fz[i : i + 1], kappa[i : i + 1], alpha[i : i + 1], gamma[i : i + 1], vx[i : i + 1])
        for i in range(n)
    ]

    def loop():
        for p, x in zip(singles, inputs, strict=True):
            evaluate(p, *x, extras=False)

    batched()
    loop()  # compile / warm caches
    t_batch = best_time(batched, repeat=7, number=50)
    t_loop = best_time(loop, repeat=5, number=1)

    one = base
    big = 48_000
    a = np.deg2rad(np.linspace(-15, 15, big))[None, :]
    k = np.tile(np.linspace(-0.3, 0.3, 40), big // 40)[None, :]

    def sweep():
        evaluate(one, 6752.0, k, a, 0.01, 16.6, extras=False)

    sweep()
    t_sweep = best_time(sweep, repeat=5, number=3)

    us_batch = t_batch / n * 1e6
    us_loop = t_loop / n * 1e6
    print(f"numba threads: {numba.get_num_threads()}")
    print(
        f"batched  {N_TIRES} tires x {N_WHEELS} wheels, one call: {t_batch * 1e3:8.3f} ms "
        f"= {us_batch:6.3f} us per tire-wheel   (target <= 2 us)"
    )
    print(
        f"loop     one call per tire-wheel:          {t_loop * 1e3:8.3f} ms "
        f"= {us_loop:6.3f} us per tire-wheel"
    )
    print(f"ratio    loop / batched: {t_loop / t_batch:7.1f}x   (target >= 50x)")
    print(
        f"one tire, {big} combined-slip points: {t_sweep * 1e3:8.3f} ms "
        f"= {t_sweep / big * 1e6:6.3f} us per point"
    )
    t_extras = best_time(lambda: evaluate(wheels, fz, kappa, alpha, gamma, vx), 5, 20)
    print(
        f"with extras (Re, rho, Rl, contact patch, relaxation): {t_extras / n * 1e6:6.3f} "
        "us per tire-wheel"
    )

    names = cv_names(base.version)
    lb, ub = default_bounds(names)
    cvs = lb + (ub - lb) * rng.random((N_TIRES, len(names)))
    result = cv_to_mf(cvs, base, names)
    t_cv = best_time(lambda: cv_to_mf(cvs, base, names), repeat=3, number=1)
    t_back = best_time(lambda: mf_to_cv(result.params, names), repeat=3, number=1)
    print(
        f"cv_to_mf {N_TIRES} individuals x {len(names)} CVs: {t_cv * 1e3:8.1f} ms "
        f"({result.feasible.mean():.0%} feasible); mf_to_cv: {t_back * 1e3:6.1f} ms"
    )
    # the fixed cost per batch (bench_scale's job: 3 lateral CVs on the MF 6.2 sample)
    base62 = read_tir(TIRE.with_name("MagicFormula62_Paramerters.tir")).to_batch()
    few = ["ky_nom", "mu_y_nom", "alpha_peak_norm"]
    lo, hi = default_bounds(few)
    x = lo + (hi - lo) * rng.random((N_TIRES, len(few)))
    times = {b: best_time(lambda b=b: cv_to_mf(x[:b], base62, few), repeat=5, number=1)
             for b in (1, 60, N_TIRES)}  # fmt: skip
    print("cv_to_mf of 3 lateral CVs (bench_scale's job) per batch: "
          + ", ".join(f"{b}: {t * 1e3:.0f} ms" for b, t in times.items())
          + f"; two batches of 60 / one of {N_TIRES}: "
          f"{2 * times[60] / times[N_TIRES]:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
