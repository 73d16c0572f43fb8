"""Wall time of the full validation (``tireopt validate``) on this machine, embedded and on
two Celery workers (a script, not a test).

What runs
---------
For every tire (``--tire``, default the MF 6.1 sample tire) and configuration, the real
command ``tireopt validate --tire T --out DIR`` in a subprocess: the real tire simulated
through the five validation maneuvers (ramp steer, single sine, step steer, swept sine,
straight braking), its OMC made the targets, CMA-ES from the generic base tire over the
CVs of :data:`analysis.validation.case.FULL_CVS` (21 when measured; 29 since ADR 0020;
``--quick``: the reduced case, passed through), the report built and written. Configurations:

* ``local`` — the embedded default: SQLite file in DIR and the local process pool
  (``--workers 2`` and ``TIREOPT_WORKERS=2``; every other ``TIREOPT_*`` variable of the
  caller removed, so the defaults apply);
* ``celery`` — a ``redis-server`` on a free port (:class:`tests.infra.redis_server.RedisServer`)
  and a throw-away PostgreSQL cluster (:class:`tests.infra.postgres_server.PostgresServer`),
  one fresh database per run, two ``tireopt worker -c 1`` subprocesses (waited for with
  :func:`services.executors.celery.live_worker_processes`), then the command with
  ``TIREOPT_EXECUTOR=celery``, ``TIREOPT_BROKER_URL=<redis>`` and ``--database-url
  <postgres>`` (the command's coordinator dispatches, the workers evaluate and store).
  Workers and servers are stopped at the end, also on an error or SIGTERM.

The numba on-disk cache is used as it is: on a fresh checkout the first run includes the
kernels' compilation (run once more for the warm figure).

How it measures
---------------
* **wall s** — the whole command (interpreter start-up, imports, the reference simulation,
  the job, the report), ``time.perf_counter`` around the subprocess in this script: the
  figure the requirement is about (the full five-maneuver validation in <= 600 s wall on this
  2-core machine with the real simulator);
* **in-cmd s** — ``validation.total_wall_s`` of ``DIR/result.json`` (the command's own clock,
  from its start to the report, without interpreter start-up and imports);
* **job s** — ``wall_s`` of ``result.json``: the optimization loop alone (coordinator,
  executor, database); **evals/s** = ``evaluations`` / job s;
* **best Err %**, **max maneuver %** (the largest of ``maneuver_errors``), **max NRMS** (the
  largest of ``signal_nrms``, a fraction; tolerance in ``nrms_tolerance``), **passed**
  (``validation.passed``) and ``stop_reason`` from ``result.json``.

For scale the script prints the method's authors' figure: 13.1 h on a 24-core workstation
for a *one*-maneuver optimization on an ANN meta-model (not the same problem: their
optimizer queried a trained surrogate, this one the simulator, on five maneuvers).

Run: ``.venv/bin/python benchmarks/bench_validation.py [--tire PATH[,PATH]] [--tire PATH]
[--configs local,celery] [--quick] [--workers 2] [--out DIR] [--json FILE]`` (smoke run:
``--quick --configs local``, then ``--quick --configs celery``; each 1.5-3 min here).
``--out`` keeps every run's directory (``<config>-<tire>/``: result.json, report.html,
validate.log, the worker logs); without it a temporary directory is used and removed.

Results
-------
This machine: 2 vCPUs (AMD EPYC, KVM), Python 3.11; full case (21 CVs with the five of the
κ-induced side force, CMA-ES λ = 24, the 540 s wall stop of
:data:`analysis.validation.case.FULL_OPTIMIZER`), 32 criteria, 2026-12-13 (after ADR 0009's
addendum 2). Command::

    .venv/bin/python benchmarks/bench_validation.py --configs local,celery \\
        --tire ../shared/tires/MagicFormula61_Paramerters.tir

::

    config tire      wall s evals gens evals/s Err %  max maneuver %  max NRMS  passed  stop
    local  MF 6.1 s.  405.9  6648  277    16.6  0.994  0.489 (sine)    0.011     yes     fitness
    celery MF 6.1 s.  370.8  6648  277    18.3  0.994  0.489 (sine)    0.011     yes     fitness

Both pass (< 1 % per maneuver, NRMS ≤ 5 %) within 600 s, with the same result (same seed,
deterministic simulator); 127× less wall time than the authors' 13.1 h for one maneuver on a
meta-model. Re-measured 2026-12-14 after the coordinator stopped restoring CMA-ES by replay
every generation (it keeps the live optimizer; ADR 0015's consequences), the same result::

    local  MF 6.1 s.  334.9  6648  277    20.2  0.994  0.489 (sine)    0.011     yes     fitness
    celery MF 6.1 s.  283.6  6648  277    24.0  0.994  0.489 (sine)    0.011     yes     fitness

Run separately with ``tireopt validate``: the MF 6.2 sample (the same
coefficients) gives the same numbers; the MF 5.2 sample fails (13.2 % at the 540 s wall stop;
ADR 0009); the 335/65 R22.5 truck tire (F_z0 = 16.9 kN, R_0 = 0.50 m) does not fit the
passenger car and was not run.

Before the κ-induced side-force CVs (17 CVs, same commands, earlier the same day) no run passed:
local MF 6.1 4.33 %, celery MF 6.1 4.27 %, local MF 5.2 16.4 %, local MF 6.2 4.36 %, each at
the 540 s wall stop.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DEFAULT_TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
_SCRIPT = Path(sys.executable).with_name("tireopt")
TIREOPT = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "cli.main"]
CONFIGS = ("local", "celery")
#: The requirement: the full five-maneuver validation within this wall time [s].
TARGET_WALL_S = 600.0
#: Seconds a validation may take before the benchmark kills it.
RUN_TIMEOUT_S = 3600.0
#: Seconds to wait for the Celery workers to answer after their start.
WORKER_START_TIMEOUT_S = 120.0
#: The method's authors' figure (their publication, not measured here): 13.1 h on a
#: 24-core workstation for a one-maneuver optimization on an ANN meta-model.
AUTHORS_WALL_H = 13.1
AUTHORS_CORES = 24


# ---------------------------------------------------------------------- one run
@dataclass
class Run:
    """One ``tireopt validate`` and what its ``result.json`` says."""

    config: str
    tire: str
    out: str
    wall_s: float = float("nan")  #: the whole command, this script's clock
    exit_code: int | None = None
    error: str | None = None
    total_wall_s: float | None = None  #: validation.total_wall_s (the command's clock)
    job_wall_s: float | None = None  #: result.json wall_s (the optimization loop)
    evaluations: int | None = None
    generations: int | None = None
    best_error: float | None = None
    stop_reason: str | None = None
    passed: bool | None = None
    maneuver_errors: dict[str, float | None] = field(default_factory=dict)
    signal_nrms: dict[str, float | None] = field(default_factory=dict)
    nrms_tolerance: float | None = None

    @property
    def evals_per_s(self) -> float | None:
        if self.evaluations is None or not self.job_wall_s:
            return None
        return self.evaluations / self.job_wall_s

    @property
    def max_maneuver_error(self) -> float | None:
        """The largest maneuver error [%] (inf if one is missing)."""
        return _worst(self.maneuver_errors)

    @property
    def max_signal_nrms(self) -> float | None:
        """The largest signal NRMS (fraction; inf if one is missing)."""
        return _worst(self.signal_nrms)

    @property
    def within_target(self) -> bool:
        return self.exit_code == 0 and self.wall_s <= TARGET_WALL_S

    def summary(self) -> dict[str, Any]:
        d = asdict(self)
        d.update(evals_per_s=self.evals_per_s, max_maneuver_error=self.max_maneuver_error,
                 max_signal_nrms=self.max_signal_nrms, within_target=self.within_target,
                 target_wall_s=TARGET_WALL_S)  # fmt: skip
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in d.items()}  # fmt: skip


def _worst(values: dict[str, float | None]) -> float | None:
    if not values:
        return None
    return max(math.inf if v is None else float(v) for v in values.values())


def read_result(run: Run, path: Path) -> None:
    """Fill ``run`` from the command's ``result.json`` (what is there; a failed job writes
    the job's keys but no ``validation`` block)."""
    try:
        r = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        run.error = run.error or f"no readable {path.name}: {exc}"
        return
    v = r.get("validation") or {}
    run.total_wall_s = v.get("total_wall_s")
    run.passed = v.get("passed")
    run.job_wall_s = r.get("wall_s")
    run.evaluations = r.get("evaluations")
    run.generations = r.get("generations")
    run.best_error = r.get("best_error")
    run.stop_reason = r.get("stop_reason")
    run.maneuver_errors = dict(r.get("maneuver_errors") or {})
    run.signal_nrms = dict(r.get("signal_nrms") or {})
    run.nrms_tolerance = r.get("nrms_tolerance")


