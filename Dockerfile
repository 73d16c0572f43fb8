# syntax=docker/dockerfile:1
# The one image of every tireopt service in docker-compose.yml (api, coordinator, worker,
# migrate, flower); each service chooses its command. Build: `docker compose build`.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    # Imports resolve to the source tree in /app (not a copy in site-packages), so paths
    # relative to the repository hold: services/db/migrate.py finds /app/migrations.
    PYTHONPATH=/app

WORKDIR /app

# Only what the package needs (pyproject's packages plus the Alembic migrations), and the
# lock of the exact dependency set the tests ran with (`make lock`).
COPY pyproject.toml README.md requirements.lock ./
COPY sim/ sim/
COPY ga/ ga/
COPY services/ services/
COPY worker/ worker/
COPY api/ api/
COPY analysis/ analysis/
COPY cli/ cli/
COPY migrations/ migrations/

# The package with the service's and the distributed execution's extras at the tested
# versions (the lock as constraints: the test tools it also holds are not installed), and
# Flower for the `monitoring` profile.
RUN pip install --constraint requirements.lock ".[service,distributed]" "flower>=2.0,<3" \
    && python -c "import services.db.migrate as m; assert m.MIGRATIONS_DIR.joinpath('env.py').is_file(), m.MIGRATIONS_DIR"

# Never run as root; the service's state lives in PostgreSQL and Redis, not in the container.
RUN useradd --create-home --uid 10001 --user-group tireopt
USER tireopt
WORKDIR /home/tireopt
# Numba's on-disk JIT cache (cache=True kernels): /app is read-only for this user.
ENV NUMBA_CACHE_DIR=/home/tireopt/.cache/numba

EXPOSE 8000
CMD ["tireopt", "serve", "--host", "0.0.0.0", "--port", "8000", "--no-coordinator"]
