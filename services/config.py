"""Service settings from the environment (``TIREOPT_*``) via pydantic-settings."""

from __future__ import annotations

import os
from functools import lru_cache
from typing import Annotated, Literal

from pydantic import BeforeValidator, Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Every knob of the service; environment variables ``TIREOPT_<NAME>`` override.

    Limits (``max_*``) are server-side caps a job spec cannot exceed (OWASP API4: resource
    consumption); times in seconds.
    """

    model_config = SettingsConfigDict(env_prefix="TIREOPT_", extra="ignore")

    database_url: str = "sqlite:///tireopt.db"
    executor: Literal["local", "celery"] = "local"
    workers: int = Field(default_factory=lambda: max(1, os.cpu_count() or 1), ge=1, le=256)
    #: Batches per worker process and generation (stragglers vs per-call overhead).
    batches_per_worker: int = Field(default=1, ge=1, le=16)
    #: Lease of a running batch; workers renew it every lease_s / 3 while they run.
    lease_s: float = Field(default=60.0, gt=0)
    #: Lease of a batch waiting in the broker queue (not yet started by a worker).
    queue_lease_s: float = Field(default=900.0, gt=0)
    #: Lease of a job held by one coordinator replica (renewed every pass).
    job_lease_s: float = Field(default=30.0, gt=0)
    broker_url: str = "redis://127.0.0.1:6379/0"
    #: Redis visibility timeout: an unacknowledged task is redelivered after it (must exceed
    #: the longest batch; see the Celery Redis caveats).
    visibility_timeout_s: float = Field(default=1800.0, gt=0)
    task_soft_time_limit_s: float = Field(default=1200.0, gt=0)
    task_time_limit_s: float = Field(default=1500.0, gt=0)
    celery_queue: str = "tireopt.evaluate"
    max_attempts: int = Field(default=3, ge=1)
    poll_s: float = Field(default=0.2, gt=0)
    #: A running job with nothing new (no result stored, status unchanged, no lease expired)
    #: is re-checked in full at least this often; the passes in between read two columns.
    idle_recheck_s: float = Field(default=2.0, gt=0)
    #: Cap on population × generations × maneuvers of one job.
    max_job_cost: int = Field(default=200_000, ge=1)
    #: Cap on the integration steps one job may simulate: designs × steps per design (each
    #: maneuver's simulated time / dt_s, calibration ramps included). The full validation
    #: (24 × 1000 designs, five maneuvers, 19.7k steps each) needs 4.7e8; 1e9 steps are about
    #: two CPU-hours on this project's 2-core reference machine.
    max_job_steps: int = Field(default=1_000_000_000, ge=1)
    max_running_jobs_per_user: int = Field(default=4, ge=1)
    #: Tires one user may store (``POST /v1/tires`` answers 429 beyond it).
    max_tires_per_user: int = Field(default=500, ge=1)
    max_body_bytes: int = Field(default=2 * 1024 * 1024, ge=1024)
    #: Maximum tires in one synchronous ``POST /v1/simulations``.
    max_simulation_tires: int = Field(default=4, ge=1)
    #: Cap on tires × integration steps of one ``POST /v1/simulations`` (the default set on 4
    #: tires: 7.9e4).
    max_simulation_steps: int = Field(default=2_000_000, ge=1)
    #: Wall-clock limit of one ``POST /v1/simulations`` [s] (504 beyond; the worker process
    #: is stopped).
    simulation_timeout_s: float = Field(default=60.0, gt=0)
    #: Niceness of the simulation processes (local pool, Celery children, simulation pool):
    #: 19 leaves the CPU to the API and the coordinator first (ADR 0017).
    simulation_niceness: int = Field(default=19, ge=0, le=19)
    #: Simulations one user may have running at once (429 beyond).
    max_concurrent_simulations_per_user: int = Field(default=2, ge=1)
    #: Processes that run ``POST /v1/simulations`` (off the event loop and the API process).
    simulation_workers: int = Field(default=1, ge=1, le=64)
    #: ``GET /metrics``: the bearer token a scraper must send; without one, only clients on
    #: the loopback interface are answered (``metrics_public`` answers everyone).
    metrics_token: Annotated[
        str | None, BeforeValidator(lambda v: v or None)  # empty (compose's default): none
    ] = Field(default=None, min_length=16)
    metrics_public: bool = False
    run_coordinator: bool = True  #: ``serve`` runs the embedded coordinator
    #: Log lines: ``text`` (human) or ``json`` (one object per line, ``services.logging_config``).
    log_format: Literal["text", "json"] = "text"
    #: Root log level of ``serve``, ``coordinator`` and ``worker`` (case-insensitive).
    log_level: Annotated[
        Literal["DEBUG", "INFO", "WARNING", "ERROR", "CRITICAL"],
        BeforeValidator(lambda v: v.upper() if isinstance(v, str) else v),
    ] = "INFO"


@lru_cache
def get_settings() -> Settings:
    """The process's settings (read once)."""
    return Settings()
