"""The service's database path per batch and per generation, without simulations (a script).

What it times, on SQLite (the embedded default) and on a throw-away PostgreSQL cluster
(:class:`tests.infra.postgres_server.PostgresServer`), for the ``bench_scale`` job (GA,
population 120, two batches of 60 per generation):

* **claim** — :func:`services.results_store.claim_rows`, a Celery worker's start of a batch
  (lock the job row and the batch's rows, lease them, count the attempt);
* **store** — :func:`services.results_store.store_batch_results` of a batch of 60 results
  (first-writer-wins update, the ``individual`` events);
* **coordinator pass** — :meth:`services.coordinator.Coordinator.run_once` from the last
  stored result to the next generation dispatched (errors, GA tell/ask, the 120 new rows,
  the lease and the hand-over to the executor — :class:`tests.services.doubles.HoldingQueue`
  here, no broker);
* **idle passes** — passes that find nothing to do while a batch runs (the loop runs one
  every ``poll_s``, so their cost is taken from the simulating processes' CPUs): the first
  after a change reads the job in full, the next ones only its (status, version) until
  something changes or ``idle_recheck_s`` passes.

Medians over the generations after the first two. These are the serial parts of a
generation that ``bench_scale.py`` reports as "service overhead"; the results are random
numbers (nothing is simulated), so only the timings mean anything.

Run: ``.venv/bin/python benchmarks/bench_db_path.py [--generations 12]``.

Results (2026-12-14, this machine: 2 vCPUs; before = the code of the previous commit, run
right before; medians in ms)::

                claim  store  busy pass  first idle pass  next idle passes
    before
    sqlite        5.2   10.7       20.8              6.4               5.3
    postgresql    8.9   15.5       34.2             11.6              10.3
    after (column selects, one executemany per batch, idle passes read (status, version))
    sqlite        3.5    7.4       24.6              7.2               1.2
    postgresql    6.0   10.5       34.8             11.9               2.0

The busy pass (errors, GA tell/ask, 120 rows, dispatch) did not change; its 120 inserted rows
and the tell's ORM rows are what is left of it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from benchmarks.bench_scale import job_spec  # noqa: E402
from services.evaluation import BatchResult  # noqa: E402
from tests.services.doubles import HoldingQueue  # noqa: E402


def measure(url: str, generations: int) -> dict[str, float]:
    """Median ms of claim, store, the coordinator's pass and an idle pass on ``url``."""
    from services.config import Settings
    from services.coordinator import Coordinator
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.db.models import Job
    from services.jobs import create_job
    from services.results_store import claim_rows, store_batch_results
    from services.security import create_key
    from services.spec import JobSpec

    ensure_schema(url)
    db = Database(url)
    settings = Settings(database_url=url, workers=2)
    with db.transaction() as s:
        create_key(s, "bench")
        spec = JobSpec.model_validate(job_spec(120, generations + 5, "ramp_step"))
        job_id = create_job(s, 1, spec, settings).id
    queue = HoldingQueue()
    coordinator = Coordinator(db, queue, settings)
    rng = np.random.default_rng(0)
    times: dict[str, list[float]] = {
        "claim": [], "store": [], "pass": [], "first idle pass": [], "next idle pass": [],
    }  # fmt: skip
    for _ in range(generations):
        t0 = time.perf_counter()
        while not queue.requests:
            coordinator.run_once()
        times["pass"].append(time.perf_counter() - t0)
        with db.transaction() as s:
            k = len(s.get(Job, job_id).context["omc"])
        requests, queue.requests = queue.requests, []
        for n, req in enumerate(requests):
            t0 = time.perf_counter()
            rows = claim_rows(db, job_id, req.ids, f"bench{n}", 600.0, 3)
            times["claim"].append(time.perf_counter() - t0)
            if len(rows) != len(req.ids):
                raise SystemExit(f"claimed {len(rows)} of {len(req.ids)} rows")
            omc = rng.random((len(rows), k)).tolist()
            res = BatchResult(job_id, req.generation, req.ids, omc, ["DONE"] * len(rows),
                              [None] * len(rows), 1.0, f"bench{n}")  # fmt: skip
            if n == 0:  # the other batch still runs: the loop's passes find nothing to do
                for key in ("first idle pass", "next idle pass", "next idle pass"):
                    t0 = time.perf_counter()
                    coordinator.run_once()
                    times[key].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            stored = store_batch_results(db, res)
            times["store"].append(time.perf_counter() - t0)
            if stored != len(rows):
                raise SystemExit(f"stored {stored} of {len(rows)} results")
    db.dispose()
    return {k: 1e3 * statistics.median(v[2:]) for k, v in times.items()}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--generations", type=int, default=12)
    args = ap.parse_args(argv)
    from tests.infra.postgres_server import PostgresServer

    with tempfile.TemporaryDirectory() as tmp:
        urls = {"sqlite": f"sqlite:///{tmp}/bench.db"}
        with PostgresServer() as pg:
            urls["postgresql"] = pg.create_database("bench")
            for name, url in urls.items():
                r = measure(url, args.generations)
                print(f"{name:11s} " + "  ".join(f"{k} {v:.1f} ms" for k, v in r.items()),
                      flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
