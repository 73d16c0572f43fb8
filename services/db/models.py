"""SQLAlchemy 2 tables of the service (portable between SQLite and PostgreSQL).

The database is the only source of truth: the coordinator keeps no state in memory that a
restart could lose (``docs/architecture.md``, "Service"). Every table uses portable column
types only (``JSON`` is TEXT on SQLite and JSON on PostgreSQL; times are timezone-aware UTC).

State machines (``services/states.py``):

* job: QUEUED → RUNNING → COMPLETED | FAILED; QUEUED/RUNNING → CANCELLING → CANCELLED
* generation: EVALUATING → EVALUATED
* individual: PENDING → LEASED(owner, expiry, attempt) → DONE | INVALID | ABANDONED

Units inside JSON columns are SI (CVs in catalogue units, OMC as :mod:`sim.omc` defines them).
"""

from __future__ import annotations

from datetime import UTC, datetime

from sqlalchemy import (
    JSON,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column
from sqlalchemy.types import TypeDecorator


def utcnow() -> datetime:
    """Timezone-aware current UTC time (the one clock of the service)."""
    return datetime.now(UTC)


class UTCDateTime(TypeDecorator):
    """``DateTime(timezone=True)`` that always reads back timezone-aware UTC.

    PostgreSQL keeps the offset; SQLite stores the text without it and returns naive values.
    Every stored time is UTC (:func:`utcnow`), so a naive value read back is UTC too.
    """

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_result_value(self, value: datetime | None, dialect) -> datetime | None:
        if value is not None and value.tzinfo is None:
            return value.replace(tzinfo=UTC)
        return value


class Base(DeclarativeBase):
    """Declarative base; ``Base.metadata`` is what the Alembic migrations build."""


class User(Base):
    __tablename__ = "users"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(64), unique=True)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)


