"""Documented error responses shared by the routers (OpenAPI ``responses=`` entries).

Every error but request validation (422, FastAPI's ``HTTPValidationError``) has the body
:class:`api.schemas.ErrorMessage` (``{"detail": "<what is wrong>"}``).
"""

from __future__ import annotations

from typing import Any

from api.schemas import ErrorMessage

Responses = dict[int | str, dict[str, Any]]

#: Every ``/v1`` route: no, a malformed or an unknown/revoked API key.
UNAUTHORIZED: Responses = {
    401: {
        "model": ErrorMessage,
        "description": "Missing or invalid API key (`Authorization: Bearer <key>`)",
        "headers": {"WWW-Authenticate": {"schema": {"type": "string"}, "description": "Bearer"}},
    }
}

#: Routes with a request body (the body-size middleware).
TOO_LARGE: Responses = {
    413: {"model": ErrorMessage, "description": "Request body larger than the server's limit"}
}


def not_found(what: str) -> Responses:
    """404 ``No such <what> of yours`` (another user's resource is 404 too)."""
    return {404: {"model": ErrorMessage, "description": f"No such {what} of yours"}}


def conflict(description: str) -> Responses:
    """409 with ``description``."""
    return {409: {"model": ErrorMessage, "description": description}}


#: Job submission: the running-jobs quota.
TOO_MANY_JOBS: Responses = {
    429: {"model": ErrorMessage, "description": "Too many active jobs (quota)"}
}

#: Tire upload: the stored-tires quota.
TOO_MANY_TIRES: Responses = {
    429: {"model": ErrorMessage, "description": "Too many stored tires (quota)"}
}

#: Synchronous simulation: concurrency, capacity and the wall-clock limit.
SIMULATION_LIMITS: Responses = {
    429: {"model": ErrorMessage, "description": "Too many simulations of yours running"},
    503: {
        "model": ErrorMessage,
        "description": "No simulation process became free, or the process died (retry)",
    },
    504: {
        "model": ErrorMessage,
        "description": "The simulation exceeded the wall-clock limit (it was stopped)",
    },
}

#: Conditional GET.
NOT_MODIFIED: Responses = {
    304: {
        "description": "Not modified (`If-None-Match` matches the ETag); no body",
        "headers": {"ETag": {"schema": {"type": "string"}, "description": 'W/"<id>-<version>"'}},
    }
}


def json_content(responses: Responses) -> Responses:
    """``responses`` with the ErrorMessage body declared as ``application/json`` explicitly.

    For routes whose ``response_class`` is not JSON (``text/plain``, ``text/event-stream``):
    FastAPI documents a ``model`` under the route's media type, but errors are always JSON.
    """
    out: Responses = {}
    for code, spec in responses.items():
        spec = dict(spec)
        if spec.pop("model", None) is not None:
            ref = {"$ref": f"#/components/schemas/{ErrorMessage.__name__}"}
            spec["content"] = {"application/json": {"schema": ref}}
        out[code] = spec
    return out
