"""Fixtures of the end-to-end API tests: real ``tireopt serve`` subprocesses.

One server per test module (module scope) keeps the cost of a fresh process (start-up and
loading the numba kernels at the first simulation) to once per module; tests that must kill
a server start their own with :func:`make_server`. Every server is SIGKILLed at teardown.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import httpx
import pytest

from tests.api.server import ServeProcess
from tests.paths import MF52_TIR


@pytest.fixture(scope="module")
def make_server(tmp_path_factory) -> Iterator[Callable[..., ServeProcess]]:
    """``make_server(name, **kw)``: a started :class:`ServeProcess` in a fresh directory;
    all of them are killed when the module ends."""
    servers: list[ServeProcess] = []

    def make(name: str = "serve", **kw) -> ServeProcess:
        server = ServeProcess(tmp_path_factory.mktemp(name), **kw)
        servers.append(server)
        return server.start()

    try:
        yield make
    finally:
        for server in servers:
            server.kill()


@pytest.fixture(scope="module")
def server(make_server) -> ServeProcess:
    """The module's server: API + embedded coordinator + 2 local workers, own SQLite file."""
    return make_server()


@pytest.fixture(scope="module")
def keys(server) -> dict[str, str]:
    """API keys of users ``alice`` and ``bob`` (``tireopt keys create``)."""
    return server.create_keys("alice", "bob")


@pytest.fixture(scope="module")
def alice(server, keys) -> Iterator[httpx.Client]:
    with server.client(keys["alice"]) as c:
        yield c


@pytest.fixture(scope="module")
def bob(server, keys) -> Iterator[httpx.Client]:
    with server.client(keys["bob"]) as c:
        yield c


@pytest.fixture(scope="module")
def anon(server) -> Iterator[httpx.Client]:
    """A client without an API key."""
    with server.client() as c:
        yield c


@pytest.fixture(scope="module")
def base_tire(alice) -> dict:
    """Alice's upload of the MF 5.2 sample tire (``POST /v1/tires``): the ``TireOut`` JSON."""
    r = alice.post("/v1/tires", json={"name": "mf52 sample", "tir": MF52_TIR.read_text()})
    assert r.status_code == 201, r.text
    return r.json()
