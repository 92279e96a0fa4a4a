#!/usr/bin/env bash
# Load check on the loopback interface only, each run bounded in time:
# GET /healthz (the framework's ceiling) and POST /v1/evaluate with the
# paper's example at 32 and 256 connections, against the release binary,
# then the same work without HTTP (the request path, and the engine
# alone). Needs wrk (Debian: apt-get install wrk). Figures go into
# docs/performance.md by hand.
# usage: scripts/load.sh [GRASPMAP_BINARY]   (LOAD_SECONDS, default 10)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/graspmap}"
port="${LOAD_PORT:-18472}"
seconds="${LOAD_SECONDS:-10}"
url="http://127.0.0.1:$port"
pid=""
cleanup() { if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi; }
trap cleanup EXIT

# Request logs at info cost a line per request; the load check runs at warn.
RUST_LOG=warn "$bin" serve --addr "127.0.0.1:$port" &
pid=$!
for _ in $(seq 100); do
  "$bin" healthcheck --addr "127.0.0.1:$port" 2>/dev/null && break
  sleep 0.1
done

run() { # connections path [lua]
  echo "--- $2, $1 connections, ${seconds} s"
  wrk --threads 1 --connections "$1" --duration "${seconds}s" --timeout 10s --latency ${3:+--script "$3"} "$url$2" \
    | grep -E "Requests/sec|Latency|50%|99%|Non-2xx|Socket errors|status|Retry-After|requests/s"
}
run 32 /healthz
run 32 /v1/evaluate scripts/load.lua
run 256 /v1/evaluate scripts/load.lua

echo "--- the same work without HTTP, both cores"
cargo run --quiet --release --example request_rate 3
cargo run --quiet --release -p graspmap-engine --example engine_rate 3
