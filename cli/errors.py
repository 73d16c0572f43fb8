"""One-line user errors for the CLI: message on stderr, exit code 2."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import NoReturn

import typer

from sim.tire.tir_io import TirError

#: Exit code for bad input (files, values, options).
EXIT_BAD_INPUT = 2


class CliError(Exception):
    """A user-facing error; its message is printed as one line."""


def fail(message: str) -> NoReturn:
    raise CliError(message)


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn expected input errors into ``tireopt: error: <one line>`` and exit 2."""
    try:
        yield
    except BrokenPipeError:  # output piped into a closed reader (e.g. `| head`)
        raise typer.Exit(code=0) from None
    except (CliError, TirError, ValueError, KeyError, OSError) as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if isinstance(exc, KeyError):
            text = text.strip("'\"")
        print(f"tireopt: error: {text}", file=sys.stderr)
        raise typer.Exit(code=EXIT_BAD_INPUT) from None


def guarded(fn: Callable) -> Callable:
    """Decorator form of :func:`user_errors` that keeps typer's signature introspection."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with user_errors():
            return fn(*args, **kwargs)

    return wrapper
