# The scaled-out deployment: API, Dask scheduler, Dask workers, PostgreSQL (job store) and
# Redis (cache). Every CAGING_* variable is a field of service/settings.py.
#
#   CAGING_API_KEYS=key1:tenant1 docker compose up --build --scale worker=4
#
# The API publishes on the host's loopback only; put a TLS proxy in front of it to expose it.
# scripts/container_smoke.sh --compose runs these same commands from the built image.
name: caging

x-caging-image: &caging-image
  image: localhost/caging-service:latest
  init: true
  restart: unless-stopped

x-caging-env: &caging-env
  CAGING_DATABASE_URL: postgresql+psycopg://caging:${POSTGRES_PASSWORD:-caging}@postgres:5432/caging
  CAGING_CACHE_URL: redis://redis:6379/0
  CAGING_SCHEDULER_ADDRESS: tcp://scheduler:8786
  CAGING_LOG_LEVEL: ${CAGING_LOG_LEVEL:-INFO}

services:
  api:
    <<: *caging-image
    build:
      context: .
      args:
        BASE_IMAGE: ${BASE_IMAGE:-python:3.11-slim-bookworm}
    environment:
      <<: *caging-env
      CAGING_HOST: 0.0.0.0
      CAGING_PORT: "8000"
      CAGING_API_KEYS: ${CAGING_API_KEYS:?set CAGING_API_KEYS to key:tenant pairs}
    ports:
      - "127.0.0.1:${CAGING_PUBLISH_PORT:-8000}:8000"
    depends_on:
      postgres:
        condition: service_healthy
      redis:
        condition: service_healthy
      scheduler:
        condition: service_healthy

  scheduler:
    <<: *caging-image
    entrypoint: ["dask"]
    command: ["scheduler", "--host", "0.0.0.0", "--port", "8786", "--dashboard-address", ":8787"]
    environment:
      # The service counts worker crashes itself (CAGING_JOB_MAX_ATTEMPTS); Dask must not retry.
      DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES: "0"
    healthcheck:
      test: ["CMD", "python3", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8787/health', timeout=4)"]
      interval: 10s
      timeout: 5s
      retries: 5
      start_period: 20s

  worker:
    <<: *caging-image
    entrypoint: ["dask"]
    command: ["worker", "tcp://scheduler:8786", "--nworkers", "1", "--nthreads", "1",
              "--memory-limit", "2GiB", "--preload", "service.preload", "--dashboard-address", ":8789"]
    environment:
      <<: *caging-env
    deploy:
      replicas: 2
    healthcheck:
      test: ["CMD", "python3", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8789/health', timeout=4)"]
      interval: 10s
      timeout: 5s
      retries: 5
      start_period: 20s
    depends_on:
      scheduler:
        condition: service_healthy
      redis:
        condition: service_healthy

  postgres:
    image: postgres:16-bookworm
    restart: unless-stopped
    environment:
      POSTGRES_USER: caging
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-caging}
      POSTGRES_DB: caging
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U caging -d caging"]
      interval: 5s
      timeout: 5s
      retries: 10

  redis:
    image: redis:7-bookworm
    restart: unless-stopped
    command: ["redis-server", "--save", "", "--appendonly", "no", "--maxmemory", "1gb",
              "--maxmemory-policy", "allkeys-lru"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10

volumes:
  pgdata:
