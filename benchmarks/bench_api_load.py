"""Read latency of the API under dashboard load while a job runs (issue 21).

A real ``tireopt serve`` (API + embedded coordinator + 2-process local pool) runs a GA job
that keeps the pool and the coordinator writing, while

* ``--pollers`` (20) threads each poll ``GET /v1/jobs/{id}`` (the job poll, without the spec)
  and ``GET /v1/jobs/{id}/events?after=<cursor>`` (the event poll) every ``--interval`` s
  (0.5: twice the dashboard's refresh rate; ``--interval 0`` polls as fast as answers come,
  where latency is only the queue's length, Little's law), and
* ``--sse`` (5) clients follow ``GET /v1/jobs/{id}/stream``.

Every request's wall time is recorded on the client; the script prints p50/p90/p99/max per
kind, requests per second, and the SSE events received, for the embedded default (SQLite) and
for PostgreSQL (a throw-away cluster, ``tests.infra.postgres_server``). Goal: p99 of a job poll
≤ 100 ms on SQLite with a job running, on this 2-core machine.

    .venv/bin/python benchmarks/bench_api_load.py [--seconds 30] [--backends sqlite,postgresql]

Measured 2026-12-24 on this 2-core machine (``--seconds 30``; the job: 3 CVs, ramp + step
steer, GA 24/16, MF 6.2 → MF 6.1; "before" = commit fd033bd run from its own venv with
``--tireopt``, same script, same run conditions). Client-observed latency [ms]; the server's own
time (``Server-Timing``) is a few ms less:

======================================  =======  ======  ======  ======  =======
case                                    req/s    p50     p90     p99     max
======================================  =======  ======  ======  ======  =======
SQLite, job poll, before                  40.0    11.8    36.5    92.1    203.7
SQLite, job poll                          40.0     5.3    11.2    26.3     65.6
SQLite, event poll                        40.0     3.9     8.9    26.7     81.8
PostgreSQL, job poll                      40.0    11.5    21.2    41.4     55.2
PostgreSQL, event poll                    40.0     8.3    18.4    34.0     52.4
SQLite, job poll, ``--interval 0``, before 106.7   34.1   135.8  1346.6   3557.9
SQLite, job poll, ``--interval 0``       121.2    79.7   110.3   152.2    206.7
======================================  =======  ======  ======  ======  =======

With ``--interval 0`` (20 clients as fast as answers come) latency is the queue's length; the
"before" tail of over a second is the write lock every poll took (``BEGIN IMMEDIATE``). A
coordinator in a process of its own (``--separate-coordinator``) was slower here (p99 180 ms):
it competes for the same two cores.
"""

from __future__ import annotations

import argparse
import gc
import random
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.api.server import ServeProcess, submit
from tests.paths import MF61_TIR, MF62_TIR

JOB = {
    "name": "bench_api_load",
    "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
    "targets_from_tire": {"tire": {"tir": MF61_TIR.read_text()}},
    "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}, {"cv": "alpha_peak_norm"}],
    "optimizer": {"strategy": "ga", "settings": {"pop0": 24, "pop_min": 16,
                                                 "max_generations": 400, "derivative_tol": 0}},
    "seed": 3,
}  # fmt: skip


