#!/usr/bin/env bash
# Contract tests: schemathesis (PyPI) against the release binary's own
# /openapi.json on a loopback port. Every check but positive_data_acceptance
# (which expects every schema-valid request to succeed: rules such as "the
# weights sum to one" or "a candidate lies inside the outline" cannot be said
# in a JSON schema), a fixed seed, a bounded number of examples and a time
# budget. Any finding fails the script; so does a server that does not stop
# cleanly on SIGTERM.
# usage: scripts/contract.sh [GRASPMAP_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/graspmap}"

# The pinned version: a newer schemathesis may add checks, which is a change
# to make on purpose, not by surprise.
SCHEMATHESIS=4.32.5
SEED="${CONTRACT_SEED:-20091012}"
MAX_EXAMPLES="${CONTRACT_MAX_EXAMPLES:-60}"
MAX_TIME="${CONTRACT_MAX_TIME:-150}"

if [ "$(schemathesis --version 2>/dev/null || true)" != "schemathesis, version $SCHEMATHESIS" ]; then
  python3 -m pip install --quiet --disable-pip-version-check "schemathesis==$SCHEMATHESIS"
fi

work="$(mktemp -d)"
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
base="http://127.0.0.1:$port"

# A server that job submissions cannot exhaust: a short queue, one worker,
# small per-request and per-job limits (any accepted request or job finishes
# in milliseconds; the paper's example, the document's example body, fits),
# short retention, a scratch store.
GRASPMAP_LOG_FORMAT=json RUST_LOG=warn "$bin" serve --addr "127.0.0.1:$port" \
  --db "$work/jobs.db" \
  --threads 2 --max-in-flight 16 --request-timeout 20 \
  --max-sync-samples 20000 --max-sync-configurations 20000 --max-top 100 \
  --job-workers 1 --job-queue 8 --job-retention 120 --job-chunk 1000 \
  --max-job-samples 20000 --max-job-configurations 20000 --max-job-top 100 \
  2> "$work/server.log" &
pid=$!

ready=""
for _ in $(seq 100); do
  if python3 - "$base/readyz" <<'EOF' 2>/dev/null; then ready=1; break; fi
import sys, urllib.request
with urllib.request.urlopen(sys.argv[1], timeout=1) as r:
    sys.exit(0 if r.status == 200 else 1)
EOF
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$ready" ]; then
  echo "contract: the server did not become ready on $base" >&2
  cat "$work/server.log" >&2
  exit 1
fi

status=0
# From the scratch directory: schemathesis keeps its replay data in the
# working directory. One worker: CPython 3.11's AST constructor is not
# thread-safe (python/cpython#106905), and two workers parsing the same
# module's source for hypothesis's lambda descriptions at once make
# schemathesis itself fail with "AST constructor recursion depth mismatch".
(cd "$work" && schemathesis run "$base/openapi.json" \
  --exclude-checks positive_data_acceptance \
  --phases examples,coverage,fuzzing,stateful \
  --seed "$SEED" \
  --max-examples "$MAX_EXAMPLES" \
  --max-time "$MAX_TIME" \
  --workers 1 \
  --request-timeout 30 \
  --generation-database none \
  --no-color) \
  > "$work/schemathesis.log" 2>&1 || status=$?
cat "$work/schemathesis.log"

# The server must still be up, then stop cleanly (exit 0) on SIGTERM.
if ! kill -0 "$pid" 2>/dev/null; then
  echo "contract: the server died during the run" >&2
  cat "$work/server.log" >&2
  exit 1
fi
kill -TERM "$pid"
exit_code=0
wait "$pid" || exit_code=$?
pid=""
if [ "$exit_code" -ne 0 ]; then
  echo "contract: the server exited with status $exit_code after SIGTERM" >&2
  cat "$work/server.log" >&2
  exit 1
fi
if grep -q '"level":"ERROR"' "$work/server.log"; then
  echo "contract: the server logged errors:" >&2
  grep '"level":"ERROR"' "$work/server.log" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "contract: schemathesis found problems (exit $status); seed $SEED" >&2
  exit "$status"
fi
echo "contract: no findings (seed $SEED, at most $MAX_EXAMPLES examples per operation and phase, ${MAX_TIME} s budget)"