def _log_tail(path: Path, n: int = 15) -> str:
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return ""
    return "\n".join(lines[-n:])


def _stop_group(proc: subprocess.Popen, grace_s: float = 20.0) -> None:
    """SIGTERM the process group of ``proc`` (a session of its own), SIGKILL after
    ``grace_s``."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)


def base_env() -> dict[str, str]:
    """The caller's environment without ``TIREOPT_*`` (the defaults apply)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("TIREOPT_")}
    env["PYTHONUNBUFFERED"] = "1"
    return env


def run_validate(run: Run, tire: Path, out: Path, quick: bool, workers: int,
                 env: dict[str, str], database_url: str | None = None) -> Run:  # fmt: skip
    """``tireopt validate`` in a subprocess (its output to ``out/validate.log``), timed."""
    out.mkdir(parents=True, exist_ok=True)
    cmd = [*TIREOPT, "validate", "--tire", str(tire), "--out", str(out), "--workers", str(workers)]
    if quick:
        cmd.append("--quick")
    if database_url is not None:
        cmd += ["--database-url", database_url]
    log_path = out / "validate.log"
    with log_path.open("wb") as log:
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            cmd, cwd=REPO, env=env, stdin=subprocess.DEVNULL, stdout=log,
            stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
        try:
            run.exit_code = proc.wait(timeout=RUN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            run.error = f"killed after {RUN_TIMEOUT_S:g} s"
        finally:
            run.wall_s = time.perf_counter() - t0
            _stop_group(proc)
    if run.exit_code is None:
        run.exit_code = proc.returncode
    if run.exit_code != 0 and run.error is None:
        run.error = f"exit {run.exit_code}"
    read_result(run, out / "result.json")
    if run.error is not None:
        print(f"  FAILED ({run.error}); end of {log_path}:\n{_log_tail(log_path)}", flush=True)
    return run


def run_local(tire: Path, out: Path, quick: bool, workers: int) -> Run:
    """The embedded default: SQLite in ``out``, the local pool of ``workers`` processes."""
    env = base_env()
    env["TIREOPT_WORKERS"] = str(workers)
    return run_validate(Run("local", tire.name, str(out)), tire, out, quick, workers, env)


class CeleryCluster:
    """Redis + PostgreSQL for the Celery runs, and ``tireopt worker -c 1`` subprocesses."""

    def __init__(self, workdir: Path) -> None:
        from tests.infra.postgres_server import PostgresServer
        from tests.infra.redis_server import RedisServer

        self.workdir = workdir
        self.workers: list[subprocess.Popen] = []
        self.redis = RedisServer(directory=workdir / "redis")
        self.postgres: PostgresServer | None = None
        try:
            self.redis.start()
            self.postgres = PostgresServer().start()
        except BaseException:
            self.close()
            raise
        # live_worker_processes asks through worker.app, configured from the environment
        os.environ["TIREOPT_BROKER_URL"] = self.redis.url
        from services.config import get_settings

        get_settings.cache_clear()

    def start_workers(self, n: int, database_url: str, logdir: Path) -> None:
        """``n`` ``tireopt worker -c 1`` storing into ``database_url``; returns once all
        ``n`` pool processes answer the broker."""
        env = base_env()
        env.update(TIREOPT_BROKER_URL=self.redis.url, TIREOPT_DATABASE_URL=database_url)
        logdir.mkdir(parents=True, exist_ok=True)
        for i in range(n):
            with (logdir / f"worker{i}.log").open("ab") as log:
                self.workers.append(subprocess.Popen(
                    [*TIREOPT, "worker", "-c", "1", "--name", f"benchval{i}@%h"], cwd=REPO,
                    env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                    start_new_session=True,
                ))  # fmt: skip
        from services.executors.celery import live_worker_processes
        from worker.app import app

        deadline = time.monotonic() + WORKER_START_TIMEOUT_S
        while live_worker_processes(app, 1.0) != n:
            if any(p.poll() is not None for p in self.workers):
                raise RuntimeError(f"a worker exited at start-up; see {logdir}/worker*.log")
            if time.monotonic() > deadline:
                raise RuntimeError(f"{n} workers not up after {WORKER_START_TIMEOUT_S:g} s; "
                                   f"see {logdir}/worker*.log")  # fmt: skip

    def stop_workers(self) -> None:
        for p in self.workers:
            if p.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGTERM)
        for p in self.workers:
            _stop_group(p)
        self.workers = []

    def close(self) -> None:
        try:
            self.stop_workers()
        finally:
            try:
                if self.postgres is not None:
                    self.postgres.close()
            finally:
                self.redis.close()


