#!/usr/bin/env bash
# Client smoke test: generate a Python client from the committed OpenAPI
# document, start the release binary on a loopback port, and run
# scripts/smoke.py against it.
# usage: scripts/smoke.sh [GRASPMAP_BINARY]   (needs openapi-python-client)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/graspmap}"
port="${SMOKE_PORT:-18471}"
work="$(mktemp -d)"
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

openapi-python-client generate --path openapi/openapi.json --output-path "$work/client" > "$work/generate.log" 2>&1 \
  || { cat "$work/generate.log" >&2; exit 1; }
if grep -q "Unable to process" "$work/generate.log"; then
  cat "$work/generate.log" >&2
  echo "openapi-python-client could not process part of openapi/openapi.json" >&2
  exit 1
fi
# openapi-python-client 0.29 calls the dict in every from_dict `d`, which the
# D-index's property `d` then shadows; rename the generator's local.
sed -i -E -e 's/\bd = dict\(src_dict\)/_src = dict(src_dict)/' -e 's/\bd\.pop\(/_src.pop(/g' \
  -e 's/\.additional_properties = d$/.additional_properties = _src/' -e 's/ in d\.items\(\)/ in _src.items()/' \
  "$work"/client/graspmap_client/models/*.py

RUST_LOG=warn "$bin" serve --addr "127.0.0.1:$port" &
pid=$!
for _ in $(seq 100); do
  "$bin" healthcheck --addr "127.0.0.1:$port" 2>/dev/null && break
  sleep 0.1
done
"$bin" healthcheck --addr "127.0.0.1:$port"

PYTHONPATH="$work/client" python3 scripts/smoke.py "http://127.0.0.1:$port" examples/paper.json "$bin"
