#!/usr/bin/env bash
# Runs one case in hxdem and in LIGGGHTS 3.8.0 with the same physics and prints
# the side-by-side table (validation/liggghts/README.md).
#
# Usage: validation/liggghts/run_both.sh CASE.json OUT_DIR [K]
#   K        time-scale factor to run at (default: the case's)
# Writes OUT_DIR/case.json (the case with ROLLING_MODEL_CDT, LIGGGHTS's rolling
# model, and 1 thread), OUT_DIR/hxdem/ (hxdem-run's files), OUT_DIR/liggghts/
# (deck, dumps, log) and OUT_DIR/table.md. A code whose results are already in
# OUT_DIR is not run again (delete its folder to rerun it).
# Needs: a build (scripts/setup.sh) and scripts/setup-study.sh (liggghts,
# python3-numpy). Both runs are single-threaded and nice'd.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
[ $# -ge 2 ] || { sed -n '4,8p' "$0"; exit 2; }
case_file=$1 out=$2 k=${3:-}
run=${HXDEM_BUILD_DIR:-$repo/build}/server/runner/hxdem-run
py=${PYTHON:-/usr/bin/python3}
[ -x "$run" ] || { echo "run_both: no $run; build first (scripts/setup.sh)"; exit 2; }
command -v liggghts > /dev/null || { echo "run_both: no liggghts on PATH; run scripts/setup-study.sh"; exit 2; }
mkdir -p "$out"
"$py" - "$case_file" "$k" > "$out/case.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
if sys.argv[2]:
    d["timeScale"] = float(sys.argv[2])
num = d.setdefault("numerics", {})
num["rollingModel"] = "ROLLING_MODEL_CDT"
num["threads"] = 1
json.dump(d, sys.stdout, indent=2)
PY
if [ ! -f "$out/hxdem/summary.json" ]; then
  echo "run_both: hxdem -> $out/hxdem"
  nice -n 10 "$run" "$out/case.json" --out "$out/hxdem" --quiet > "$out/hxdem.log" 2>&1 \
    || { echo "run_both: hxdem failed, see $out/hxdem.log"; exit 3; }
fi
if ! grep -q HXDEM_DISCHARGE_END "$out/liggghts/liggghts.out" 2>/dev/null; then
  echo "run_both: LIGGGHTS -> $out/liggghts"
  "$py" "$here/make_deck.py" "$out/case.json" "$out/liggghts" --hxdem-run "$run"
  (cd "$out/liggghts" && nice -n 10 liggghts -in in.study > liggghts.out 2>&1) \
    || { echo "run_both: LIGGGHTS failed, see $out/liggghts/liggghts.out"; exit 3; }
fi
"$py" "$here/compare.py" "$out/hxdem" "$out/liggghts" --json "$out/liggghts/analysis.json" | tee "$out/table.md"
