#!/usr/bin/env bash
# Scaling of one large sweep over replicas sharing PostgreSQL: see
# scripts/scale_bench.py. Usage: scripts/scale_bench.sh BINARY [CANDIDATES]
# Starts (and removes) its own throwaway PostgreSQL cluster unless
# GRASPMAP_TEST_POSTGRES_URL is set. Run it on a quiet machine for figures.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${GRASPMAP_TEST_POSTGRES_URL:-}" ]; then
  pg_env="$(scripts/pg.sh start)"  # fails the script if the cluster does not start
  eval "$pg_env"
  trap 'scripts/pg.sh stop "$PG_DIR"' EXIT
fi
python3 scripts/scale_bench.py "$@"
