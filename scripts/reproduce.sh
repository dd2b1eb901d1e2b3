#!/usr/bin/env bash
# The reproduction study of docs/reproduction.md: the paper case and a narrow
# slice of it (cases/quick.json) at several time-scale factors K.
# Usage: scripts/reproduce.sh [OUT_DIR] [K ...]     (default: out/reproduction, K = 1000 300 100)
# Each run writes OUT_DIR/<case>-K<k>/{results.h5,results.xmf,summary.json,run.log}.
# Needs python3 (to write the K variants of the case files) and a build (scripts/setup.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/out/reproduction}
shift || true
ks=("$@")
[ ${#ks[@]} -gt 0 ] || ks=(1000 300 100)
run=${HXDEM_BUILD_DIR:-$here/build}/server/runner/hxdem-run
[ -x "$run" ] || "$here/scripts/setup.sh"
mkdir -p "$out"
for case in quick paper; do
  for k in "${ks[@]}"; do
    dir="$out/$case-K$k"
    mkdir -p "$dir"
    python3 - "$here/cases/$case.json" "$k" > "$dir/case.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["timeScale"] = float(sys.argv[2])
# Keep about the same number of field samples per run whatever K is.
d.setdefault("output", {})["sampleInterval"] = max(2.0, float(sys.argv[2]) / 100.0)
json.dump(d, sys.stdout, indent=2)
PY
    echo "== $case K=$k -> $dir"
    "$run" "$dir/case.json" --out "$dir" > "$dir/run.log" 2>&1 || { echo "run failed: see $dir/run.log"; exit 1; }
    tail -n 40 "$dir/run.log"
  done
done
