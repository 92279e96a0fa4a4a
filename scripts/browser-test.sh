#!/usr/bin/env bash
# Browser test of the web page: Debian's chromium and playwright-core (npm,
# into a scratch directory; no browser download), the release binary on a
# loopback port with a scratch job database, then scripts/browser-test.mjs.
# usage: scripts/browser-test.sh [GRASPMAP_BINARY] [SCREENSHOT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/graspmap}"
screenshot="${2:-}"
port="${BROWSER_TEST_PORT:-18472}"
work="$(mktemp -d)"
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

if [ ! -x /usr/bin/chromium ]; then
  apt-get update -qq && apt-get install -y -qq chromium >/dev/null
fi
PLAYWRIGHT_BROWSERS_PATH=0 PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 \
  npm install --silent --no-audit --no-fund --prefix "$work/npm" playwright-core@1 >/dev/null

RUST_LOG=warn "$bin" serve --addr "127.0.0.1:$port" --db "$work/jobs.db" &
pid=$!
for _ in $(seq 100); do
  "$bin" healthcheck --addr "127.0.0.1:$port" 2>/dev/null && break
  sleep 0.1
done
"$bin" healthcheck --addr "127.0.0.1:$port"

PLAYWRIGHT_DIR="$work/npm" node scripts/browser-test.mjs "http://127.0.0.1:$port/" ${screenshot:+"$screenshot"}
