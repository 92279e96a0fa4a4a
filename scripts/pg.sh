#!/usr/bin/env bash
# A throwaway PostgreSQL 15 cluster on loopback, for the store's tests and
# the replicas test.
#   eval "$(scripts/pg.sh start)"   initdb in a temporary folder, start on a free
#                                  loopback port (unix socket in that folder), create
#                                  a role and a database; prints the exports
#                                  (PG_DIR, GRASPMAP_TEST_POSTGRES_URL)
#   scripts/pg.sh pause DIR        stop the server (fast), keeping the data
#   scripts/pg.sh resume DIR       start it again
#   scripts/pg.sh stop DIR         stop it and remove the folder
# initdb refuses to run as root: as root, the server runs as the `postgres`
# user (created by Debian's package).
set -euo pipefail
bin="${PG_BIN:-/usr/lib/postgresql/15/bin}"

as_owner() {
  if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

case "${1:-}" in
  start)
    if [ ! -x "$bin/initdb" ]; then
      { apt-get update -qq && apt-get install -y -qq postgresql-15; } >&2
    fi
    dir="$(mktemp -d "${TMPDIR:-/tmp}/graspmap-pg.XXXXXX")"
    [ "$(id -u)" = 0 ] && chown postgres: "$dir"
    port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
    as_owner "$bin/initdb" -D "$dir/data" -U postgres -A trust --no-sync >"$dir/initdb.log" 2>&1 \
      || { cat "$dir/initdb.log" >&2; exit 1; }
    echo "$port" >"$dir/port"
    as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w \
      -o "-p $port -k $dir -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=200" start >&2
    as_owner "$bin/psql" -h "$dir" -p "$port" -U postgres -q -v ON_ERROR_STOP=1 \
      -c "CREATE ROLE graspmap LOGIN CREATEDB PASSWORD 'graspmap'" \
      -c "CREATE DATABASE graspmap OWNER graspmap" >&2
    echo "export PG_DIR='$dir'"
    echo "export GRASPMAP_TEST_POSTGRES_URL='postgres://graspmap:graspmap@127.0.0.1:$port/graspmap'"
    ;;
  pause)
    as_owner "$bin/pg_ctl" -D "$2/data" -m fast -w stop >&2
    ;;
  resume)
    port="$(cat "$2/port")"
    as_owner "$bin/pg_ctl" -D "$2/data" -l "$2/server.log" -w \
      -o "-p $port -k $2 -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=200" start >&2
    ;;
  stop)
    [ -d "${2:-}/data" ] || exit 0
    as_owner "$bin/pg_ctl" -D "$2/data" -m immediate -w stop >&2 || true
    rm -rf "$2"
    ;;
  *)
    echo "usage: $0 start | pause DIR | resume DIR | stop DIR" >&2
    exit 2
    ;;
esac