def run_celery(cluster: CeleryCluster, tire: Path, out: Path, quick: bool, workers: int,
               index: int) -> Run:  # fmt: skip
    """The command on ``workers`` Celery workers, Redis and a fresh PostgreSQL database."""
    from services.db.migrate import ensure_schema

    run = Run("celery", tire.name, str(out))
    url = cluster.postgres.create_database(f"bench_validation_{index}_{os.getpid()}")
    ensure_schema(url)  # before the workers connect (the command would do it too)
    env = base_env()
    env.update(TIREOPT_EXECUTOR="celery", TIREOPT_BROKER_URL=cluster.redis.url,
               TIREOPT_WORKERS=str(workers))  # fmt: skip
    try:
        print(f"  starting {workers} x `tireopt worker -c 1` ...", flush=True)
        cluster.start_workers(workers, url, out)
        return run_validate(run, tire, out, quick, workers, env, database_url=url)
    finally:
        cluster.stop_workers()


# ---------------------------------------------------------------------- report
def _fmt(v: float | None, spec: str) -> str:
    if v is None:
        return "-"
    if math.isinf(v):
        return "inf"
    return format(v, spec)


def table(runs: list[Run]) -> str:
    """One line per run (see the module docstring for the columns)."""
    tw = max([4, *(len(Path(r.tire).stem) for r in runs)])
    head = (
        f"{'config':<6} {'tire':<{tw}} {'wall s':>7} {'in-cmd s':>8} {'job s':>7} "
        f"{'evals':>6} {'gens':>5} {'evals/s':>7} {'best Err %':>10} {'max man. %':>10} "
        f"{'max NRMS':>8} {'passed':>6} {f'<={TARGET_WALL_S:g} s':>8}  stop"
    )
    lines = [head, "-" * len(head)]
    for r in runs:
        passed = "-" if r.passed is None else ("yes" if r.passed else "no")
        lines.append(
            f"{r.config:<6} {Path(r.tire).stem:<{tw}} {_fmt(r.wall_s, '7.1f')} "
            f"{_fmt(r.total_wall_s, '8.1f')} {_fmt(r.job_wall_s, '7.1f')} "
            f"{r.evaluations if r.evaluations is not None else '-':>6} "
            f"{r.generations if r.generations is not None else '-':>5} "
            f"{_fmt(r.evals_per_s, '7.1f')} {_fmt(r.best_error, '10.3g')} "
            f"{_fmt(r.max_maneuver_error, '10.3g')} {_fmt(r.max_signal_nrms, '8.3f')} "
            f"{passed:>6} {'yes' if r.within_target else 'NO':>8}  "
            f"{r.error or r.stop_reason or '-'}"
        )
    return "\n".join(lines)


