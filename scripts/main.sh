#!/usr/bin/env bash
# The main job, end to end: set-up (packages, build), then a local hxdemd on
# the embedded default (SQLite + HDF5 under ./var/hxdem), submit
# cases/quick.json, follow its progress, print its results, stop the server.
# Usage: scripts/main.sh [CASE.json]        (default: cases/quick.json)
# Environment: HXDEM_DATA_DIR (default ./var/hxdem), HXDEM_BUILD_DIR (default ./build).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${HXDEM_BUILD_DIR:-$here/build}
case_file=${1:-$here/cases/quick.json}
data=${HXDEM_DATA_DIR:-$here/var/hxdem}

"$here/scripts/setup.sh" "$build"
hxdemd=$build/server/hxdemd
hxdem=$build/client/hxdem

mkdir -p "$data"
log=$data/hxdemd.log
# Port 0: the server picks a free port and prints it.
"$hxdemd" --listen 127.0.0.1:0 --data-dir "$data" > "$log.out" 2> "$log" &
server_pid=$!
stop_server() {
  if kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
    echo "hxdemd stopped (log: $log)"
  fi
}
trap stop_server EXIT

address=
for _ in $(seq 1 100); do
  address=$(sed -n 's/^hxdemd listening on \([^ ]*\).*/\1/p' "$log.out" 2>/dev/null | head -n 1)
  [ -n "$address" ] && break
  kill -0 "$server_pid" 2>/dev/null || { echo "hxdemd failed to start:"; cat "$log"; exit 1; }
  sleep 0.1
done
[ -n "$address" ] || { echo "hxdemd did not report its address within 10 s (log: $log)"; exit 1; }
echo "hxdemd listening on $address, data in $data"
export HXDEM_SERVER=$address

"$hxdem" validate "$case_file"
id=$("$hxdem" submit "$case_file" --label source=main.sh)
echo "submitted $case_file as job $id"
status=0
"$hxdem" watch "$id" || status=$?
if [ "$status" -eq 0 ]; then
  "$hxdem" results "$id"
  "$hxdem" fetch "$id" --out "$data/$id.h5"
  echo "results file: $data/$id.h5 (XDMF sidecar for ParaView beside it under $data/jobs/$id/)"
fi
exit "$status"
