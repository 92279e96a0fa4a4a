#!/usr/bin/env bash
# Jobs survive kill -9: see scripts/crash.py. Usage: scripts/crash.sh BINARY [spatial]
set -euo pipefail
cd "$(dirname "$0")/.."
command -v sqlite3 >/dev/null || { echo "needs the sqlite3 CLI (apt-get install sqlite3)" >&2; exit 1; }
exec python3 scripts/crash.py "$@"
