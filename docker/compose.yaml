# A PostgreSQL queue, the API server and a scalable worker service using it.
#   docker compose -f docker/compose.yaml up --build --scale worker=3
x-queue-url: &queue-url postgres://dim:${DIM_DB_PASSWORD:-dim}@postgres:5432/dim

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: dim
      POSTGRES_PASSWORD: ${DIM_DB_PASSWORD:-dim}
      POSTGRES_DB: dim
    volumes:
      - queue:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "dim", "-d", "dim"]
      interval: 2s
      timeout: 5s
      retries: 30

  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dim
    depends_on:
      postgres:
        condition: service_healthy
    command: ["serve", "--addr", "0.0.0.0:8080", "--db", *queue-url, "--workers", "0"]
    environment:
      # Set to require `Authorization: Bearer <token>` on POST and DELETE.
      DIM_API_TOKEN: ${DIM_API_TOKEN:-}
    ports:
      - "127.0.0.1:8080:8080"
    stop_signal: SIGTERM
    stop_grace_period: 40s

  worker:
    image: dim
    depends_on:
      postgres:
        condition: service_healthy
      server:
        condition: service_started
    command: ["worker", "--db", *queue-url]
    stop_signal: SIGTERM
    # Workers finish or release their probes within 30 s of SIGTERM.
    stop_grace_period: 40s

volumes:
  queue:
