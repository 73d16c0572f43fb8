"""Fixtures of the dashboard tests: a real ``tireopt serve`` and headless Debian Chromium.

The browser is the system's ``/usr/bin/chromium`` (Debian packages ``chromium`` and
``chromium-driver``, installed by ``scripts/ensure_services.sh``), driven by Playwright's
Python API with ``executable_path`` (no Playwright browser download). A missing browser is a
failure, not a skip. Screenshots are written to ``tests/ui/artifacts/`` (the README shows
them; CI keeps them as artefacts).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from tests.api.server import ServeProcess

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parent / "artifacts"


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ServeProcess]:
    """API + embedded coordinator + 2 local workers on its own SQLite file."""
    srv = ServeProcess(tmp_path_factory.mktemp("ui"), workers=2).start()
    try:
        yield srv
    finally:
        srv.kill()


@pytest.fixture(scope="module")
def keys(server) -> dict[str, str]:
    return server.create_keys("alice", "bob")


@pytest.fixture(scope="module")
def alice_http(server, keys) -> Iterator[httpx.Client]:
    with server.client(keys["alice"]) as c:
        yield c


@pytest.fixture(scope="module")
def browser() -> Iterator:
    from playwright.sync_api import sync_playwright

    assert CHROMIUM.exists(), f"{CHROMIUM} missing: run scripts/ensure_services.sh"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                              args=["--no-sandbox", "--disable-gpu"])  # fmt: skip
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def page(browser):
    """A fresh browser context (own session storage) at a laptop's viewport."""
    ctx = browser.new_context(viewport={"width": 1440, "height": 900}, accept_downloads=True)
    pg = ctx.new_page()
    pg.set_default_timeout(30_000)
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    yield pg
    ctx.close()
    assert not errors, f"JavaScript errors on the page: {errors}"


def sign_in(page, server: ServeProcess, key: str) -> None:
    page.goto(f"{server.url}/ui#/login")
    page.fill("#api-key", key)
    page.click("#login-form button[type=submit]")
    page.wait_for_selector("#job-rows", state="attached")


def screenshot(page, name: str) -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    path = ARTIFACTS / name
    page.screenshot(path=str(path), full_page=True)
    return path
