# Three graspmap replicas sharing their job sweeps through one PostgreSQL,
# behind nginx on http://localhost:8080 (see deploy/README.md):
#
#   docker compose -f deploy/compose.yaml up --build
#
# The password is an example: change it (here and in GRASPMAP_DB) or take both
# from an env file.
name: graspmap

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_USER: graspmap
      POSTGRES_PASSWORD: graspmap-example
      POSTGRES_DB: graspmap
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "graspmap", "-d", "graspmap"]
      interval: 2s
      timeout: 2s
      retries: 30

  graspmap:
    build:
      context: ..
    image: graspmap:0.1.0
    command: ["serve"]
    deploy:
      replicas: 3
      resources:
        limits:
          memory: 1g
    environment:
      GRASPMAP_ADDR: 0.0.0.0:8080
      GRASPMAP_DB: postgres://graspmap:graspmap-example@postgres:5432/graspmap
      GRASPMAP_THREADS: "2"
      GRASPMAP_JOB_WORKERS: "1"
      GRASPMAP_DB_POOL: "8"
      GRASPMAP_JOB_LEASE: "15"
      GRASPMAP_JOB_CHUNK: "1048576"
      GRASPMAP_LOG_FORMAT: json
      RUST_LOG: info
    # Longer than the request timeout: in-flight requests finish, leases return.
    stop_grace_period: 45s
    depends_on:
      postgres:
        condition: service_healthy
    expose:
      - "8080"

  balancer:
    image: nginx:1.27
    volumes:
      - ./nginx.conf:/etc/nginx/conf.d/default.conf:ro
    ports:
      - "8080:8080"
    depends_on:
      - graspmap

volumes:
  pgdata:
