# The API server and a scalable worker service sharing one SQLite queue on a volume.
#   docker compose -f docker/compose.yaml up --build --scale worker=3
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dim
    command: ["serve", "--addr", "0.0.0.0:8080", "--db", "/data/dim.db", "--workers", "0"]
    environment:
      # Set to require `Authorization: Bearer <token>` on POST and DELETE.
      DIM_API_TOKEN: ${DIM_API_TOKEN:-}
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - queue:/data
    stop_signal: SIGTERM
    stop_grace_period: 40s

  worker:
    image: dim
    depends_on: [server]
    command: ["worker", "--db", "/data/dim.db"]
    volumes:
      - queue:/data
    stop_signal: SIGTERM
    # Workers finish or release their probes within 30 s of SIGTERM.
    stop_grace_period: 40s

volumes:
  queue:
