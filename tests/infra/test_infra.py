"""The test servers themselves: real Redis and real PostgreSQL start, answer and clean up."""

from __future__ import annotations

import pytest
import redis
from sqlalchemy import Column, Integer, MetaData, String, Table, create_engine, inspect, pool
from sqlalchemy.engine import make_url

from tests.infra.postgres_server import PostgresServer
from tests.infra.redis_server import RedisServer


def _client(server: RedisServer) -> redis.Redis:
    return redis.Redis.from_url(server.url, socket_timeout=5, socket_connect_timeout=5)


def test_redis_answers_with_noeviction_and_no_persistence(redis_server: RedisServer) -> None:
    assert redis_server.url == f"redis://127.0.0.1:{redis_server.port}/0"
    client = _client(redis_server)
    try:
        assert client.ping()
        config = {
            **client.config_get("maxmemory-policy"),
            **client.config_get("save"),
            **client.config_get("appendonly"),
            **client.config_get("bind"),
        }
        assert config == {
            "maxmemory-policy": "noeviction",
            "save": "",
            "appendonly": "no",
            "bind": "127.0.0.1",
        }
    finally:
        client.close()


def test_redis_restart_keeps_url_and_loses_data(redis_server: RedisServer) -> None:
    url = redis_server.url
    client = _client(redis_server)
    try:
        client.set("tireopt:probe", "1")
        assert client.get("tireopt:probe") == b"1"
    finally:
        client.close()

    redis_server.restart()
    assert redis_server.url == url
    client = _client(redis_server)
    try:
        assert client.ping()
        assert client.get("tireopt:probe") is None  # nothing persisted
        assert client.dbsize() == 0
    finally:
        client.close()


def test_redis_kill_then_restart(redis_server: RedisServer) -> None:
    url = redis_server.url
    pid = redis_server.proc.pid
    try:
        redis_server.kill()
        assert not redis_server.running
        assert not redis_server.ping(timeout_s=0.5)
    finally:
        redis_server.restart()
    assert redis_server.url == url
    assert redis_server.proc.pid != pid
    assert redis_server.ping()


def test_redis_server_close_removes_everything() -> None:
    server = RedisServer().start()
    proc, directory = server.proc, server.directory
    assert server.ping()
    server.close()
    assert proc.poll() is not None
    assert not directory.exists()


def _table_names(url: str) -> list[str]:
    engine = create_engine(url, poolclass=pool.NullPool)
    try:
        return inspect(engine).get_table_names()
    finally:
        engine.dispose()


#: Database names the ``postgres_url`` tests below saw, in order.
_SEEN_DATABASES: list[str] = []


@pytest.mark.parametrize("run", ["first", "second"])
def test_postgres_url_is_a_fresh_database_per_test(
    postgres_server: PostgresServer, postgres_url: str, run: str
) -> None:
    """Both runs create the same table: each must find its database empty."""
    url = make_url(postgres_url)
    assert (url.drivername, url.host, url.port) == (
        "postgresql+psycopg",
        "127.0.0.1",
        postgres_server.port,
    )
    assert url.username == "postgres"
    assert _table_names(postgres_url) == []
    _create_and_fill(postgres_url)
    assert _table_names(postgres_url) == ["probe"]
    _SEEN_DATABASES.append(url.database)
    if run == "second" and len(_SEEN_DATABASES) == 2:
        first, second = _SEEN_DATABASES
        assert first != second
        with postgres_server.connect() as conn:
            names = {r[0] for r in conn.execute("SELECT datname FROM pg_database")}
        assert second in names
        assert first not in names  # dropped at the end of its test


def test_postgres_two_databases_are_distinct(
    postgres_server: PostgresServer, postgres_url: str
) -> None:
    other = postgres_server.create_database("t_infra_other_db")
    try:
        assert make_url(other).database == "t_infra_other_db" != make_url(postgres_url).database
        _create_and_fill(postgres_url)
        assert _table_names(other) == []  # a table in one is not in the other
    finally:
        postgres_server.drop_database("t_infra_other_db")


def _create_and_fill(url: str) -> None:
    metadata = MetaData()
    probe = Table(
        "probe",
        metadata,
        Column("id", Integer, primary_key=True),
        Column("name", String(20), nullable=False, unique=True),
    )
    engine = create_engine(url, poolclass=pool.NullPool)
    try:
        metadata.create_all(engine)
        with engine.begin() as conn:
            conn.execute(probe.insert(), [{"name": "alpha"}, {"name": "beta"}])
        with engine.connect() as conn:
            rows = conn.execute(probe.select().order_by(probe.c.id)).all()
            version = conn.exec_driver_sql("SHOW server_version").scalar()
            fsync = conn.exec_driver_sql("SHOW fsync").scalar()
        assert [(r.id, r.name) for r in rows] == [(1, "alpha"), (2, "beta")]
        assert int(version.split(".")[0]) >= 15
        assert fsync == "off"
    finally:
        engine.dispose()


def test_postgres_server_runs_unprivileged_and_cleans_up() -> None:
    with PostgresServer() as server:
        base = server.base
        with server.connect() as conn:
            user = conn.execute("SELECT current_user").fetchone()[0]
            data_directory = conn.execute("SHOW data_directory").fetchone()[0]
        assert user == "postgres"
        assert data_directory == str(server.data_dir)
        assert server.data_dir.stat().st_uid != 0  # the server never runs as root
    assert not server.running
    assert not base.exists()