def percentile(values: list[float], q: float) -> float:
    """The ``q`` quantile (0..1) by linear interpolation; NaN for no values."""
    if not values:
        return float("nan")
    v = sorted(values)
    pos = q * (len(v) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def run_load(server: ServeProcess, seconds: float, pollers: int, sse: int, interval: float,
             idle: bool = False, warmup: float = 2.0, show_slow: bool = False) -> dict:  # fmt: skip
    """Start the job, run the load for ``seconds``; latencies [s] by kind and SSE counts."""
    key = server.create_keys("bench")["bench"]
    headers = {"Authorization": f"Bearer {key}"}
    with httpx.Client(base_url=server.url, headers=headers, timeout=60) as c:
        tire = c.post("/v1/tires", json={"name": "mf62", "tir": MF62_TIR.read_text()}).json()
        job_id = submit(c, {**JOB, "base_tire": {"tire_id": tire["id"]}})
        deadline = time.monotonic() + 120
        while c.get(f"/v1/jobs/{job_id}").json()["evaluations"] == 0:  # the pool computes
            if time.monotonic() > deadline:
                raise SystemExit("the job did not start within 120 s")
            time.sleep(0.2)
        if idle:  # the baseline: the same polls on a server with nothing running
            c.post(f"/v1/jobs/{job_id}/cancel")
            time.sleep(2)
    stop = threading.Event()
    lat: dict[str, list[float]] = {"job": [], "events": [], "job@server": [],
                                   "events@server": []}  # fmt: skip
    errors: list[str] = []
    sse_events = [0] * sse
    lock = threading.Lock()
    slow: list = []

    def poller(offset: float) -> None:
        cursor = 0
        with httpx.Client(base_url=server.url, headers=headers, timeout=60) as c:
            next_t = time.monotonic() + offset  # independent clients: not all at one instant
            while not stop.is_set():
                next_t += interval
                stop.wait(max(0.0, next_t - time.monotonic()))
                for kind, path in (
                    ("job", f"/v1/jobs/{job_id}"),
                    ("events", f"/v1/jobs/{job_id}/events?after={cursor}"),
                ):
                    t0 = time.perf_counter()
                    r = c.get(path)
                    dt = time.perf_counter() - t0
                    if r.status_code != 200:
                        errors.append(f"{kind}: {r.status_code}")
                        continue
                    if kind == "events" and r.json():
                        cursor = r.json()[-1]["seq"]
                    timing = r.headers.get("server-timing", "")
                    if not measure_from <= t0 < measure_to:  # warm-up (connecting), or stopping
                        continue
                    with lock:
                        lat[kind].append(dt)
                        if "dur=" in timing:
                            lat[f"{kind}@server"].append(float(timing.split("dur=")[1]) / 1e3)
                        if dt > 0.06:
                            slow.append((t0, dt, kind))

    def follower(i: int) -> None:
        with httpx.Client(base_url=server.url, headers=headers, timeout=None) as c:
            try:
                with c.stream("GET", f"/v1/jobs/{job_id}/stream") as r:
                    for line in r.iter_lines():
                        if line.startswith("id:"):
                            sse_events[i] += 1
                        if stop.is_set():
                            return
            except httpx.HTTPError as exc:
                if not stop.is_set():  # the server is stopped at the end
                    errors.append(f"sse: {exc}")

    rng = random.Random(0)
    threads = [threading.Thread(target=poller, args=(rng.uniform(0, interval),), daemon=True)
               for _ in range(pollers)]  # fmt: skip
    threads += [threading.Thread(target=follower, args=(i,), daemon=True) for i in range(sse)]
    # the client's own garbage-collector passes would stop all 25 client threads at once and
    # show up as server latency: none during the measurement
    gc.collect()
    gc.disable()
    measure_from = time.perf_counter() + warmup
    measure_to = measure_from + seconds
    for t in threads:
        t.start()
    time.sleep(warmup + seconds)
    stop.set()
    for t in threads[:pollers]:
        t.join(timeout=30)
    gc.enable()
    with httpx.Client(base_url=server.url, headers=headers, timeout=60) as c:
        evaluations = c.get(f"/v1/jobs/{job_id}").json()["evaluations"]
        c.post(f"/v1/jobs/{job_id}/cancel")
    if slow and show_slow:
        t_first = measure_from
        print("slow:", [(round(s[0] - t_first, 2), round(s[1] * 1000)) for s in sorted(slow)][:80])
        with httpx.Client(base_url=server.url, headers=headers, timeout=60) as c:
            ev = c.get(f"/v1/jobs/{job_id}/events", params={"limit": 5000}).json()
        from datetime import datetime

        now_wall, now_perf = time.time(), time.perf_counter()
        gens = [
            datetime.fromisoformat(e["created_at"]).timestamp() - (now_wall - now_perf) - t_first
            for e in ev
            if e["kind"] == "generation"
        ]
        print("generations at:", [round(g, 2) for g in gens if -1 < g < seconds + 3])
    return {"lat": lat, "errors": errors, "sse_events": sse_events, "seconds": seconds,
            "evaluations": evaluations}  # fmt: skip


def report(backend: str, out: dict) -> list[str]:
    rows = []
    for kind, values in out["lat"].items():
        ms = [v * 1000 for v in values]
        rows.append(
            f"{backend:<10} {kind:<6} {len(ms):>6} {percentile(ms, 0.5):7.1f} "
            f"{percentile(ms, 0.9):7.1f} {percentile(ms, 0.99):7.1f} {max(ms or [0]):8.1f} "
            f"{len(ms) / out['seconds']:7.1f}"
        )
    rows.append(f"{backend:<10} sse    events per client: {out['sse_events']}; job evaluations "
                f"during the run: {out['evaluations']}; errors: {len(out['errors'])}")  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--pollers", type=int, default=20)
    ap.add_argument("--sse", type=int, default=5)
    ap.add_argument("--interval", type=float, default=0.5, help="seconds between two polls")
    ap.add_argument("--idle", action="store_true", help="baseline: the job cancelled first")
    ap.add_argument(
        "--warmup",
        type=float,
        default=2.0,
        help="seconds at the start not measured (the clients connect)",
    )
    ap.add_argument(
        "--separate-coordinator",
        action="store_true",
        help="serve --no-coordinator plus a `tireopt coordinator` process",
    )
    ap.add_argument(
        "--show-slow",
        action="store_true",
        help="print the requests over 60 ms with the generations' times",
    )
    ap.add_argument("--backends", default="sqlite,postgresql")
    ap.add_argument(
        "--tireopt", type=Path, default=None,
        help="the `tireopt` command of another install (e.g. a venv made from a git worktree "
        "of an older commit and requirements.lock: the baseline of a comparison)",
    )  # fmt: skip
    args = ap.parse_args()
    lines = [f"{'backend':<10} {'kind':<6} {'n':>6} {'p50 ms':>7} {'p90 ms':>7} {'p99 ms':>7} "
             f"{'max ms':>8} {'req/s':>7}"]  # fmt: skip
    for backend in args.backends.split(","):
        with tempfile.TemporaryDirectory(prefix=f"bench-api-{backend}-") as d:
            pg = None
            server = ServeProcess(Path(d))
            server.env["TIREOPT_MAX_RUNNING_JOBS_PER_USER"] = "100"
            if args.tireopt is not None:  # another install's server (keys made by it too)
                import tests.api.server as srv

                srv.TIREOPT[:] = [str(args.tireopt)]
            if backend == "postgresql":
                from tests.infra.postgres_server import PostgresServer

                pg = PostgresServer().start()
                server.env["TIREOPT_DATABASE_URL"] = pg.create_database("bench_api_load")
            coord = None
            try:
                if args.separate_coordinator:
                    server.coordinator = False
                server.start()
                if args.separate_coordinator:
                    import subprocess

                    from tests.api.server import TIREOPT

                    coord = subprocess.Popen(
                        [*TIREOPT, "coordinator"],
                        env=server.env,
                        stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL,
                    )
                out = run_load(server, args.seconds, args.pollers, args.sse, args.interval,
                               args.idle, args.warmup, args.show_slow)  # fmt: skip
            finally:
                if coord is not None:
                    coord.kill()
                    coord.wait()
                server.kill()
                if pg is not None:
                    pg.close()
        lines += report(backend, out)
        print("\n".join(lines[-3:]), flush=True)
        if out["errors"]:
            print("errors:", sorted(set(out["errors"]))[:10])
    print("\n".join(lines))


if __name__ == "__main__":
    main()
