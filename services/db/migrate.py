"""Run the Alembic migrations in ``migrations/`` programmatically (there is no ``alembic.ini``).

The server calls :func:`ensure_schema` at start-up; tests and operators use
:func:`upgrade`, :func:`downgrade` and :func:`current_revision`.
"""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from sqlalchemy import create_engine, pool

#: The repository's Alembic script directory.
MIGRATIONS_DIR = Path(__file__).resolve().parents[2] / "migrations"


def alembic_config(url: str) -> Config:
    """An Alembic config for ``url`` with ``script_location`` = the repo's ``migrations/``."""
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS_DIR))
    # ``%`` is the ConfigParser interpolation character (e.g. URL-encoded passwords).
    config.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return config


def upgrade(url: str, revision: str = "head") -> None:
    """Upgrade the database at ``url`` to ``revision`` (a no-op if it is already there).

    On SQLite the database is then switched to WAL mode (persistent, and what
    :func:`services.db.engine.make_engine` sets on every connection anyway).
    """
    command.upgrade(alembic_config(url), revision)
    if url.startswith("sqlite"):
        engine = create_engine(url, poolclass=pool.NullPool)
        try:
            with engine.connect() as conn:
                conn.exec_driver_sql("PRAGMA journal_mode=WAL")
        finally:
            engine.dispose()


def downgrade(url: str, revision: str) -> None:
    """Downgrade the database at ``url`` to ``revision`` (``"base"`` drops every table)."""
    command.downgrade(alembic_config(url), revision)


def current_revision(url: str) -> str | None:
    """The revision the database at ``url`` is at, or ``None`` if it was never migrated."""
    engine = create_engine(url, poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()


def ensure_schema(url: str) -> None:
    """Bring the database at ``url`` up to the latest schema (server start-up)."""
    upgrade(url, "head")