def scale_line(runs: list[Run]) -> str:
    """The authors' figure next to the fastest successful run."""
    ok = [r for r in runs if r.exit_code == 0]
    line = (f"for scale, the method's authors' figure: {AUTHORS_WALL_H:g} h "
            f"({AUTHORS_WALL_H * 3600:.0f} s) on a {AUTHORS_CORES}-core workstation for a "
            f"one-maneuver optimization on an ANN meta-model")  # fmt: skip
    if ok:
        best = min(ok, key=lambda r: r.wall_s)
        line += (f"; here: {best.wall_s:.0f} s on {os.cpu_count()} cores for five maneuvers "
                 f"on the simulator ({best.config}, {Path(best.tire).stem}; "
                 f"{AUTHORS_WALL_H * 3600 / best.wall_s:.0f}x less wall time)")  # fmt: skip
    return line


def print_report(doc: dict, runs: list[Run]) -> None:
    case = "quick case (--quick; the requirement is about the full case)" if doc["quick"] else (
        "full case")  # fmt: skip
    print(f"tireopt validate, {case}, {doc['workers']} workers, {doc['cpus']} CPUs")
    print(table(runs))
    tol = next((r.nrms_tolerance for r in runs if r.nrms_tolerance is not None), None)
    print(f"wall s: the whole command (this script's clock); in-cmd s: the command's own "
          f"clock; job s: the optimization loop; evals/s = evaluations / job s; max NRMS: "
          f"fraction{f' (tolerance {tol:g})' if tol is not None else ''}")  # fmt: skip
    print(scale_line(runs))


