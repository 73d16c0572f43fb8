"""Scaling of the service: evaluations per second with 1 and 2 worker processes, and the
service's own overhead per generation and per batch (a script, not a test).

What runs
---------
One real job per configuration, through the real :class:`services.coordinator.Coordinator`
loop (``run_forever`` in a thread of this process, as ``tireopt serve``/``coordinator`` run
it): GA, population 120 held constant (``pop0 = pop_min = 120``), stop criteria disabled
except ``max_generations``, maneuvers **ramp steer + step steer** (``--maneuvers default``:
the whole default set), three design variables, targets from the MF 6.1 sample tire, base tire
the MF 6.2 sample. Configurations:

* ``local`` × P — :class:`services.executors.LocalExecutor` (P spawned processes), SQLite file
  (the embedded default), the coordinator storing the results;
* ``celery`` × P — P ``tireopt worker -c 1`` subprocesses against a ``redis-server`` on a free
  port (:class:`tests.infra.redis_server.RedisServer`) and a throw-away PostgreSQL cluster
  (:class:`tests.infra.postgres_server.PostgresServer`), the workers storing the results.

Before timing, the numba on-disk cache is warmed in a spawned process with the workers'
environment (one thread), and generation 0 of every job is not timed (worker start-up, the
first load of the kernels in each process, the executor's first worker inspection).

How it measures (from the database rows the service writes; one machine, one clock)
-----------------------------------------------------------------------------------
* wall of generation g = ``evaluated_at(g) - evaluated_at(g-1)``: dispatch, queue, evaluation,
  storing, the coordinator noticing, and the GA tell/ask — everything;
* simulation time of g = Σ ``individuals.eval_s`` (``eval_s`` is the batch's
  ``sim.evaluate`` time divided by its size, so the sum is the sum of the batch times);
* **evaluations/s** = individuals of the timed generations / their summed wall time;
  **speed-up** = evaluations/s with 2 processes / with 1 (target ≥ 1.8×);
* **generation overhead** = Σ (wall − simulation time / P) / Σ (simulation time / P): what
  a generation costs over perfectly parallel simulation, split into **imbalance** (the
  longest batch − simulation time / P: the batches' unequal simulation times) and
  **service** (wall − the longest batch: dispatch, queue, DB, the coordinator noticing the
  last result, the GA tell/ask transaction) — the service part is the target (≤ 5 %);
* **batch overhead** = Σ (latency − eval_s) / Σ eval_s over the batches, latency = the
  batch's ``finished_at`` (all rows of a batch share it) − its generation's ``created_at``
  (the coordinator dispatches in the same pass): queue + DB per batch (target ≤ 5 %);
  "noticing + tell" = wall − the last batch's latency; a *stall* is a batch that waited
  > 0.5 s beyond its simulation;
* **sim x** = the speed-up of the simulation alone in the same pair of runs (critical-path
  simulation time, 1 process / 2 processes): what the CPUs allowed.

``--repeat N`` interleaves N rounds (local ×1, ×2, celery ×1, ×2, then again); the verdicts
are medians over the rounds, the speed-up per round (2-process run over the 1-process run
just before it). Before each run the script waits for an idle machine (other processes'
load is measured too; the CPU column is the busy fraction of all CPUs during the run).
With 2 cores, the 2 simulating processes share the CPUs with the coordinator thread, the
idle Celery main processes, Redis and PostgreSQL; the numbers are what this machine does.

Results
-------
This machine: 2 vCPUs (AMD EPYC, KVM), Debian, Python 3.11; ramp + step, population 120,
8 generations (7 timed, 840 evaluations per run), 3 rounds, idle machine. Commands::

    .venv/bin/python benchmarks/bench_scale.py --generations 8 --repeat 3
    .venv/bin/python benchmarks/bench_scale.py --generations 8 --repeat 3 \\
        --executors celery --pin-worker-threads [--poll-s 0.05]

(medians over the rounds; ``--report FILE`` prints a ``--json`` file again)::

    configuration                 evals/s  speed-up 1->2     sim alone 1->2    service %   batch %
                                  x1 / x2  median (rounds)   median (rounds)   x1 / x2     x1 / x2
    first measurement (before the fixes below):
    local (SQLite)                36 / 66  1.79 (1.69-1.90)  1.81 (1.71-1.89)  2.5 / 3.4   0.8 / 1.5
    celery, numba on 2 threads    47 / 52  1.11 (0.98-1.26)  1.11 (1.00-1.29)  16 / 18     10 / 11
    after the fixes (same command, later the same day):
    local (SQLite)                36 / 56  1.53 (1.52-1.54)  1.55 (1.54-1.56)  2.0 / 3.3   0.7 / 1.5
    celery (PostgreSQL, Redis)    36 / 62  1.72 (1.33-1.77)  1.78 (1.36-1.80)  3.8 / 6.5   1.9 / 3.9
    local again (--repeat 2)      35 / 63  1.79 (1.73-1.84)  1.80 (1.74-1.86)  2.1 / 3.1   0.8 / 1.4
    after the cheaper CV -> MF translation (2026-12-13, --repeat 3, local only):
    local (SQLite)                36 / 58  1.64 (1.60-1.83)  1.65 (1.61-1.88)  2.1 / 3.5   0.8 / 1.6
    short rounds, --generations 4 --repeat 9 --executors local (3 timed generations a run):
    local (SQLite)                37 / 70  1.79 (1.54-2.13)  1.84 (1.53-2.15)  2.5 / 4.0   0.9 / 1.8
    after the one-statement lease and insert (the next 9 rounds, same command):
    local (SQLite)                42 / 69  1.73 (1.52-2.02)  1.75 (1.54-2.04)  1.8 / 2.9   0.5 / 1.2
    2026-12-14, --generations 8 --repeat 3, both executors unless noted; first, as it was:
    local (SQLite)                41 / 75  1.85 (1.83-1.88)  1.87 (1.83-1.90)  1.8 / 2.5   0.4 / 0.9
    celery (PostgreSQL, Redis)    41 / 74  1.82 (1.75-1.84)  1.86 (1.79-1.87)  2.9 / 5.2   1.4 / 2.9
    after the serial path's changes (ADR 0008 addendum; celery alone, then both twice):
    celery                        41 / 73  1.78 (1.70-2.01)  1.81 (1.73-2.03)  2.6 / 4.2   1.1 / 2.4
    local (a noisy hour)          40 / 67  1.72 (1.66-1.82)  1.76 (1.67-1.83)  1.3 / 2.1   0.5 / 1.0
    celery (the same hour)        39 / 68  1.71 (1.62-1.85)  1.74 (1.65-1.88)  2.7 / 4.3   1.4 / 2.6
    local (quiet again)           41 / 75  1.86 (1.79-1.94)  1.87 (1.81-1.98)  1.2 / 2.1   0.4 / 0.9
    celery (quiet again)          40 / 75  1.85 (1.74-1.87)  1.88 (1.78-1.91)  2.2 / 4.1   1.1 / 2.4

Findings:

* **2026-12-14: the service's part is within its target; the speed-up follows the machine.**
  Over the five 3-round series above the medians are 1.71-1.86x, and in each the speed-up
  tracks the simulation alone within 0.02-0.05x. In the noisy hour two concurrent
  simulations were up to 40 % slower than one alone outside the service too (two halves of one
  generation run by hand in two processes, ``sim.evaluate`` only), and the quiet series
  before and after it met 1.8x in the median. What the service controls fell: its share of
  a Celery generation at x2 went 5.2 -> 4.1-4.3 % (claim 8.9 -> 6.0 ms, store 15.5 -> 10.5
  ms, an idle coordinator pass 10.3 -> 2.0 ms on PostgreSQL: ``benchmarks/bench_db_path.py``),
  and the benchmark process itself (coordinator thread included) 0.06-0.12 -> 0.03-0.06 of a
  CPU while batches run (``/proc`` samples). This script polls the job status once a second
  by one column (it was four times a second, reading the whole row).

* **Round to round the machine itself changes speed.** In the 18 short rounds above, one
  process simulated an individual in 22.6-30.9 ms; two processes in the run right after took
  0.90-1.28 times as long per individual (median 1.08). The speed-up follows that ratio
  (1.52 where it was 1.21, 2.13 where it was 0.90), not the service, whose share of a
  generation is 1.8 / 2.9 % and of a batch 0.5 / 1.2 % (x1 / x2). Median over all 18 rounds:
  about 1.77x. Measured by ``poll_s`` (interleaved): 2.15x and 1.60x at 0.2 s, 1.83x and 1.73x
  at 2.0 s, i.e. no effect beyond the noise (an idle coordinator pass costs 6.7 ms of CPU).
* The coordinator's serial path per generation (store the last batch, tell/ask and insert
  the next generation, lease and submit) was 62 ms at population 120: leasing a generation's
  rows is now one UPDATE and inserting them one executemany (dispatch 15 -> 5 ms, tell/ask
  35 -> 28 ms), which took the x2 service share from 4.0 to 2.9 %.

* **The speed-up follows the simulation alone**, which scales only 1.5-2.1× on this 2-vCPU VM,
  varying from run to run: two concurrent simulations are each 10-25 % slower (the batch
  arrays stream through memory; a pure floating-point numba kernel and pure Python both scale
  2.0× here). The ≥ 1.8× target is met in some rounds and missed by the medians, not by the
  service: service time is 2-7 % of a generation.
* **Per-batch overhead (queue + DB)** is 0.7-1.5 % (local) and 1.9-3.9 % (Celery) of the
  evaluation time at population 120: within the ≤ 5 % target.
* Fixed after the first measurement: (1) ``tireopt worker`` set ``NUMBA_NUM_THREADS=1`` after
  numba was imported by the CLI, so each pool process ran on 2 threads and two workers
  oversubscribed the cores — the pool processes now call ``numba.set_num_threads(1)`` at
  ``worker_process_init``; (2) ``CeleryExecutor.slots`` inspected the workers inside the
  dispatch (a 1 s stall every 15 s) — it is now refreshed by a background thread; (3) the
  coordinator slept ``poll_s`` between passes — workers now announce stored batches on a Redis
  channel and the coordinator wakes at once (``CeleryExecutor.wait``).
* The imbalance of the two 60-individual batches adds 2-8 % per generation on top. Finer
  batches do not buy it back: with ``TIREOPT_BATCHES_PER_WORKER=2`` (four batches of 30 per
  generation, handed to whichever process is free) two series of 4 rounds gave medians of
  1.78x and 1.71x (x2: 73 and 70 evaluations/s) against 1.84x, 1.66x and 1.78x (75, 69, 76/s)
  for the default in the series interleaved with them (2026-12-13, ``--generations 4
  --repeat 4 --executors local``). Each batch's fixed cost (the translation's base CVs, the
  pool round trip) eats what the balance saves, so the default stays 1.
* The CV -> MF translation had a fixed cost per batch that made a batch of 120 cheaper than
  two of 60 (0.09 s for 1 tire, 0.26 s for 60, 0.36 s for 120): its root finders iterated
  to round-off through central-difference noise, ``solve_phi`` could wander off its root at
  round-off level, and the trail fixed point always ran 6 passes. Now 0.05 / 0.15 / 0.23 s
  (``sim/tire/shape.py``, ``sim/tire/cv_aligning.py``). The speed-up did not move with it:
  the single-process runs alone vary by 20 % between rounds (21-26 s for the same 840
  evaluations), and with both vCPUs busy each simulation is 0-18 % slower than alone.

Run: ``.venv/bin/python benchmarks/bench_scale.py [--generations 6] [--repeat 1]
[--procs 1,2] [--executors local,celery] [--maneuvers ramp_step|default] [--poll-s S]
[--pin-worker-threads] [--json out.json] [--report out.json]``.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

TIRES = REPO.parent / "shared" / "tires"
BASE_TIR = TIRES / "MagicFormula62_Paramerters.tir"
TARGET_TIR = TIRES / "MagicFormula61_Paramerters.tir"
_SCRIPT = Path(sys.executable).with_name("tireopt")
TIREOPT = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "cli.main"]
#: Seconds a job may take before the benchmark gives up on it.
JOB_TIMEOUT_S = 1800.0
#: Required figures (the issue's targets).
TARGET_SPEEDUP = 1.8
TARGET_OVERHEAD = 0.05
#: A batch whose latency − eval_s exceeds this waited for something (a stall).
STALL_S = 0.5


def job_spec(population: int, generations: int, maneuvers: str) -> dict:
    """The benchmark job: GA of constant ``population`` for exactly ``generations``."""
    if maneuvers == "default":
        from sim.maneuvers.catalogue import DEFAULT_MANEUVERS

        names = list(DEFAULT_MANEUVERS)
    else:
        names = ["ramp_steer", "step_steer"]
    return {
        "name": f"bench_scale pop {population}",
        "base_tire": {"tir": BASE_TIR.read_text(encoding="utf-8")},
        "maneuvers": [{"name": n} for n in names],
        "targets_from_tire": {"tire": {"tir": TARGET_TIR.read_text(encoding="utf-8")}},
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}, {"cv": "alpha_peak_norm"}],
        "optimizer": {
            "strategy": "ga",
            "settings": {
                "pop0": population,
                "pop_min": population,
                "max_generations": generations,
                "target_error": 0.0,
                "derivative_tol": 0.0,
            },
        },
        "seed": 7,
    }


# ---------------------------------------------------------------------- warm-up
def _warm_in_worker_env(spec: dict) -> None:
    """Evaluate a few individuals as a worker process does (fills the numba cache)."""
    from services.executors.process_setup import limit_threads

    limit_threads(1)
    import numpy as np

    from services.evaluation import BatchRequest, evaluate_batch
    from services.spec import JobSpec, resolve_spec

    ctx = resolve_spec(JobSpec.model_validate(spec), lambda _id: None)
    lb, ub = np.asarray(ctx["lb"]), np.asarray(ctx["ub"])
    x = lb + np.random.default_rng(0).random((4, len(lb))) * (ub - lb)
    res = evaluate_batch(BatchRequest("warm", 0, [0, 1, 2, 3], x.tolist(), ctx))
    if res.error is not None:
        raise RuntimeError(f"warm-up evaluation failed: {res.error}")


def warm_numba_cache(spec: dict) -> float:
    """Run :func:`_warm_in_worker_env` in a spawned process; return its seconds."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    proc = mp.get_context("spawn").Process(target=_warm_in_worker_env, args=(spec,))
    proc.start()
    proc.join(timeout=900)
    if proc.exitcode != 0:
        raise SystemExit(f"numba warm-up failed (exit {proc.exitcode})")
    return time.perf_counter() - t0


# ---------------------------------------------------------------------- machine load
def cpu_jiffies() -> tuple[int, int]:
    """(busy, total) jiffies of all CPUs since boot (``/proc/stat``; (0, 0) elsewhere)."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return 0, 0
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    total = sum(fields[:8])  # without guest time (already in user)
    return total - idle, total


def busy_fraction(start: tuple[int, int], end: tuple[int, int]) -> float:
    total = end[1] - start[1]
    return (end[0] - start[0]) / total if total > 0 else float("nan")


def wait_quiet(
    max_wait_s: float, threshold: float = 0.15, sample_s: float = 2.0, samples: int = 3
) -> float:
    """Wait until the machine's CPUs were less than ``threshold`` busy in ``samples``
    consecutive ``sample_s`` windows (a benchmark on a shared machine measures the other
    processes too); at most ``max_wait_s``. Returns the last busy fraction."""
    deadline = time.monotonic() + max_wait_s
    quiet = 0
    while True:
        a = cpu_jiffies()
        time.sleep(sample_s)
        busy = busy_fraction(a, cpu_jiffies())
        quiet = quiet + 1 if not busy >= threshold else 0  # NaN (no /proc/stat): quiet
        if quiet >= samples:
            return busy
        if time.monotonic() > deadline:
            print(f"  machine still {100 * busy:.0f} % busy after {max_wait_s:g} s; measuring "
                  "anyway (see the CPU busy column)", flush=True)  # fmt: skip
            return busy
        if quiet == 0:
            print(f"  machine {100 * busy:.0f} % busy (other processes); waiting ...", flush=True)


# ---------------------------------------------------------------------- one job
@dataclass
class Generation:
    number: int
    size: int
    wall_s: float
    sim_s: float
    batches: list[tuple[int, float, float]]  #: (individuals, eval_s, latency_s) per batch


@dataclass
class Run:
    """The measurements of one configuration."""

    executor: str
    procs: int
    round: int = 1
    generations: list[Generation] = field(default_factory=list)
    #: Busy fraction of all CPUs of the machine during the job (/proc/stat), any process.
    cpu_busy: float = float("nan")

    @property
    def evaluations(self) -> int:
        return sum(g.size for g in self.generations)

    @property
    def wall_s(self) -> float:
        return sum(g.wall_s for g in self.generations)

    @property
    def sim_s(self) -> float:
        return sum(g.sim_s for g in self.generations)

    @property
    def evals_per_s(self) -> float:
        return self.evaluations / self.wall_s

    @property
    def generation_overhead(self) -> float:
        """Σ (wall − sim/P) / Σ (sim/P)."""
        ideal = self.sim_s / self.procs
        return (self.wall_s - ideal) / ideal

    def _critical_sim_s(self, g: Generation) -> float:
        """Simulation time on the generation's critical path: its longest batch when every
        batch had a process of its own (``batches_per_worker`` 1), else the even share."""
        if len(g.batches) <= self.procs:
            return max(ev for _, ev, _ in g.batches)
        return g.sim_s / self.procs

    @property
    def imbalance(self) -> float:
        """Σ (longest batch − sim/P) / Σ (sim/P): the part of the generation overhead that is
        the batches' unequal simulation times, not the service."""
        ideal = self.sim_s / self.procs
        return sum(self._critical_sim_s(g) - g.sim_s / self.procs for g in self.generations) / ideal

    @property
    def service_overhead(self) -> float:
        """Σ (wall − longest batch) / Σ (sim/P): dispatch, queue, DB, noticing, tell/ask."""
        ideal = self.sim_s / self.procs
        return sum(g.wall_s - self._critical_sim_s(g) for g in self.generations) / ideal

    @property
    def batch_overhead(self) -> float:
        """Σ (latency − eval_s) / Σ eval_s over all batches."""
        b = [x for g in self.generations for x in g.batches]
        return sum(lat - ev for _, ev, lat in b) / sum(ev for _, ev, _ in b)

    @property
    def batch_overhead_ms(self) -> float:
        """Mean (latency − eval_s) per batch [ms]."""
        b = [x for g in self.generations for x in g.batches]
        return 1e3 * sum(lat - ev for _, ev, lat in b) / len(b)

    @property
    def batch_overhead_median_ms(self) -> float:
        """Median (latency − eval_s) per batch [ms] (robust to a rare stall)."""
        import statistics

        return 1e3 * statistics.median(
            lat - ev for g in self.generations for _, ev, lat in g.batches
        )

    @property
    def stall_s(self) -> float:
        """Σ over generations of the longest (latency − eval_s) of its batches where that
        exceeds :data:`STALL_S` (a stall of the dispatch delays every batch of it)."""
        worst = (max(lat - ev for _, ev, lat in g.batches) for g in self.generations)
        return sum(w for w in worst if w > STALL_S)

    @property
    def notice_tell_ms(self) -> float:
        """Median over generations of wall − the last batch's latency [ms]: the coordinator
        noticing the last result (``poll_s``) plus the tell/ask transaction."""
        import statistics

        return 1e3 * statistics.median(
            g.wall_s - max(lat for _, _, lat in g.batches) for g in self.generations
        )

    @property
    def critical_sim_s(self) -> float:
        """Σ over generations of the simulation time on the critical path."""
        return sum(self._critical_sim_s(g) for g in self.generations)

    def summary(self) -> dict[str, Any]:
        return {
            "executor": self.executor, "procs": self.procs, "round": self.round,
            "timed_generations": len(self.generations), "evaluations": self.evaluations,
            "wall_s": self.wall_s, "sim_s": self.sim_s, "evals_per_s": self.evals_per_s,
            "generation_overhead": self.generation_overhead, "imbalance": self.imbalance,
            "service_overhead": self.service_overhead, "batch_overhead": self.batch_overhead,
            "batch_overhead_ms": self.batch_overhead_ms,
            "batch_overhead_median_ms": self.batch_overhead_median_ms, "cpu_busy": self.cpu_busy,
            "stall_s": self.stall_s, "notice_tell_ms": self.notice_tell_ms,
            "batches_per_generation": [len(g.batches) for g in self.generations],
            "generations": [asdict(g) for g in self.generations],
        }  # fmt: skip


def run_job(url: str, executor, settings, spec: dict, label: str, procs: int, rnd: int = 1) -> Run:
    """Create the job, drive it with a coordinator thread until it ends, measure its rows."""
    from sqlalchemy import select

    from services.coordinator import Coordinator
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.db.models import Generation as GenRow
    from services.db.models import Individual, Job
    from services.jobs import create_job
    from services.security import create_key
    from services.spec import JobSpec
    from services.states import ACTIVE_JOB, JobStatus

    ensure_schema(url)
    db = Database(url)
    with db.transaction() as s:
        create_key(s, "bench")
        job_id = create_job(s, 1, JobSpec.model_validate(spec), settings).id
    coordinator = Coordinator(db, executor, settings)
    thread = threading.Thread(target=coordinator.run_forever, name="coordinator", daemon=True)
    cpu0 = cpu_jiffies()
    thread.start()
    deadline = time.monotonic() + JOB_TIMEOUT_S
    try:
        while True:
            with db.transaction() as s:  # one column: this process shares the CPUs
                status = s.execute(select(Job.status).where(Job.id == job_id)).scalar_one()
            if status not in ACTIVE_JOB:
                break
            if time.monotonic() > deadline:
                raise SystemExit(f"{label}: job still {status} after {JOB_TIMEOUT_S:g} s")
            time.sleep(1.0)
    finally:
        coordinator.stop()
        thread.join(timeout=30)
    cpu = busy_fraction(cpu0, cpu_jiffies())
    if status != JobStatus.COMPLETED:
        with db.transaction() as s:
            msg = s.get(Job, job_id).error_message
        raise SystemExit(f"{label}: job {status}: {msg}")
    with db.transaction() as s:
        gens = list(s.scalars(
            select(GenRow).where(GenRow.job_id == job_id).order_by(GenRow.number)
        ))  # fmt: skip
        inds = list(s.execute(
            select(Individual.generation, Individual.eval_s, Individual.finished_at)
            .where(Individual.job_id == job_id)
        ))  # fmt: skip
    db.dispose()
    by_gen: dict[int, dict[datetime, list[float]]] = defaultdict(lambda: defaultdict(list))
    for gen, eval_s, finished in inds:
        if eval_s is not None and finished is not None:
            by_gen[gen][finished].append(float(eval_s))
    run = Run(label, procs, rnd, cpu_busy=cpu)
    for prev, g in itertools.pairwise(gens):  # generation 0 is the warm-up
        wall = (g.evaluated_at - prev.evaluated_at).total_seconds()
        created = g.created_at
        batches = [
            (len(v), sum(v), (fin - created).total_seconds())
            for fin, v in sorted(by_gen[g.number].items())
        ]
        run.generations.append(
            Generation(g.number, g.size, wall, sum(ev for _, ev, _ in batches), batches)
        )
    return run


# ---------------------------------------------------------------------- executors
def run_local(procs: int, spec: dict, poll_s: float, workdir: Path, rnd: int = 1) -> Run:
    """The job on a :class:`LocalExecutor` of ``procs`` processes and a SQLite file."""
    from services.config import Settings
    from services.executors import LocalExecutor

    url = f"sqlite:///{workdir / f'local{procs}_r{rnd}.db'}"
    settings = Settings(database_url=url, workers=procs, poll_s=poll_s)
    executor = LocalExecutor(procs)
    try:
        return run_job(url, executor, settings, spec, "local", procs, rnd)
    finally:
        executor.close()


class CeleryCluster:
    """Redis + PostgreSQL for the Celery runs, and ``tireopt worker`` subprocesses."""

    def __init__(self, workdir: Path, pin_threads: bool = False) -> None:
        from tests.infra.postgres_server import PostgresServer
        from tests.infra.redis_server import RedisServer

        self.workdir = workdir
        self.pin_threads = pin_threads
        self.redis = RedisServer(directory=workdir / "redis").start()
        self.postgres = PostgresServer().start()
        # the coordinator's CeleryExecutor uses worker.app, configured from the environment
        os.environ["TIREOPT_BROKER_URL"] = self.redis.url
        from services.config import get_settings

        get_settings.cache_clear()
        self.workers: list[subprocess.Popen] = []

    def start_workers(self, n: int, url: str) -> None:
        env = {k: v for k, v in os.environ.items() if not k.startswith("TIREOPT_")}
        env.update(TIREOPT_BROKER_URL=self.redis.url, TIREOPT_DATABASE_URL=url,
                   PYTHONUNBUFFERED="1")  # fmt: skip
        if self.pin_threads:  # the workaround: numba reads it at import, before worker_command
            from services.executors.process_setup import thread_environment

            env.update(thread_environment(1))
        for i in range(n):
            log = (self.workdir / f"worker{len(self.workers)}.log").open("ab")
            self.workers.append(subprocess.Popen(
                [*TIREOPT, "worker", "-c", "1", "--name", f"bench{i}@%h"], cwd=REPO, env=env,
                stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                start_new_session=True,
            ))  # fmt: skip
            log.close()
        from services.executors.celery import live_worker_processes
        from worker.app import app

        deadline = time.monotonic() + 120
        while live_worker_processes(app, 1.0) != n:
            if any(p.poll() is not None for p in self.workers):
                raise SystemExit(f"a worker exited at start-up; see {self.workdir}/worker*.log")
            if time.monotonic() > deadline:
                raise SystemExit(f"{n} workers not up after 120 s; see {self.workdir}")

    def stop_workers(self) -> None:
        for p in self.workers:
            if p.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGTERM)
        for p in self.workers:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)
        self.workers = []

    def close(self) -> None:
        self.stop_workers()
        self.postgres.close()
        self.redis.close()


def run_celery(cluster: CeleryCluster, procs: int, spec: dict, poll_s: float, rnd: int = 1) -> Run:
    """The job on ``procs`` ``tireopt worker -c 1`` processes, Redis and PostgreSQL."""
    from services.config import Settings
    from services.db.migrate import ensure_schema
    from services.executors.celery import CeleryExecutor

    url = cluster.postgres.create_database(f"bench_celery_{procs}_r{rnd}_{os.getpid()}")
    ensure_schema(url)
    settings = Settings(database_url=url, executor="celery", workers=procs, poll_s=poll_s,
                        broker_url=cluster.redis.url)  # fmt: skip
    cluster.start_workers(procs, url)
    executor = CeleryExecutor(procs)
    try:
        return run_job(url, executor, settings, spec, "celery", procs, rnd)
    finally:
        executor.close()
        cluster.stop_workers()


# ---------------------------------------------------------------------- report
def table(runs: list[Run]) -> str:
    """One line per run; overheads in % of the ideal parallel simulation time.

    ``speed-up`` is evaluations/s against the 1-process run of the same executor and round,
    ``sim x`` the same ratio of the simulation alone (critical-path simulation time), i.e.
    what this machine's CPUs allowed in that pair of runs.
    """
    head = (
        f"{'executor':<8} {'rnd':>3} {'P':>2} {'evals':>5} {'wall s':>7} {'evals/s':>7} "
        f"{'speed-up':>8} {'sim x':>5} {'sim s':>6} {'gen ovh':>7} {'imbal.':>6} "
        f"{'service':>7} {'batch':>6} {'ms/batch':>8} {'median':>6} {'CPU':>4}"
    )
    lines = [head, "-" * len(head)]
    one: dict[tuple[str, int], Run] = {}
    for r in runs:
        if r.procs == 1:
            one[(r.executor, r.round)] = r
        base = one.get((r.executor, r.round))
        speed = r.evals_per_s / base.evals_per_s if base else float("nan")
        sim_x = base.critical_sim_s / r.critical_sim_s if base else float("nan")
        lines.append(
            f"{r.executor:<8} {r.round:>3} {r.procs:>2} {r.evaluations:>5} {r.wall_s:>7.2f} "
            f"{r.evals_per_s:>7.2f} {speed:>7.2f}x {sim_x:>4.2f}x {r.sim_s:>6.2f} "
            f"{100 * r.generation_overhead:>6.1f}% {100 * r.imbalance:>5.1f}% "
            f"{100 * r.service_overhead:>6.1f}% {100 * r.batch_overhead:>5.1f}% "
            f"{r.batch_overhead_ms:>8.0f} {r.batch_overhead_median_ms:>6.0f} "
            f"{100 * r.cpu_busy:>3.0f}%"
        )
    return "\n".join(lines)


def _median(values: list[float]) -> float:
    import statistics

    return statistics.median(values)


def verdicts(runs: list[Run], population: int) -> list[str]:
    """The targets, on medians over the rounds.

    Speed-up: per round, 2-process evaluations/s over the 1-process run just before it (the
    two share the machine's state), median and range over the rounds. Overheads: median over
    the rounds of each configuration.
    """
    out = []
    executors = list(dict.fromkeys(r.executor for r in runs))
    for ex in executors:
        rounds = {(r.round, r.procs): r for r in runs if r.executor == ex}
        pairs = [(rounds[(n, 1)], rounds[(n, 2)]) for n, p in rounds if p == 1 and (n, 2) in rounds]
        if not pairs:
            continue
        speed = [b.evals_per_s / a.evals_per_s for a, b in pairs]
        sim_x = [a.critical_sim_s / b.critical_sim_s for a, b in pairs]
        ok = "OK" if _median(speed) >= TARGET_SPEEDUP else "MISSED"
        out.append(
            f"{ex}: speed-up 1 -> 2 processes {_median(speed):.2f}x (rounds {min(speed):.2f}-"
            f"{max(speed):.2f}; target >= {TARGET_SPEEDUP}x) {ok}; the simulation alone scaled "
            f"{_median(sim_x):.2f}x ({min(sim_x):.2f}-{max(sim_x):.2f})"
        )
    for ex in executors:
        for p in sorted({r.procs for r in runs if r.executor == ex}):
            rs = [r for r in runs if r.executor == ex and r.procs == p]
            service = _median([r.service_overhead for r in rs])
            batch = _median([r.batch_overhead for r in rs])
            ok = "OK" if max(service, batch) <= TARGET_OVERHEAD else "MISSED"
            stall = _median([r.stall_s for r in rs])
            out.append(
                f"{ex} x{p}: service overhead (queue + DB + coordinator) {100 * service:.1f} % "
                f"per generation, {100 * batch:.1f} % per batch (median "
                f"{_median([r.batch_overhead_median_ms for r in rs]):.0f} ms), of the "
                f"simulation time at population {population} (target <= "
                f"{100 * TARGET_OVERHEAD:g} %) {ok}; noticing + tell "
                f"{_median([r.notice_tell_ms for r in rs]):.0f} ms per generation, stalls "
                f"{stall:.2f} s per job; with the batches' imbalance "
                f"({100 * _median([r.imbalance for r in rs]):.1f} %) a generation costs "
                f"{100 * _median([r.generation_overhead for r in rs]):.1f} % over ideal"
            )
    return out


def load_runs(path: Path) -> tuple[dict, list[Run]]:
    """The document and the runs of a ``--json`` file (to print them again)."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    runs = [
        Run(r["executor"], r["procs"], r.get("round", 1),
            [Generation(**g) for g in r["generations"]], r.get("cpu_busy", float("nan")))
        for r in doc["runs"]
    ]  # fmt: skip
    return doc, runs


def print_report(doc: dict, runs: list[Run]) -> None:
    pinned = ", Celery workers pinned to 1 numba thread" if doc.get("pin_worker_threads") else ""
    g = doc["generations"]
    print(f"population {doc['population']}, maneuvers {doc['maneuvers']}, {g} generations "
          f"({g - 1} timed), poll_s {doc['poll_s']:g} s, {doc['cpus']} CPUs{pinned}")  # fmt: skip
    print(table(runs))
    print()
    if doc.get("repeat", 1) > 1:
        print(f"medians over {doc['repeat']} rounds:")
    for line in verdicts(runs, doc["population"]):
        print(line)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--population", type=int, default=120)
    parser.add_argument("--generations", type=int, default=6,
                        help="generations per job (generation 0 is not timed)")  # fmt: skip
    parser.add_argument("--procs", default="1,2", help="worker process counts")
    parser.add_argument("--executors", default="local,celery")
    parser.add_argument("--maneuvers", choices=["ramp_step", "default"], default="ramp_step")
    parser.add_argument("--poll-s", type=float, default=None,
                        help="coordinator poll interval (default: Settings().poll_s)")  # fmt: skip
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    parser.add_argument("--repeat", type=int, default=1,
                        help="interleaved rounds; verdicts use medians")  # fmt: skip
    parser.add_argument("--pin-worker-threads", action="store_true",
                        help="Celery workers get NUMBA_NUM_THREADS=1 etc. in their "
                             "environment (tireopt worker sets it too late)")  # fmt: skip
    parser.add_argument("--max-wait-quiet", type=float, default=600.0,
                        help="seconds to wait for an idle machine before each run")  # fmt: skip
    parser.add_argument("--report", type=Path, default=None,
                        help="only print the table of a --json file again")  # fmt: skip
    args = parser.parse_args(argv)
    if args.report is not None:
        print_report(*load_runs(args.report))
        return 0
    # a SIGTERM runs the finally blocks (executor pools, workers, Redis, PostgreSQL)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    if args.generations < 2:
        parser.error("--generations: at least 2 (generation 0 is not timed)")
    if args.repeat < 1:
        parser.error("--repeat: at least 1")
    procs = [int(p) for p in args.procs.split(",")]
    executors = [e.strip() for e in args.executors.split(",")]
    if set(executors) - {"local", "celery"}:
        parser.error(f"--executors: local and/or celery (got {args.executors})")
    from services.config import Settings

    poll_s = Settings().poll_s if args.poll_s is None else args.poll_s
    spec = job_spec(args.population, args.generations, args.maneuvers)
    print(f"warming the numba cache ... {warm_numba_cache(spec):.1f} s", flush=True)
    runs: list[Run] = []
    with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
        workdir = Path(tmp)
        cluster = None
        try:
            if "celery" in executors:
                print("starting redis-server and PostgreSQL ...", flush=True)
                cluster = CeleryCluster(workdir, pin_threads=args.pin_worker_threads)
            for rnd in range(1, args.repeat + 1):
                for ex in executors:
                    for p in procs:
                        wait_quiet(args.max_wait_quiet)
                        print(f"round {rnd}: {ex} x{p} ...", flush=True)
                        if ex == "local":
                            runs.append(run_local(p, spec, poll_s, workdir, rnd))
                        else:
                            assert cluster is not None
                            runs.append(run_celery(cluster, p, spec, poll_s, rnd))
        finally:
            if cluster is not None:
                cluster.close()
    doc = {
        "population": args.population, "maneuvers": args.maneuvers,
        "generations": args.generations, "poll_s": poll_s, "cpus": os.cpu_count(),
        "pin_worker_threads": args.pin_worker_threads, "repeat": args.repeat,
        "runs": [r.summary() for r in runs], "verdicts": verdicts(runs, args.population),
    }  # fmt: skip
    print()
    print_report(doc, runs)
    if args.json is not None:
        args.json.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
