"""Logging of the service processes: ``text`` for people, ``json`` for log collectors.

:func:`configure_logging` replaces the root logger's handlers by one stderr handler with

* :class:`JsonFormatter` — one JSON object per line: ``ts`` (ISO 8601 UTC, milliseconds),
  ``level``, ``logger``, ``message`` and, when the record carries them (``log.info(...,
  extra={"job_id": ..., "generation": ...})``), ``job_id``, ``generation`` and ``worker``;
  ``exc`` holds the formatted traceback of ``log.exception``;
* :class:`TextFormatter` — ``<time> <LEVEL> <logger> <message>`` followed by the same context
  fields as ``key=value``.

Warnings (``warnings.warn``) are captured into the ``py.warnings`` logger, so they come out in
the same format.

``tireopt serve``, ``tireopt coordinator`` and ``tireopt worker`` call it with
``TIREOPT_LOG_LEVEL`` and ``TIREOPT_LOG_FORMAT`` (:class:`services.config.Settings`). Uvicorn
is started with ``log_config=None`` so its loggers propagate here; the Celery worker connects
:func:`install_celery_hook` to ``celery.signals.setup_logging``, which stops Celery from
installing its own handlers (a connected receiver means "logging is configured").
"""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Callable
from datetime import UTC, datetime
from typing import Any, TextIO

#: Record attributes copied into the output when present (``extra=`` of the log call).
CONTEXT_FIELDS = ("job_id", "generation", "worker")

#: Marks the handler this module installed (so a second call replaces it, not adds one).
_HANDLER_FLAG = "_tireopt_handler"


def _context(record: logging.LogRecord) -> dict[str, Any]:
    """The :data:`CONTEXT_FIELDS` the record carries (``None`` values omitted)."""
    out = {}
    for name in CONTEXT_FIELDS:
        value = getattr(record, name, None)
        if value is not None:
            out[name] = value
    return out


class JsonFormatter(logging.Formatter):
    """One JSON object per record, on one line (newlines inside values are escaped)."""

    def format(self, record: logging.LogRecord) -> str:
        ts = datetime.fromtimestamp(record.created, UTC)
        doc: dict[str, Any] = {
            "ts": ts.isoformat(timespec="milliseconds").replace("+00:00", "Z"),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
        }
        doc.update(_context(record))
        if record.exc_info:
            doc["exc"] = self.formatException(record.exc_info)
        if record.stack_info:
            doc["stack"] = self.formatStack(record.stack_info)
        return json.dumps(doc, ensure_ascii=False, default=str)


class TextFormatter(logging.Formatter):
    """``%(asctime)s %(levelname)s %(name)s %(message)s`` plus ``job_id=… generation=…``."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(name)s %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        text = super().format(record)
        ctx = _context(record)
        if not ctx:
            return text
        head, sep, tail = text.partition("\n")  # keep a traceback below the first line
        fields = " ".join(f"{k}={v}" for k, v in ctx.items())
        return f"{head} [{fields}]{sep}{tail}"


class _WorkerField(logging.Filter):
    """Sets ``record.worker`` (if the call did not) from a callable, evaluated per record, so
    forked pool processes report their own pid."""

    def __init__(self, worker: Callable[[], str]) -> None:
        super().__init__()
        self.worker = worker

    def filter(self, record: logging.LogRecord) -> bool:
        if getattr(record, "worker", None) is None:
            record.worker = self.worker()
        return True


def _level(level: int | str) -> int:
    if isinstance(level, int):
        return level
    value = logging.getLevelName(str(level).strip().upper())
    if not isinstance(value, int):
        raise ValueError(f"log level: unknown level '{level}' (DEBUG, INFO, WARNING, ERROR)")
    return value


def configure_logging(
    level: int | str = "INFO",
    json_format: bool = False,
    *,
    worker: str | Callable[[], str] | None = None,
    stream: TextIO | None = None,
) -> logging.Handler:
    """Route every log record through one stderr handler in the chosen format.

    Parameters
    ----------
    level:
        Root level, a name (``"info"``, case-insensitive) or a number.
    json_format:
        :class:`JsonFormatter` if true, else :class:`TextFormatter`.
    worker:
        A name (or a callable returning it, evaluated per record) put in the ``worker``
        field of records that carry none (the Celery worker passes its id).
    stream:
        Where to write (default ``sys.stderr``, looked up at call time).

    Replaces the root handlers (like ``logging.basicConfig(force=True)``) and returns the
    new handler. Idempotent: calling it again swaps the handler.
    """
    root_level = _level(level)  # a bad level changes nothing
    handler = logging.StreamHandler(sys.stderr if stream is None else stream)
    handler.setFormatter(JsonFormatter() if json_format else TextFormatter())
    if worker is not None:
        handler.addFilter(_WorkerField(worker if callable(worker) else (lambda: worker)))
    setattr(handler, _HANDLER_FLAG, True)
    root = logging.getLogger()
    for old in list(root.handlers):
        root.removeHandler(old)
        if getattr(old, _HANDLER_FLAG, False):
            old.close()
    root.addHandler(handler)
    root.setLevel(root_level)
    logging.captureWarnings(True)  # warnings.warn(...) as ``py.warnings`` records, same format
    return handler


def install_celery_hook(
    level: int | str, json_format: bool, worker: Callable[[], str] | None = None
) -> Callable[..., None]:
    """:func:`configure_logging` now, and again from a ``celery.signals.setup_logging`` receiver.

    Now: the worker warns (running as root, …) before it sets its logging up. The receiver:
    Celery then installs no handler of its own and does not redirect stdout into the logger.
    The returned receiver is kept referenced by the signal (``weak=False``).
    """
    # deferred: start-up: celery loads only in a worker
    from celery.signals import setup_logging

    def _receiver(**_kwargs: Any) -> None:
        configure_logging(level, json_format, worker=worker)

    _receiver()
    setup_logging.connect(_receiver, weak=False)
    return _receiver


__all__ = [
    "CONTEXT_FIELDS",
    "JsonFormatter",
    "TextFormatter",
    "configure_logging",
    "install_celery_hook",
]
