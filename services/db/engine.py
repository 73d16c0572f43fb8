"""Engines and transactions: SQLite in WAL mode with a busy timeout, PostgreSQL as is.

SQLite notes: WAL lets readers run beside the one writer; ``busy_timeout`` makes a writer
wait instead of failing at once; and every write transaction starts with ``BEGIN IMMEDIATE``
so a read-then-write transaction takes the write lock up front (otherwise SQLite raises
SQLITE_BUSY on the upgrade *without* waiting). See SQLAlchemy's pysqlite notes, "Serializable
isolation / Savepoints / Transactional DDL". A read-only transaction
(:meth:`Database.read`) starts with a plain ``BEGIN`` instead: under WAL it never waits for
the writer, so polls stay fast while a job writes (issue 21).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

#: Milliseconds a SQLite writer waits for the lock.
SQLITE_BUSY_TIMEOUT_MS = 30_000
#: Connections a PostgreSQL engine keeps open (and as many more on demand).
POOL_SIZE = 20
#: Execution option of a read-only transaction (:meth:`Database.read`).
READ_ONLY = "tireopt_read_only"


def make_engine(url: str) -> Engine:
    """An engine for ``url``; SQLite gets WAL, a busy timeout, foreign keys and BEGIN IMMEDIATE."""
    if url.startswith("sqlite"):
        engine = create_engine(
            url,
            connect_args={"check_same_thread": False, "timeout": 30},
            pool_size=POOL_SIZE,
            max_overflow=POOL_SIZE,
        )

        @event.listens_for(engine, "connect")
        def _pragmas(dbapi_conn, _record) -> None:
            dbapi_conn.isolation_level = None  # we issue BEGIN ourselves
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_TIMEOUT_MS}")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        @event.listens_for(engine, "begin")
        def _begin(conn) -> None:
            read = conn.get_execution_options().get(READ_ONLY, False)
            conn.exec_driver_sql("BEGIN" if read else "BEGIN IMMEDIATE")

        return engine
    # a server's connections: the API's worker threads (40), its SSE readers and the
    # coordinator share one pool; SQLAlchemy's default of 5 (+10 overflow) made 20 polling
    # dashboards queue for a connection (issue 21, benchmarks/bench_api_load.py)
    return create_engine(url, pool_pre_ping=True, pool_size=POOL_SIZE, max_overflow=POOL_SIZE)


class Database:
    """An engine plus a session factory; ``with db.transaction() as s:`` commits or rolls back."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.engine = make_engine(url)
        self._sessions = sessionmaker(self.engine, expire_on_commit=False)

    @contextmanager
    def transaction(self) -> Iterator[Session]:
        """One transaction: commit on success, roll back on any exception."""
        with self._sessions() as session, session.begin():
            yield session

    @contextmanager
    def read(self) -> Iterator[Session]:
        """A read-only transaction: no write lock (SQLite: deferred ``BEGIN``); a write in it
        is an error on SQLite (it would need the lock it did not take) and is rolled back."""
        with self._sessions() as session:  # closing ends the transaction (a rollback), and
            # leaves the objects read detached but loaded (a rollback would expire them)
            session.connection(execution_options={READ_ONLY: True})
            yield session

    def dispose(self) -> None:
        self.engine.dispose()
