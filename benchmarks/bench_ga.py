"""GA overhead per generation: everything but the fitness evaluation (a script, not a test).

Population 120 held constant (``pop_min = pop0 = 120``), 60 design variables of 16 bits,
4-point crossover, per-variable bit-flip mutation: the time of ``ask()`` + ``tell()`` per
generation (encoding, pairing, crossover, mutation, decoding, elitist survival with duplicate
removal, schedules, stop checks, history), and of one JSON save + restore of the whole state.
The fitness (a sphere) is computed outside the timed region. Target (issue #4): ≤ 5 ms.

Run: ``.venv/bin/python benchmarks/bench_ga.py [--generations 200]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ga import DesignSpace, make_optimizer, optimizer_from_json


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=200)
    parser.add_argument("--dim", type=int, default=60)
    parser.add_argument("--pop", type=int, default=120)
    args = parser.parse_args()
    d = args.dim
    space = DesignSpace.from_bounds([f"cv{i}" for i in range(d)], np.zeros(d), np.ones(d))
    settings = {"pop0": args.pop, "pop_min": args.pop, "max_generations": args.generations + 1,
                "target_error": 0.0, "derivative_tol": 0.0}  # fmt: skip
    opt = make_optimizer("ga", space, settings=settings, seed=0)
    opt.tell(fitness=(opt.ask() ** 2).sum(axis=1))
    spent = []
    for _ in range(args.generations):
        t0 = time.perf_counter()
        x = opt.ask()
        t1 = time.perf_counter()
        f = (x**2).sum(axis=1)
        t2 = time.perf_counter()
        opt.tell(fitness=f)
        t3 = time.perf_counter()
        spent.append((t1 - t0) + (t3 - t2))
    t0 = time.perf_counter()
    optimizer_from_json(opt.to_json())
    io = time.perf_counter() - t0
    ms = np.array(spent) * 1e3
    print(f"GA overhead per generation (pop {args.pop}, {d} variables x 16 bits): median "
          f"{np.median(ms):.2f} ms, 95th percentile {np.percentile(ms, 95):.2f} ms "
          f"(target <= 5 ms); JSON save + restore of the state: {io * 1e3:.1f} ms")  # fmt: skip


if __name__ == "__main__":
    main()
