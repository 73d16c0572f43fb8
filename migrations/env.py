"""Alembic environment, configured programmatically (there is no ``alembic.ini``).

The database URL is, in order: the ``sqlalchemy.url`` main option of the Alembic config
(set by :func:`services.db.migrate.alembic_config`), the ``TIREOPT_DATABASE_URL``
environment variable, ``sqlite:///tireopt.db``. Migrations use a plain engine (not
:func:`services.db.engine.make_engine`, whose SQLite listeners issue ``BEGIN IMMEDIATE``
themselves and would fight Alembic's own transaction handling). ``render_as_batch`` makes
``ALTER`` operations work on SQLite (copy-and-move); it is harmless on PostgreSQL.
"""

from __future__ import annotations

import os

from alembic import context
from sqlalchemy import create_engine, pool

from services.db.models import Base

DEFAULT_URL = "sqlite:///tireopt.db"

config = context.config
target_metadata = Base.metadata


def database_url() -> str:
    """The URL to migrate: config option, else ``TIREOPT_DATABASE_URL``, else the default."""
    return (
        config.get_main_option("sqlalchemy.url")
        or os.environ.get("TIREOPT_DATABASE_URL")
        or DEFAULT_URL
    )


def run_migrations_offline() -> None:
    """Emit the SQL to stdout instead of running it (``alembic upgrade --sql``)."""
    context.configure(
        url=database_url(),
        target_metadata=target_metadata,
        literal_binds=True,
        dialect_opts={"paramstyle": "named"},
        render_as_batch=True,
        compare_type=True,
    )
    with context.begin_transaction():
        context.run_migrations()


def run_migrations_online() -> None:
    """Run the migrations on a fresh plain engine (no pool, closed afterwards)."""
    engine = create_engine(database_url(), poolclass=pool.NullPool)
    try:
        with engine.connect() as connection:
            context.configure(
                connection=connection,
                target_metadata=target_metadata,
                render_as_batch=True,
                compare_type=True,
            )
            with context.begin_transaction():
                context.run_migrations()
    finally:
        engine.dispose()


if context.is_offline_mode():
    run_migrations_offline()
else:
    run_migrations_online()
