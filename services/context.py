"""``JobContext``: a job's frozen evaluation context, typed.

:func:`services.spec.resolve_spec` freezes everything a job's evaluations need into
``Job.context`` (a JSON column) when the job is created; the coordinator adds the criteria of
its driver's scopes. Every reader goes through this class instead of string keys; the stored
form (:meth:`JobContext.stored`) is unchanged JSON, the one workers and the API read back.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from sim.maneuvers.runner import resolve
from sim.tire.parameters import MFParameterBatch
from sim.vehicle.parameters import VehicleParameters


@dataclass(frozen=True)
class TireRecord:
    """A tire as the job froze it: MF parameters (SI, ``name -> value``), MF version and the
    ``.tir`` text it was read from."""

    parameters: dict[str, float]
    version: str
    tir: str

    def batch(self) -> MFParameterBatch:
        """The tire as a batch of one."""
        return MFParameterBatch.from_dict(self.parameters)

    def stored(self) -> dict[str, Any]:
        return {"parameters": self.parameters, "version": self.version, "tir": self.tir}


@dataclass(frozen=True)
class JobContext:
    """What a job's evaluations run on.

    Attributes
    ----------
    base_tire, target_tire:
        The tire the design variables modify, and the tire whose OMC are the targets
        (``targets_from_tire``; else None).
    vehicle:
        :class:`~sim.vehicle.parameters.VehicleParameters` as JSON data (SI).
    maneuvers:
        ``(name, settings)`` pairs in the job's order.
    omc:
        The job's criteria (catalogue names), the order of every OMC row it stores.
    cv_names, lb, ub:
        Design variables (labels, ``<cv>@<axle>`` for per-axle ones) and their bounds (SI).
    surrogate:
        ``optimizer.surrogate`` of the spec as JSON data, or None.
    scopes:
        Scope → the criteria an evaluation of that scope simulates (named by the job's
        driver, :mod:`services.rows`).
    """

    base_tire: TireRecord
    vehicle: dict[str, Any]
    maneuvers: list[tuple[str, dict]]
    omc: list[str]
    cv_names: list[str]
    lb: list[float]
    ub: list[float]
    target_tire: TireRecord | None = None
    surrogate: dict[str, Any] | None = None
    scopes: dict[str, list[str]] = field(default_factory=dict)

    @classmethod
    def of(cls, context: JobContext | dict[str, Any]) -> JobContext:
        """``context`` itself, or the context of its stored form."""
        return context if isinstance(context, JobContext) else cls.from_stored(context)

    @classmethod
    def from_stored(cls, data: dict[str, Any]) -> JobContext:
        """The context of ``Job.context`` (or a batch request's copy of it)."""
        target = data.get("target_tire")
        return cls(
            base_tire=TireRecord(**data["base_tire"]),
            target_tire=None if target is None else TireRecord(**target),
            vehicle=data["vehicle"],
            maneuvers=[(str(n), dict(s)) for n, s in data["maneuvers"]],
            omc=list(data["omc"]),
            cv_names=list(data["cv_names"]),
            lb=[float(v) for v in data["lb"]],
            ub=[float(v) for v in data["ub"]],
            surrogate=data.get("surrogate"),
            scopes={k: list(v) for k, v in (data.get("scopes") or {}).items()},
        )  # fmt: skip

    def stored(self) -> dict[str, Any]:
        """The JSON form :meth:`from_stored` reads (what ``Job.context`` holds)."""
        out = {
            "base_tire": self.base_tire.stored(),
            "target_tire": None if self.target_tire is None else self.target_tire.stored(),
            "vehicle": self.vehicle, "maneuvers": [[n, s] for n, s in self.maneuvers],
            "omc": self.omc, "cv_names": self.cv_names, "lb": self.lb, "ub": self.ub,
            "surrogate": self.surrogate,
        }  # fmt: skip
        if self.scopes:
            out["scopes"] = self.scopes
        return out

    def changed(self, **fields: Any) -> JobContext:
        """A copy with ``fields`` replaced."""
        return replace(self, **fields)

    def vehicle_model(self) -> VehicleParameters:
        return VehicleParameters.model_validate(self.vehicle)

    def maneuver_specs(self) -> list:
        """The maneuvers as :func:`sim.maneuvers.runner.resolve` specs (validated settings)."""
        return resolve([(n, s) for n, s in self.maneuvers])

    def maneuver_settings(self, name: str) -> dict | None:
        """The settings of maneuver ``name`` in this job, or None if it has none."""
        return next((dict(s) for n, s in self.maneuvers if n == name), None)
