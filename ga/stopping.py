"""The three stop criteria every strategy shares, and JSON-safe float arrays for their states.

Fitness: the best error is below ``target_error``. Derivative: the best error improved by
less than ``derivative_tol`` over the last ``derivative_window`` generations. Time:
``max_generations`` generations (generation 0 included) have been told, or the optional
wall-clock limit ``max_wall_s`` has passed. They are checked in this order after every tell;
the first that fires is the run's ``stop_reason``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ga.base import GenerationRecord, SettingsError

STOP_FITNESS, STOP_DERIVATIVE, STOP_GENERATIONS, STOP_WALL = (
    "fitness",
    "derivative",
    "max_generations",
    "max_wall_s",
)


class StopSettings(BaseModel):
    """The stop settings (names as in the API); base of every strategy's settings."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    max_generations: int = Field(100, ge=1, description="Time criterion: generations (incl. 0)")
    target_error: float = Field(1.0, ge=0, description="Fitness criterion: best Err < this [%]")
    derivative_tol: float = Field(0.05, ge=0, description="Derivative criterion tolerance [%]")
    derivative_window: int = Field(4, ge=1, description="Derivative criterion window [gen.]")
    max_wall_s: float | None = Field(None, gt=0, description="Optional wall-clock limit [s]")

    @classmethod
    def validated(cls, data: dict | None):
        """Settings from a mapping; one-line :class:`SettingsError` naming the field."""
        try:
            return cls.model_validate(data or {})
        except ValidationError as exc:
            err = exc.errors()[0]
            msg = err["msg"].removeprefix("Value error, ")
            loc = ".".join(str(x) for x in err["loc"])
            raise SettingsError(f"settings.{loc}: {msg}" if loc else f"settings.{msg}") from None


def stop_reason(
    history: Sequence[GenerationRecord], generation: int, s: StopSettings, elapsed_s: float
) -> str | None:
    """The criterion that fires after the last told generation, or ``None``."""
    best = history[-1].best_error
    if best < s.target_error:
        return STOP_FITNESS
    w = s.derivative_window
    if len(history) > w and history[-1 - w].best_error - best < s.derivative_tol:
        return STOP_DERIVATIVE
    if generation >= s.max_generations:
        return STOP_GENERATIONS
    if s.max_wall_s is not None and elapsed_s >= s.max_wall_s:
        return STOP_WALL
    return None


def json_floats(a: np.ndarray | None) -> list | None:
    """Strict-JSON nested list: NaN becomes ``None``, ±inf the strings ``"inf"``/``"-inf"``."""
    if a is None:
        return None
    out = a.astype(object)
    out[np.isnan(a)] = None
    out[np.isposinf(a)] = "inf"
    out[np.isneginf(a)] = "-inf"
    return out.tolist()


_TO_FLOAT = np.frompyfunc(lambda v: math.nan if v is None else float(v), 1, 1)


def unjson_floats(x: list | None) -> np.ndarray | None:
    """Inverse of :func:`json_floats` (exact: floats round-trip through JSON's repr)."""
    if x is None:
        return None
    arr = np.array(x, dtype=object)
    return _TO_FLOAT(arr).astype(float) if arr.size else np.array(x, dtype=float)


def describe_settings(model: type[BaseModel]) -> list[dict]:
    """Every field of a settings model as ``{name, type, default, minimum, maximum,
    exclusive_minimum, exclusive_maximum, choices, description}`` (JSON types; the limits
    from pydantic's JSON schema, ``None`` where there is none; an optional field's own type):
    what the API's catalogue and ``docs/optimizers.md`` list."""
    schema, defaults = model.model_json_schema(), model().model_dump(mode="json")
    out = []
    for name, prop in schema["properties"].items():
        kind, limits = prop.get("type"), prop
        if kind is None:  # Optional[...]: anyOf [{type}, {type: null}]
            kinds = [a.get("type") for a in prop.get("anyOf", []) if a.get("type") != "null"]
            kind = kinds[0] if kinds else "string"
            limits = next((a for a in prop.get("anyOf", []) if a.get("type") == kind), {})
        out.append({
            "name": name, "type": kind, "default": defaults.get(name),
            "minimum": limits.get("minimum"), "maximum": limits.get("maximum"),
            "exclusive_minimum": limits.get("exclusiveMinimum"),
            "exclusive_maximum": limits.get("exclusiveMaximum"),
            "choices": limits.get("enum"), "description": prop.get("description", ""),
        })  # fmt: skip
    return out
