"""Job leases: which coordinator replica steps which job (a compare-and-set on the job row),
so several replicas share the jobs of one database without stepping one job twice."""

from __future__ import annotations

from datetime import timedelta

from sqlalchemy import or_, select, update

from services.db.engine import Database
from services.db.models import Job, utcnow
from services.states import ACTIVE_JOB


def claim_jobs(db: Database, owner: str, lease_s: float, job_ids: list[str] | None) -> list[str]:
    """The active jobs ``owner`` holds, oldest first: free or expired leases claimed, its own
    renewed once past half their time. A pass only reads unless a lease is to be taken or
    renewed: a write to the job row every pass would queue behind the workers' locks on it."""
    now = utcnow()
    lease = timedelta(seconds=lease_s)
    cond = [Job.status.in_(list(ACTIVE_JOB))]
    if job_ids is not None:
        cond.append(Job.id.in_(job_ids))
    with db.transaction() as s:
        rows = s.execute(
            select(Job.id, Job.created_at, Job.lease_owner, Job.lease_expires_at).where(*cond)
        ).all()  # fmt: skip
        fresh = now + lease / 2
        held = [(r.id, r.created_at) for r in rows
                if r.lease_owner == owner and r.lease_expires_at > fresh]  # fmt: skip
        mine = {jid for jid, _ in held}
        wanted = [r.id for r in rows if (r.lease_owner in (None, owner)
                  or r.lease_expires_at < now) and r.id not in mine]  # fmt: skip
        if wanted:
            held += s.execute(
                update(Job)
                .where(*cond, Job.id.in_(wanted), or_(
                    Job.lease_owner.is_(None), Job.lease_owner == owner,
                    Job.lease_expires_at < now))
                .values(lease_owner=owner, lease_expires_at=now + lease)
                .returning(Job.id, Job.created_at)
            ).all()  # fmt: skip
    return [jid for jid, _ in sorted(held, key=lambda r: r[1])]


def release_jobs(db: Database, owner: str) -> None:
    """Give up ``owner``'s job leases (graceful stop)."""
    with db.transaction() as s:
        s.execute(update(Job).where(Job.lease_owner == owner)
                  .values(lease_owner=None, lease_expires_at=None))  # fmt: skip
