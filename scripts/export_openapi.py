"""Write the API's OpenAPI document to ``openapi.json`` at the repository root (no server).

The document is ``create_app(...).openapi()`` with sorted keys and an indent of 2, so that a
change to the API shows up as a readable diff; ``tests/api_contract/test_openapi.py`` fails
when the committed file is stale.

Regenerate the document and the Python client (``clients/python``) after changing ``api/``::

    .venv/bin/python scripts/export_openapi.py
    .venv/bin/openapi-python-client generate --path openapi.json \\
        --config clients/openapi-client-config.yaml --output-path clients/python --overwrite

``--check`` only compares (exit status 1 if ``openapi.json`` is stale); ``--output PATH``
writes elsewhere.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = REPO_ROOT / "openapi.json"


def openapi_document() -> dict:
    """The app's OpenAPI document (building the app touches no database)."""
    if str(REPO_ROOT) not in sys.path:
        sys.path.insert(0, str(REPO_ROOT))
    from api.main import create_app
    from services.config import Settings

    app = create_app(Settings(database_url="sqlite://"), run_coordinator=False)
    return app.openapi()


def render(document: dict) -> str:
    """The file's text: sorted keys, indent 2, UTF-8 characters kept, final newline."""
    return json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="file to write")
    parser.add_argument("--check", action="store_true", help="only compare; 1 if stale")
    args = parser.parse_args(argv)
    text = render(openapi_document())
    if args.check:
        current = args.output.read_text(encoding="utf-8") if args.output.exists() else None
        if current != text:
            print(f"{args.output} is stale: run scripts/export_openapi.py", file=sys.stderr)
            return 1
        print(f"{args.output} is current")
        return 0
    args.output.write_text(text, encoding="utf-8")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
