"""The web dashboard: ``/ui`` (one HTML page) and its assets under ``/ui/assets/``.

The dashboard is plain HTML/JS/CSS (``api/ui/``), no build step. It talks to the public REST
API and the job event stream only, with the API key the user signs in with (kept in the
browser's session storage, sent as ``Authorization: Bearer``; the stream is read with
``fetch``, so the key never appears in a URL or a server log).

Caching: the page itself is ``no-cache`` with an ``ETag`` (the browser revalidates and gets
304 while nothing changed); it references every asset as ``/ui/assets/<name>?v=<hash>`` with
the hash of the asset's content, and an asset requested with its current hash is
``immutable`` for a year (a new release changes the hash, hence the URL). An asset without
the current hash is ``no-cache``. Every response carries a strict Content-Security-Policy
(same-origin scripts, styles, images and connections only) and ``nosniff``.
"""

from __future__ import annotations

import hashlib
from functools import cache, lru_cache
from pathlib import Path

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import RedirectResponse, Response

UI_DIR = Path(__file__).resolve().parents[1] / "ui"
#: Assets and their media types (nothing else under ``api/ui`` is served).
ASSETS = {
    "app.js": "text/javascript; charset=utf-8",
    "charts.js": "text/javascript; charset=utf-8",
    "forms.js": "text/javascript; charset=utf-8",
    "style.css": "text/css; charset=utf-8",
}
IMMUTABLE = "public, max-age=31536000, immutable"
REVALIDATE = "no-cache"
SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
        "connect-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
}

router = APIRouter(include_in_schema=False)


@cache
def _asset(name: str) -> tuple[bytes, str]:
    """``(content, sha256 prefix)`` of an asset (read once per process)."""
    data = (UI_DIR / name).read_bytes()
    return data, hashlib.sha256(data).hexdigest()[:16]


@lru_cache(maxsize=1)
def _page() -> tuple[bytes, str]:
    """The page with every ``{{asset:NAME}}`` replaced by its versioned URL, and its ETag."""
    html = (UI_DIR / "index.html").read_text(encoding="utf-8")
    for name in ASSETS:
        html = html.replace("{{asset:" + name + "}}", f"/ui/assets/{name}?v={_asset(name)[1]}")
    data = html.encode("utf-8")
    return data, '"' + hashlib.sha256(data).hexdigest()[:16] + '"'


def _not_modified(request: Request, etag: str) -> bool:
    tags = [t.strip() for t in request.headers.get("if-none-match", "").split(",")]
    return etag in tags or f"W/{etag}" in tags


@router.get("/")
def root_route() -> RedirectResponse:
    return RedirectResponse("/ui", status_code=307)


@router.get("/ui")
def ui_page_route(request: Request) -> Response:
    data, etag = _page()
    headers = {"Cache-Control": REVALIDATE, "ETag": etag, **SECURITY_HEADERS}
    if _not_modified(request, etag):
        return Response(status_code=304, headers=headers)
    return Response(data, media_type="text/html; charset=utf-8", headers=headers)


@router.get("/ui/assets/{name}")
def ui_asset_route(name: str, request: Request, v: str | None = None) -> Response:
    if name not in ASSETS:
        raise HTTPException(404, f"no dashboard asset '{name}'")
    data, digest = _asset(name)
    etag = f'"{digest}"'
    cache = IMMUTABLE if v == digest else REVALIDATE
    headers = {"Cache-Control": cache, "ETag": etag, **SECURITY_HEADERS}
    if _not_modified(request, etag):
        return Response(status_code=304, headers=headers)
    return Response(data, media_type=ASSETS[name], headers=headers)
