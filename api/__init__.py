"""The REST API (FastAPI): routers per resource under ``/v1``, auth, SSE progress."""
