"""The users' deployment: ``docker-compose.yml``, ``.env.example`` and the ``Dockerfile``.

With a ``docker`` binary that has the ``compose`` plugin, ``docker compose config -q`` must
accept the file (it needs no Docker engine). Without one (CI), the file is parsed as YAML and
its keys are checked against the Compose specification's top-level and service keys. Either
way the topology is asserted on the parsed YAML: the services, their start order
(``depends_on`` conditions), health checks, the worker's scalability, Redis' eviction policy,
PostgreSQL's volume, and that every ``${VAR}`` has a documented entry in ``.env.example``.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tomllib

import pytest
import yaml

from tests.paths import REPO_ROOT

COMPOSE_FILE = REPO_ROOT / "docker-compose.yml"
ENV_EXAMPLE = REPO_ROOT / ".env.example"
DOCKERFILE = REPO_ROOT / "Dockerfile"

SERVICES = {"api", "coordinator", "worker", "redis", "postgres", "migrate"}
APP_SERVICES = ("api", "coordinator", "worker")

#: Top-level keys of the Compose specification (plus ``x-*`` extensions).
TOP_LEVEL_KEYS = {"name", "version", "services", "networks", "volumes", "configs", "secrets",
                  "include", "models"}  # fmt: skip
#: Service keys of the Compose specification this file may use (a typo fails the test).
SERVICE_KEYS = {
    "image", "build", "command", "entrypoint", "environment", "env_file", "ports", "expose",
    "volumes", "depends_on", "healthcheck", "restart", "deploy", "profiles", "labels",
    "networks", "stop_grace_period", "stop_signal", "user", "working_dir", "container_name",
    "hostname", "init", "logging", "ulimits", "shm_size", "tmpfs", "read_only", "cap_drop",
    "security_opt", "extra_hosts", "pull_policy", "scale", "mem_limit", "cpus",
}  # fmt: skip
_VAR = re.compile(r"(?<!\$)\$\{([A-Za-z_][A-Za-z0-9_]*)")


@pytest.fixture(scope="module")
def compose() -> dict:
    """``docker-compose.yml`` as parsed YAML (anchors and ``<<`` merges resolved)."""
    return yaml.safe_load(COMPOSE_FILE.read_text(encoding="utf-8"))


def _env_example() -> dict[str, str]:
    """``{NAME: value}`` of ``.env.example``; each assignment must follow a comment line."""
    entries, previous = {}, ""
    for lineno, line in enumerate(ENV_EXAMPLE.read_text(encoding="utf-8").splitlines(), 1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            name, sep, value = stripped.partition("=")
            assert sep and re.fullmatch(r"[A-Z_][A-Z0-9_]*", name), f"line {lineno}: {line!r}"
            assert previous.startswith("#"), f".env.example line {lineno}: {name} has no comment"
            entries[name] = value
        previous = stripped
    return entries


def _docker_compose() -> list[str] | None:
    """``["docker", "compose"]`` if that works here, else ``None``."""
    docker = shutil.which("docker")
    if docker is None:
        return None
    try:
        probe = subprocess.run(
            [docker, "compose", "version"], capture_output=True, timeout=30, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return [docker, "compose"] if probe.returncode == 0 else None


def test_compose_file_is_valid(compose: dict) -> None:
    cmd = _docker_compose()
    if cmd is not None:
        proc = subprocess.run(
            [*cmd, "--project-directory", str(REPO_ROOT), "-f", str(COMPOSE_FILE),
             "--env-file", str(ENV_EXAMPLE), "--profile", "monitoring", "config", "-q"],
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
    # No Compose here (or in addition to it): the keys must be the specification's.
    extra = {k for k in compose if not k.startswith("x-")} - TOP_LEVEL_KEYS
    assert extra == set(), f"unknown top-level keys {extra}"
    for name, service in compose["services"].items():
        unknown = set(service) - SERVICE_KEYS
        assert unknown == set(), f"service {name}: unknown keys {unknown}"
        assert "image" in service, name


def test_services_and_image(compose: dict) -> None:
    services = compose["services"]
    assert set(services) == {*SERVICES, "flower"}
    assert services["flower"]["profiles"] == ["monitoring"]
    assert services["flower"]["command"][:4] == ["celery", "-A", "worker.app", "flower"]
    assert all("profiles" not in services[s] for s in SERVICES)
    # one image, built from the Dockerfile, for every tireopt service
    ours = (*APP_SERVICES, "migrate", "flower")
    assert len({services[s]["image"] for s in ours}) == 1
    for s in ours:
        assert services[s]["build"] == {"context": ".", "dockerfile": "Dockerfile"}, s
    assert services["redis"]["image"] == "redis:7"
    assert services["postgres"]["image"] == "postgres:15"


def test_commands(compose: dict) -> None:
    services = compose["services"]
    assert services["api"]["command"] == [
        "tireopt", "serve", "--host", "0.0.0.0", "--port", "8000", "--no-coordinator",
    ]  # fmt: skip
    assert services["coordinator"]["command"] == ["tireopt", "coordinator"]
    assert services["worker"]["command"] == ["tireopt", "worker"]
    assert services["migrate"]["command"] == ["tireopt", "db", "upgrade"]
    assert services["migrate"]["restart"] == "no"  # a one-shot
    redis_cmd = services["redis"]["command"]
    assert redis_cmd[0] == "redis-server"
    assert redis_cmd[redis_cmd.index("--maxmemory-policy") + 1] == "noeviction"
    assert redis_cmd[redis_cmd.index("--save") + 1] == ""
    assert redis_cmd[redis_cmd.index("--appendonly") + 1] == "no"


def test_environment_of_tireopt_services(compose: dict) -> None:
    for s in (*APP_SERVICES, "migrate", "flower"):
        env = compose["services"][s]["environment"]
        assert env["TIREOPT_EXECUTOR"] == "celery", s
        assert env["TIREOPT_BROKER_URL"] == "redis://redis:6379/0", s
        url = env["TIREOPT_DATABASE_URL"]
        assert url.startswith("postgresql+psycopg://tireopt:${POSTGRES_PASSWORD"), s
        assert url.endswith("}@postgres:5432/tireopt"), s
    postgres = compose["services"]["postgres"]["environment"]
    assert postgres["POSTGRES_USER"] == postgres["POSTGRES_DB"] == "tireopt"
    assert postgres["POSTGRES_PASSWORD"].startswith("${POSTGRES_PASSWORD")


def test_worker_is_scalable(compose: dict) -> None:
    worker = compose["services"]["worker"]
    assert "container_name" not in worker
    assert "ports" not in worker  # replicas would collide on a host port
    assert "replicas" in worker["deploy"]
    assert "--scale worker=" in COMPOSE_FILE.read_text(encoding="utf-8")  # documented


def test_healthchecks(compose: dict) -> None:
    services = compose["services"]
    assert services["redis"]["healthcheck"]["test"] == ["CMD", "redis-cli", "ping"]
    assert services["postgres"]["healthcheck"]["test"][:2] == ["CMD", "pg_isready"]
    api_check = services["api"]["healthcheck"]["test"]
    assert api_check[0] in ("CMD", "CMD-SHELL")
    assert "http://127.0.0.1:8000/healthz" in " ".join(api_check)
    for s in ("redis", "postgres", "api"):
        check = services[s]["healthcheck"]
        assert {"interval", "timeout", "retries"} <= set(check), s


def test_start_order(compose: dict) -> None:
    services = compose["services"]
    assert services["migrate"]["depends_on"] == {"postgres": {"condition": "service_healthy"}}
    for s in APP_SERVICES:
        deps = services[s]["depends_on"]
        assert deps["migrate"] == {"condition": "service_completed_successfully"}, s
        assert deps["postgres"] == {"condition": "service_healthy"}, s
    for s in ("coordinator", "worker"):
        assert services[s]["depends_on"]["redis"] == {"condition": "service_healthy"}, s
    assert services["flower"]["depends_on"]["redis"] == {"condition": "service_healthy"}


def test_postgres_data_volume(compose: dict) -> None:
    volumes = compose["services"]["postgres"]["volumes"]
    named = [v.split(":", 1) for v in volumes if not v.startswith((".", "/"))]
    assert ["pgdata", "/var/lib/postgresql/data"] in named
    assert "pgdata" in compose["volumes"]


def test_only_the_api_and_flower_are_published(compose: dict) -> None:
    published = {s for s, spec in compose["services"].items() if spec.get("ports")}
    assert published == {"api", "flower"}
    assert compose["services"]["flower"]["ports"][0].startswith("127.0.0.1:")


def test_every_variable_is_in_env_example() -> None:
    used = set(_VAR.findall(COMPOSE_FILE.read_text(encoding="utf-8")))
    documented = _env_example()
    assert used, "docker-compose.yml uses no variables?"
    assert used - set(documented) == set(), "missing from .env.example"
    assert set(documented) - used == set(), "documented in .env.example but unused"
    assert documented["POSTGRES_PASSWORD"]  # a placeholder, so `config` works with it


def test_dockerfile() -> None:
    text = DOCKERFILE.read_text(encoding="utf-8")
    instructions = [
        line.split(None, 1) for line in text.splitlines() if line and not line[0].isspace()
    ]
    instructions = [(i[0], i[1] if len(i) > 1 else "") for i in instructions if i[0] != "#"]
    assert instructions[0] == ("FROM", "python:3.11-slim")
    # the package at the tested versions: the lock as constraints (ADR 0016)
    assert any(k == "RUN" and 'pip install --constraint requirements.lock ".[service,distributed]"'
               in v for k, v in instructions)  # fmt: skip
    assert any(k == "COPY" and "requirements.lock" in v for k, v in instructions)
    users = [v for k, v in instructions if k == "USER"]
    assert users and users[-1] not in ("root", "0")
    copied = {v.split()[0].rstrip("/") for k, v in instructions if k == "COPY"}
    assert "migrations" in copied  # `tireopt db upgrade` needs them in the image
    # every package the wheel holds is in the image (the console script is cli.main)
    pyproject = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())
    packages = {
        p.rstrip("*") for p in pyproject["tool"]["setuptools"]["packages"]["find"]["include"]
    }
    assert packages <= copied, packages - copied
