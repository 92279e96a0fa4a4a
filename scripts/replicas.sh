#!/usr/bin/env bash
# Several replicas share one PostgreSQL database: see scripts/replicas.py.
# Usage: scripts/replicas.sh BINARY  (with GRASPMAP_TEST_POSTGRES_URL and PG_DIR
# from `eval "$(scripts/pg.sh start)"`)
set -euo pipefail
cd "$(dirname "$0")/.."
: "${GRASPMAP_TEST_POSTGRES_URL:?start a cluster first: eval \"\$(scripts/pg.sh start)\"}"
: "${PG_DIR:?start a cluster first: eval \"\$(scripts/pg.sh start)\"}"
exec python3 scripts/replicas.py "$@"