def _tires(values: list[str] | None) -> list[Path]:
    if not values:
        return [DEFAULT_TIRE]
    paths = [Path(p.strip()).expanduser().resolve() for v in values for p in v.split(",")
             if p.strip()]  # fmt: skip
    return list(dict.fromkeys(paths))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tire", action="append", default=None, metavar="PATH",
                        help="real tire .tir (repeatable or a comma list; default "
                             "../shared/tires/MagicFormula61_Paramerters.tir of the repo "
                             "root)")  # fmt: skip
    parser.add_argument("--configs", default="local,celery", help="local and/or celery")
    parser.add_argument("--quick", action="store_true", help="pass --quick (smoke run)")
    parser.add_argument("--workers", type=int, default=2,
                        help="local pool processes / Celery workers (default 2)")  # fmt: skip
    parser.add_argument("--out", type=Path, default=None,
                        help="keep the runs' directories here (default: a temporary "
                             "directory, removed at the end)")  # fmt: skip
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    configs = [c.strip() for c in args.configs.split(",") if c.strip()]
    if not configs or set(configs) - set(CONFIGS):
        parser.error(f"--configs: local and/or celery (got {args.configs!r})")
    if args.workers < 1:
        parser.error("--workers: at least 1")
    tires = _tires(args.tire)
    for t in tires:
        if not t.is_file():
            parser.error(f"--tire: {t} not found")
    # a SIGTERM runs the finally blocks (the command, workers, Redis, PostgreSQL)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    runs: list[Run] = []
    with contextlib.ExitStack() as stack:
        if args.out is None:
            root = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="bench-val-")))
        else:
            root = args.out.resolve()
            root.mkdir(parents=True, exist_ok=True)
        cluster = None
        try:
            for config in configs:
                if config == "celery" and cluster is None:
                    print("starting redis-server and PostgreSQL ...", flush=True)
                    try:
                        cluster = CeleryCluster(root / "services")
                    except Exception as exc:  # a missing binary: say so, run the rest
                        print(f"  celery skipped: {exc}", flush=True)
                        runs.extend(Run("celery", t.name, "", error=f"no services: {exc}")
                                    for t in tires)  # fmt: skip
                        continue
                for i, tire in enumerate(tires):
                    out = root / f"{config}-{re.sub(r'[^A-Za-z0-9_.-]', '_', tire.stem)}"
                    if out.exists() and any(out.iterdir()):
                        out = Path(tempfile.mkdtemp(prefix=f"{out.name}-", dir=root))
                    print(f"{config}: tireopt validate --tire {tire.name}"
                          f"{' --quick' if args.quick else ''} ...", flush=True)  # fmt: skip
                    if config == "local":
                        run = run_local(tire, out, args.quick, args.workers)
                    else:
                        assert cluster is not None
                        try:
                            run = run_celery(cluster, tire, out, args.quick, args.workers, i)
                        except RuntimeError as exc:
                            print(f"  FAILED: {exc}", flush=True)
                            run = Run("celery", tire.name, str(out), error=str(exc))
                    runs.append(run)
                    print(f"  {run.wall_s:.1f} s", flush=True)
        finally:
            if cluster is not None:
                cluster.close()
        doc = {
            "quick": args.quick, "workers": args.workers, "cpus": os.cpu_count(),
            "target_wall_s": TARGET_WALL_S,
            "authors_figure": {"wall_h": AUTHORS_WALL_H, "cores": AUTHORS_CORES,
                               "case": "one-maneuver optimization on an ANN meta-model"},
            "runs": [r.summary() for r in runs],
        }  # fmt: skip
        print()
        print_report(doc, runs)
        if args.out is not None:
            print(f"run directories: {root}")
    if args.json is not None:
        args.json.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0 if runs and all(r.exit_code == 0 for r in runs) else 1


if __name__ == "__main__":
    raise SystemExit(main())
