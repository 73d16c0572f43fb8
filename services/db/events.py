"""The job event log: one monotonic sequence per job, written in the caller's transaction."""

from __future__ import annotations

from sqlalchemy import insert, select, update
from sqlalchemy.orm import Session

from services.db.models import Job, JobEvent, utcnow


def append_event(session: Session, job_id: str, kind: str, payload: dict) -> int:
    """Append one event to ``job_id``'s log and bump the job's version; return its ``seq``.

    The sequence comes from ``UPDATE jobs SET event_seq = event_seq + 1 … RETURNING``, which
    takes the job row's write lock, so concurrent writers (PostgreSQL) serialise on the job
    and sequences have no gaps or duplicates; the unique key (job_id, seq) enforces it.
    """
    seq = session.execute(
        update(Job)
        .where(Job.id == job_id)
        .values(event_seq=Job.event_seq + 1, version=Job.version + 1, updated_at=utcnow())
        .returning(Job.event_seq)
    ).scalar_one()
    session.add(JobEvent(job_id=job_id, seq=seq, kind=kind, payload=payload))
    return int(seq)


def append_events(session: Session, job_id: str, events: list[tuple[str, dict]]) -> int:
    """Append several events at once (one counter update); return the last ``seq``."""
    if not events:
        return 0
    n = len(events)
    last = session.execute(
        update(Job)
        .where(Job.id == job_id)
        .values(event_seq=Job.event_seq + n, version=Job.version + 1, updated_at=utcnow())
        .returning(Job.event_seq)
    ).scalar_one()
    first = int(last) - n + 1
    now = utcnow()
    session.execute(  # one executemany, no RETURNING (no ORM objects: nothing reads them back)
        insert(JobEvent.__table__),
        [{"job_id": job_id, "seq": first + i, "kind": k, "payload": p, "created_at": now}
         for i, (k, p) in enumerate(events)],
    )  # fmt: skip
    return int(last)


def events_after(session: Session, job_id: str, after: int, limit: int = 1000) -> list[JobEvent]:
    """Events with ``seq > after`` in order, at most ``limit``."""
    return list(
        session.scalars(
            select(JobEvent)
            .where(JobEvent.job_id == job_id, JobEvent.seq > after)
            .order_by(JobEvent.seq)
            .limit(limit)
        )
    )