class ApiKey(Base):
    """An API key: only a SHA-256 hash and a lookup prefix are stored, never the key."""

    __tablename__ = "api_keys"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    prefix: Mapped[str] = mapped_column(String(16), unique=True)
    key_hash: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)
    revoked_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class Tire(Base):
    """An uploaded ``.tir`` file: raw text plus the parsed MF parameters (SI)."""

    __tablename__ = "tires"

    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(200))
    mf_version: Mapped[str] = mapped_column(String(8))
    raw_text: Mapped[str] = mapped_column(Text)
    parameters: Mapped[dict] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Vehicle(Base):
    """A stored vehicle (``sim.vehicle.parameters.VehicleParameters`` as JSON, SI)."""

    __tablename__ = "vehicles"

    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(200))
    parameters: Mapped[dict] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Job(Base):
    """An optimization job: the validated spec, its state and, when finished, its result.

    ``version`` increases with every change a reader can see (the ``ETag``); ``event_seq``
    is the last sequence number of :class:`JobEvent` rows of this job. ``context`` holds the
    resolved evaluation context (base tire parameters, vehicle, maneuvers, OMC, CVs) and
    ``objective`` the targets, weights and ranges (ranges appear once generation 0 is told).
    ``lease_owner``/``lease_expires_at`` let several coordinators share jobs (one owner).
    """

    __tablename__ = "jobs"

    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    name: Mapped[str | None] = mapped_column(String(200), nullable=True)
    status: Mapped[str] = mapped_column(String(16), index=True)
    spec: Mapped[dict] = mapped_column(JSON)
    seed: Mapped[int] = mapped_column(Integer)
    version: Mapped[int] = mapped_column(Integer, default=1)
    event_seq: Mapped[int] = mapped_column(Integer, default=0)
    context: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    objective: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    result: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    error_message: Mapped[str | None] = mapped_column(Text, nullable=True)
    evaluations: Mapped[int] = mapped_column(Integer, default=0)
    lease_owner: Mapped[str | None] = mapped_column(String(100), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    updated_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Generation(Base):
    """One generation; ``optimizer_state`` is the optimizer's JSON state right after the ask
    that created it, so telling it (again, after a crash) is deterministic."""

    __tablename__ = "generations"
    __table_args__ = (UniqueConstraint("job_id", "number", name="uq_generation_job_number"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    job_id: Mapped[str] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), index=True)
    number: Mapped[int] = mapped_column(Integer)
    status: Mapped[str] = mapped_column(String(16))
    size: Mapped[int] = mapped_column(Integer)
    optimizer_state: Mapped[str] = mapped_column(Text)
    best_error: Mapped[float | None] = mapped_column(Float, nullable=True)
    median_error: Mapped[float | None] = mapped_column(Float, nullable=True)
    mutation_rate: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: The job driver's record of the generation (a meta-model-assisted job's step, check and
    #: counts, :mod:`analysis.drivers.surrogate`); None for drivers without one.
    surrogate: Mapped[dict | None] = mapped_column(JSON, nullable=True)
    #: Composite strategies (``auto``, ``ga+lsq``; :mod:`ga.auto`): the phase that asked the
    #: generation (start, global, local) and, in the local phase, its least-squares start.
    phase: Mapped[str | None] = mapped_column(String(16), nullable=True)
    lsq_start: Mapped[int | None] = mapped_column(Integer, nullable=True)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)
    evaluated_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class Individual(Base):
    """One design of a generation and, once evaluated, its OMC and error.

    ``genome`` is the design vector the optimizer asked for (SI, order of the job's design
    variables), ``cvs`` the same as ``{name: value}``. ``omc`` is a list in the order of the
    job's OMC names with ``None`` for a missing criterion. Results are first-writer-wins: a
    result is written only while the row is not DONE/INVALID/ABANDONED/MODELED.

    ``scope`` is what an evaluation of the row simulates: None every OMC of the job, else the
    criteria the job's driver named for it (``context["scopes"]``; the other columns stay
    None). ``meta_error`` and ``meta_omc`` are a driver's model's error and OMC of the row
    (simulated where the simulator gave them, predicted otherwise).
    """

    __tablename__ = "individuals"
    __table_args__ = (
        UniqueConstraint("job_id", "generation", "index", name="uq_individual_job_gen_index"),
        Index("ix_individual_job_gen_status", "job_id", "generation", "status"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    job_id: Mapped[str] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"))
    generation: Mapped[int] = mapped_column(Integer)
    index: Mapped[int] = mapped_column(Integer)
    genome: Mapped[list] = mapped_column(JSON)
    cvs: Mapped[dict] = mapped_column(JSON)
    omc: Mapped[list | None] = mapped_column(JSON, nullable=True)
    error: Mapped[float | None] = mapped_column(Float, nullable=True)
    status: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str | None] = mapped_column(Text, nullable=True)
    attempt: Mapped[int] = mapped_column(Integer, default=0)
    lease_owner: Mapped[str | None] = mapped_column(String(100), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    started_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    eval_s: Mapped[float | None] = mapped_column(Float, nullable=True)
    scope: Mapped[str | None] = mapped_column(String(16), nullable=True)
    meta_error: Mapped[float | None] = mapped_column(Float, nullable=True)
    meta_omc: Mapped[list | None] = mapped_column(JSON, nullable=True)


class JobEvent(Base):
    """Append-only event log of a job; ``seq`` is monotonic per job (1, 2, …, no gaps).

    ``kind``: ``status`` (job state change), ``individual`` (an individual's fitness, once
    known), ``generation`` (a generation's summary). Written in the same transaction as the
    change it describes; polling (``?after=seq``) and the SSE stream read this table.
    """

    __tablename__ = "job_events"
    __table_args__ = (UniqueConstraint("job_id", "seq", name="uq_job_event_seq"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    job_id: Mapped[str] = mapped_column(ForeignKey("jobs.id", ondelete="CASCADE"), index=True)
    seq: Mapped[int] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(16))
    payload: Mapped[dict] = mapped_column(JSON)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime(), default=utcnow)
