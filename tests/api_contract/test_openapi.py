"""The committed ``openapi.json`` and ``clients/python`` are current; the document's conventions.

Conventions: unique operationIds without ``_route``, bearer security and a documented 401 on
every ``/v1`` route, JSON ``ErrorMessage`` bodies for 401/404/409/413/429 and FastAPI's
``HTTPValidationError`` for 422.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from api.main import create_app
from services.config import Settings

REPO_ROOT = Path(__file__).resolve().parents[2]
COMMITTED = REPO_ROOT / "openapi.json"
CLIENT_DIR = REPO_ROOT / "clients" / "python"
CLIENT_CONFIG = REPO_ROOT / "clients" / "openapi-client-config.yaml"
ERROR_REF = "#/components/schemas/ErrorMessage"
ERROR_CODES = ("404", "409", "413", "429")
METHODS = ("get", "put", "post", "delete", "patch", "head", "options")


@pytest.fixture(scope="module")
def document() -> dict:
    """The app's document after a JSON round trip (as a client reads it)."""
    app = create_app(Settings(database_url="sqlite://"), run_coordinator=False)
    return json.loads(json.dumps(app.openapi()))


def _operations(document: dict):
    for path, item in document["paths"].items():
        for method, op in item.items():
            if method in METHODS:
                yield path, method, op


def test_committed_document_is_current(document):
    """``openapi.json`` equals what the app serves (the client is generated from it)."""
    assert COMMITTED.exists(), "openapi.json missing: run scripts/export_openapi.py"
    committed = json.loads(COMMITTED.read_text(encoding="utf-8"))
    assert committed == document, (
        "openapi.json is stale: run `.venv/bin/python scripts/export_openapi.py` (and "
        "regenerate clients/python, see that script's docstring)"
    )


def test_operation_ids_unique_and_clean(document):
    """operationIds are unique and carry no ``_route`` suffix (they name client functions)."""
    ids = [op.get("operationId") for _, _, op in _operations(document)]
    assert all(ids), "an operation has no operationId"
    assert len(ids) == len(set(ids)), sorted(i for i in ids if ids.count(i) > 1)
    assert not [i for i in ids if i.endswith("_route")]


def test_v1_routes_need_the_bearer_key(document):
    """Every ``/v1`` route declares the bearer scheme and documents its 401."""
    schemes = document["components"]["securitySchemes"]
    bearer = [n for n, s in schemes.items() if s["type"] == "http" and s["scheme"] == "bearer"]
    assert bearer, schemes
    for path, method, op in _operations(document):
        if not path.startswith("/v1/"):
            continue
        names = {name for req in op.get("security", []) for name in req}
        assert names & set(bearer), f"{method.upper()} {path}: no bearer security"
        assert "401" in op["responses"], f"{method.upper()} {path}: 401 not documented"


def test_error_responses_reference_error_message(document):
    """404/409/413/429 (and 401) bodies are JSON ``ErrorMessage`` (also on non-JSON routes)."""
    seen = 0
    for path, method, op in _operations(document):
        for code, response in op["responses"].items():
            if code not in (*ERROR_CODES, "401"):
                continue
            seen += 1
            content = response.get("content", {})
            assert list(content) == ["application/json"], f"{method.upper()} {path} {code}"
            schema = content["application/json"]["schema"]
            assert schema == {"$ref": ERROR_REF}, f"{method.upper()} {path} {code}: {schema}"
    assert seen
    assert "ErrorMessage" in document["components"]["schemas"]


def test_validation_errors_are_documented(document):
    """Operations with parameters or a body document FastAPI's 422 ``HTTPValidationError``."""
    for path, method, op in _operations(document):
        if not (op.get("parameters") or op.get("requestBody")):
            continue
        schema = op["responses"]["422"]["content"]["application/json"]["schema"]
        assert schema == {"$ref": "#/components/schemas/HTTPValidationError"}, (method, path)


def test_generated_client_is_current(tmp_path):
    """``clients/python`` is what openapi-python-client generates from ``openapi.json``."""
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
    out = tmp_path / "python"
    subprocess.run(
        [sys.executable, "-m", "openapi_python_client", "generate", "--path", str(COMMITTED),
         "--config", str(CLIENT_CONFIG), "--output-path", str(out), "--overwrite"],
        check=True, capture_output=True, cwd=tmp_path, env=env, timeout=120,
    )  # fmt: skip
    skip = {".ruff_cache", "__pycache__"}

    def files(root: Path) -> dict[str, bytes]:
        return {
            str(p.relative_to(root)): p.read_bytes()
            for p in sorted(root.rglob("*"))
            if p.is_file() and not skip & set(p.relative_to(root).parts)
        }

    generated, committed = files(out), files(CLIENT_DIR)
    stale = sorted(k for k in generated.keys() | committed.keys()
                   if generated.get(k) != committed.get(k))  # fmt: skip
    assert not stale, (
        f"clients/python is stale ({', '.join(stale[:5])}): regenerate it, see the docstring "
        "of scripts/export_openapi.py"
    )
