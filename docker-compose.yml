# tireopt, distributed: API + coordinator + Celery workers on PostgreSQL and Redis.
#
#   cp .env.example .env            # then set POSTGRES_PASSWORD (URL-safe characters only)
#   docker compose up -d --build    # migrate runs once, then api, coordinator, workers start
#   docker compose up -d --scale worker=4          # more (or fewer) workers at any time
#   docker compose --profile monitoring up -d      # plus Flower on 127.0.0.1:${FLOWER_PORT}
#   docker compose exec api tireopt keys create --user alice   # an API key
#
# One image (Dockerfile) runs every tireopt service; each service only chooses its command.
# Redis is the Celery broker only (no persistence: a lost queue is re-dispatched from the
# database, the only source of truth); PostgreSQL keeps its data in the `pgdata` volume.
# Neither is published on the host; the API is, on ${TIREOPT_API_PORT}.

name: tireopt

x-tireopt: &tireopt
  image: ${TIREOPT_IMAGE:-tireopt:latest}
  build:
    context: .
    dockerfile: Dockerfile
  environment: &tireopt-env
    TIREOPT_DATABASE_URL: "postgresql+psycopg://tireopt:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}@postgres:5432/tireopt"
    TIREOPT_EXECUTOR: celery
    TIREOPT_BROKER_URL: redis://redis:6379/0
    # GET /metrics from another container (Prometheus) needs this bearer token (ADR 0017)
    TIREOPT_METRICS_TOKEN: ${TIREOPT_METRICS_TOKEN:-}
  restart: unless-stopped

x-after-migrate: &after-migrate
  migrate:
    condition: service_completed_successfully
  postgres:
    condition: service_healthy
  redis:
    condition: service_healthy

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: tireopt
      POSTGRES_DB: tireopt
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "tireopt", "-d", "tireopt"]
      interval: 5s
      timeout: 5s
      retries: 12
      start_period: 10s
    restart: unless-stopped

  redis:
    image: redis:7
    # noeviction: a full broker must refuse new tasks, never silently drop queued ones.
    command: ["redis-server", "--maxmemory-policy", "noeviction", "--save", "", "--appendonly", "no"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 12
    restart: unless-stopped

  migrate:
    <<: *tireopt
    command: ["tireopt", "db", "upgrade"]
    restart: "no"
    depends_on:
      postgres:
        condition: service_healthy

  api:
    <<: *tireopt
    command: ["tireopt", "serve", "--host", "0.0.0.0", "--port", "8000", "--no-coordinator"]
    ports:
      - "${TIREOPT_API_PORT:-8000}:8000"
    healthcheck:
      test:
        - CMD
        - python
        - -c
        - "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=3)"
      interval: 10s
      timeout: 5s
      retries: 6
      start_period: 30s
    depends_on: *after-migrate

  coordinator:
    <<: *tireopt
    command: ["tireopt", "coordinator"]
    depends_on: *after-migrate

  worker:
    # No container_name: scaled with `deploy.replicas` or `docker compose up --scale worker=N`.
    <<: *tireopt
    command: ["tireopt", "worker"]
    environment:
      <<: *tireopt-env
      TIREOPT_WORKERS: ${TIREOPT_WORKERS:-2}
    deploy:
      replicas: ${TIREOPT_WORKER_REPLICAS:-2}
    # Celery's warm shutdown finishes the running batch; late acks redeliver it otherwise.
    stop_grace_period: 60s
    depends_on: *after-migrate

  flower:
    <<: *tireopt
    profiles: ["monitoring"]
    command: ["celery", "-A", "worker.app", "flower", "--port=5555"]
    ports:
      - "127.0.0.1:${FLOWER_PORT:-5555}:5555"
    depends_on:
      redis:
        condition: service_healthy

volumes:
  pgdata:
