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
