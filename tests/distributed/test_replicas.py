"""Several coordinator replicas on one PostgreSQL database share jobs safely (job leases)."""

from __future__ import annotations

from tests.distributed.conftest import JOB, assert_completed_exactly_once


def test_two_coordinators_share_three_jobs(pg_service, procs, reference):
    """Two ``tireopt coordinator`` processes and two workers on three jobs at once: every job
    completes exactly once with the undisturbed result, and each job is started by exactly one
    replica (a job lease, compare-and-set on the job row)."""
    procs.workers(2)
    a = procs.coordinator()
    b = procs.coordinator()
    jobs = [pg_service.submit(JOB) for _ in range(3)]
    for job_id in jobs:
        pg_service.wait_terminal(job_id)
    for job_id in jobs:
        assert_completed_exactly_once(pg_service, job_id, reference)
    started = a.log().count("started") + b.log().count("started")
    assert started == 3, "each job is started exactly once across the replicas"
    assert a.running and b.running


def test_workers_command_lists_live_workers(procs):
    """``tireopt workers --json`` lists each live worker with its pool size."""
    import json
    import subprocess

    from tests.cli.test_simulate_cli import TIREOPT

    procs.workers(2, concurrency=1)
    res = subprocess.run(
        [TIREOPT, "workers", "--json", "--timeout", "2"], env=procs.env, capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert len(rows) == 2 and all(r["processes"] == 1 and r["pid"] for r in rows)
    assert len({r["name"] for r in rows}) == 2
