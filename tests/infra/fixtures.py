"""Pytest fixtures for real Redis and PostgreSQL servers (a plugin: ``tests/conftest.py`` has
``pytest_plugins = ["tests.infra.fixtures"]``).

* ``redis_server`` — one :class:`~tests.infra.redis_server.RedisServer` per session;
* ``postgres_server`` — one :class:`~tests.infra.postgres_server.PostgresServer` per session;
* ``postgres_url`` — a fresh, empty database per test (dropped afterwards): its SQLAlchemy URL.

The servers start lazily, on first use, so test runs that need neither start neither. A
missing binary or a server that does not come up fails the test with the reason
(``pytest.fail``), never skips it: ``scripts/ensure_services.sh`` (run by ``make test``)
installs the binaries.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Iterator

import pytest

from tests.infra.postgres_server import PostgresServer
from tests.infra.redis_server import RedisServer, ServiceError


@pytest.fixture(scope="session")
def redis_server() -> Iterator[RedisServer]:
    """A running ``redis-server`` for the whole session (``.url``, ``.kill()``, ``.restart()``).

    A test that kills or stops it must restart it before it ends.
    """
    server, error = None, None
    try:
        server = RedisServer()
        server.start()
    except ServiceError as exc:
        error = str(exc)
    if error is not None:  # outside the except: the reason alone, no chained traceback
        if server is not None:
            server.close()
        pytest.fail(f"Redis test server unavailable: {error}", pytrace=False)
    try:
        yield server
    finally:
        server.close()


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[PostgresServer]:
    """A running PostgreSQL cluster for the whole session (``.url(db)``, ``.create_database``)."""
    server, error = None, None
    try:
        server = PostgresServer()
        server.start()
    except ServiceError as exc:
        error = str(exc)
    if error is not None:
        if server is not None:
            server.close()
        pytest.fail(f"PostgreSQL test server unavailable: {error}", pytrace=False)
    try:
        yield server
    finally:
        server.close()


def _database_name(request: pytest.FixtureRequest) -> str:
    """``t_<test name>_<random>``: unique, readable in the server log, at most 63 characters."""
    stem = re.sub(r"[^a-z0-9_]+", "_", request.node.name.lower()).strip("_")[:40]
    return f"t_{stem}_{uuid.uuid4().hex[:12]}"


@pytest.fixture
def postgres_url(postgres_server: PostgresServer, request: pytest.FixtureRequest) -> Iterator[str]:
    """The SQLAlchemy URL of a new, empty database of its own (dropped after the test)."""
    name = _database_name(request)
    try:
        url = postgres_server.create_database(name)
    except Exception as exc:
        url, error = None, f"{type(exc).__name__}: {exc}"
    if url is None:
        pytest.fail(f"CREATE DATABASE {name} failed: {error}", pytrace=False)
    yield url
    postgres_server.drop_database(name)
