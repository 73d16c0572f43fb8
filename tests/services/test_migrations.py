"""Alembic migrations: the migrated schema equals ``Base.metadata`` and round-trips.

Parametrised over database back-ends (``BACKENDS``): a SQLite file, and a fresh database on
the real PostgreSQL test server (``postgres_url`` of ``tests/infra/fixtures.py``).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Engine, create_engine, inspect, pool
from sqlalchemy.exc import IntegrityError

from services.db import migrate
from services.db.migrate import (
    alembic_config,
    current_revision,
    downgrade,
    ensure_schema,
    upgrade,
)
from services.db.models import Base

BACKENDS = ["sqlite", "postgresql"]
HEAD = "0003"
APP_TABLES = set(Base.metadata.tables)


def _make_url(backend: str, request: pytest.FixtureRequest, tmp_path: Path) -> str:
    if backend == "sqlite":
        return f"sqlite:///{tmp_path / 'migrations.db'}"
    if backend == "postgresql":
        return request.getfixturevalue("postgres_url")
    raise ValueError(f"unknown backend {backend!r}")


@pytest.fixture(params=BACKENDS)
def db_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh, empty database of each back-end."""
    return _make_url(request.param, request, tmp_path)


@pytest.fixture
def engine(db_url: str) -> Iterator[Engine]:
    """A plain engine on ``db_url`` (no pooling, so nothing holds the file open)."""
    eng = create_engine(db_url, poolclass=pool.NullPool)
    yield eng
    eng.dispose()


def _schema_diff(engine: Engine) -> list:
    with engine.connect() as conn:
        return compare_metadata(MigrationContext.configure(conn), Base.metadata)


def _app_tables(engine: Engine) -> set[str]:
    return set(inspect(engine).get_table_names()) - {"alembic_version"}


def test_single_head_is_0003() -> None:
    script = ScriptDirectory.from_config(alembic_config("sqlite://"))
    assert script.get_heads() == [HEAD]
    assert migrate.MIGRATIONS_DIR.joinpath("env.py").is_file()


def test_upgrade_matches_models(db_url: str, engine: Engine) -> None:
    upgrade(db_url)
    assert _app_tables(engine) == APP_TABLES
    assert _schema_diff(engine) == []


def test_schema_diff_detects_missing_index(db_url: str, engine: Engine) -> None:
    """Guard of the test above: comparing really sees indexes (and so would fail)."""
    upgrade(db_url)
    with engine.begin() as conn:
        conn.exec_driver_sql("DROP INDEX ix_individual_job_gen_status")
    diff = _schema_diff(engine)
    assert [d[0] for d in diff] == ["add_index"]
    assert diff[0][1].name == "ix_individual_job_gen_status"


def test_downgrade_to_base_and_upgrade_again(db_url: str, engine: Engine) -> None:
    upgrade(db_url)
    upgrade(db_url)  # already at head: a no-op
    assert current_revision(db_url) == HEAD
    assert _schema_diff(engine) == []

    downgrade(db_url, "base")
    assert _app_tables(engine) == set()
    assert current_revision(db_url) is None

    upgrade(db_url)
    assert current_revision(db_url) == HEAD
    assert _schema_diff(engine) == []


def test_current_revision(db_url: str) -> None:
    assert current_revision(db_url) is None
    ensure_schema(db_url)
    assert current_revision(db_url) == HEAD


@pytest.mark.parametrize("db_url", ["sqlite"], indirect=True)
def test_sqlite_is_wal_after_upgrade(db_url: str, engine: Engine) -> None:
    upgrade(db_url)
    with engine.connect() as conn:
        assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"


def test_env_falls_back_to_environment_url(db_url: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without ``sqlalchemy.url`` in the config, env.py uses ``TIREOPT_DATABASE_URL``."""
    monkeypatch.setenv("TIREOPT_DATABASE_URL", db_url)
    config = Config()
    config.set_main_option("script_location", str(migrate.MIGRATIONS_DIR))
    command.upgrade(config, "head")
    assert current_revision(db_url) == HEAD


def test_individual_unique_constraint_enforced(db_url: str, engine: Engine) -> None:
    upgrade(db_url)
    t = Base.metadata.tables
    individual = {
        "job_id": "job-1",
        "generation": 0,
        "index": 3,
        "genome": [0.5],
        "cvs": {"x": 0.5},
        "status": "PENDING",
    }
    with engine.begin() as conn:
        user_id = conn.execute(t["users"].insert().values(name="alice")).inserted_primary_key[0]
        conn.execute(
            t["jobs"]
            .insert()
            .values(id="job-1", owner_id=user_id, status="QUEUED", spec={}, seed=1)
        )
        conn.execute(t["individuals"].insert().values(**individual))
        # Same job and generation, another index: allowed.
        conn.execute(t["individuals"].insert().values(**{**individual, "index": 4}))
    with pytest.raises(IntegrityError), engine.begin() as conn:
        conn.execute(t["individuals"].insert().values(**individual))
    with engine.connect() as conn:
        count = conn.exec_driver_sql("SELECT count(*) FROM individuals").scalar()
    assert count == 2


def test_0002_keeps_the_rows_of_a_0001_database(db_url: str, engine: Engine) -> None:
    """Upgrading a database with jobs from revision 0001 keeps every row (the new columns
    are NULL: a plain job's meaning), and downgrading back to 0001 keeps them too."""
    upgrade(db_url, "0001")
    with engine.begin() as conn:
        conn.exec_driver_sql("INSERT INTO users (id, name, created_at) VALUES (1, 'alice', "
                             "'2026-12-13 00:00:00+00:00')")  # fmt: skip
        conn.exec_driver_sql(
            "INSERT INTO jobs (id, owner_id, status, spec, seed, version, event_seq, "
            "evaluations, created_at, updated_at) VALUES ('job-1', 1, 'COMPLETED', '{}', 7, 1, "
            "0, 1, '2026-12-13 00:00:00+00:00', '2026-12-13 00:00:00+00:00')"
        )
        conn.exec_driver_sql(
            "INSERT INTO generations (job_id, number, status, size, optimizer_state, created_at)"
            " VALUES ('job-1', 0, 'EVALUATED', 1, '{}', '2026-12-13 00:00:00+00:00')"
        )
        conn.exec_driver_sql(
            "INSERT INTO individuals (job_id, generation, index, genome, cvs, omc, error, "
            "status, attempt) VALUES ('job-1', 0, 0, '[0.5]', '{\"x\": 0.5}', '[1.5]', 2.5, "
            "'DONE', 1)".replace("index,", '"index",')
        )
    upgrade(db_url)
    assert current_revision(db_url) == HEAD
    with engine.connect() as conn:
        row = conn.exec_driver_sql(
            "SELECT error, status, scope, meta_error, meta_omc FROM individuals"
        ).one()
        gen = conn.exec_driver_sql("SELECT size, surrogate FROM generations").one()
    assert tuple(row) == (2.5, "DONE", None, None, None)
    assert tuple(gen) == (1, None)
    downgrade(db_url, "0001")
    with engine.connect() as conn:
        assert conn.exec_driver_sql("SELECT error, status FROM individuals").one() == (2.5, "DONE")
        assert conn.exec_driver_sql("SELECT count(*) FROM jobs").scalar() == 1
    assert _schema_diff(engine) != []  # 0001 lacks the new columns: the guard sees it
