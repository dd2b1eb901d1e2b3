#!/usr/bin/env bash
# The sensitivity study of docs/validation.md: the quick slice (cases/quick.json)
# at K = 100, one factor changed at a time. Runs are sequential, single-threaded
# and nice'd; each writes OUT/NAME/{case.json,summary.json,results.h5,run.log}.
#
# Usage: validation/sensitivity.sh OUT_DIR [NAME ...]    (default: every variant below)
#        validation/sensitivity_table.py OUT_DIR/NAME ...  (the table)
# A variant whose summary.json exists is not run again.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: validation/sensitivity.sh OUT_DIR [NAME ...]}
shift
run=${HXDEM_BUILD_DIR:-$here/build}/server/runner/hxdem-run
k=${HXDEM_SENSITIVITY_K:-100}
# NAME  overrides of the case (dotted keys = JSON values)
variants=(
  # Every variant names its rolling model, so the list does not depend on the
  # case library's default (ROLLING_MODEL_CDT since issue 8; it was the stick).
  'stick-s1   numerics.rollingModel="ROLLING_MODEL_CONSTANT_TORQUE"'
  'stick-s2   numerics.rollingModel="ROLLING_MODEL_CONSTANT_TORQUE" numerics.seed="2"'
  'stick-s3   numerics.rollingModel="ROLLING_MODEL_CONSTANT_TORQUE" numerics.seed="3"'
  'lit-s1     numerics.rollingModel="ROLLING_MODEL_CONSTANT_TORQUE_LITERAL"'
  'epsd-s1    numerics.rollingModel="ROLLING_MODEL_EPSD"'
  'none-s1    numerics.rollingModel="ROLLING_MODEL_NONE"'
  # The default (cdt), its seeds, and one factor at a time around it.
  'cdt-s1     numerics.rollingModel="ROLLING_MODEL_CDT"'
  'cdt-s2     numerics.rollingModel="ROLLING_MODEL_CDT" numerics.seed="2"'
  'cdt-s3     numerics.rollingModel="ROLLING_MODEL_CDT" numerics.seed="3"'
  'cdt-dt01-s1    numerics.rollingModel="ROLLING_MODEL_CDT" numerics.dtFraction=0.1'
  'cdt-dt005-s1   numerics.rollingModel="ROLLING_MODEL_CDT" numerics.dtFraction=0.05'
  'cdt-clip-s1    numerics.rollingModel="ROLLING_MODEL_CDT" numerics.restitutionMode="RESTITUTION_MODE_CLIPPED"'
  'cdt-settle-s1  numerics.rollingModel="ROLLING_MODEL_CDT" settle.speedFraction=0.05'
  'cdt-depth02-s1 numerics.rollingModel="ROLLING_MODEL_CDT" exchanger.depth=0.2'
  # The fill: poured from above (cases/README.md "Fill") against the lattice of cdt-s1..s3.
  'poured-s1  numerics.rollingModel="ROLLING_MODEL_CDT" fill.mode="FILL_MODE_POURED"'
  'poured-s2  numerics.rollingModel="ROLLING_MODEL_CDT" fill.mode="FILL_MODE_POURED" numerics.seed="2"'
  'poured-s3  numerics.rollingModel="ROLLING_MODEL_CDT" fill.mode="FILL_MODE_POURED" numerics.seed="3"'
)
want=("$@")
for v in "${variants[@]}"; do
  read -r name overrides <<< "$v"
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  d=$out/$name
  [ -f "$d/summary.json" ] && { echo "sensitivity: $name done"; continue; }
  mkdir -p "$d"
  # K, 1 thread, a field/flux sample every 2 s physical (as scripts/reproduce.sh at K = 100).
  python3 - "$here/cases/quick.json" "$k" $overrides > "$d/case.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
k = float(sys.argv[2])
d["timeScale"] = k
d.setdefault("output", {})["sampleInterval"] = max(2.0, k / 100.0)
d.setdefault("numerics", {})["threads"] = 1
for kv in sys.argv[3:]:
    key, val = kv.split("=", 1)
    node = d
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = json.loads(val)
json.dump(d, sys.stdout, indent=2)
PY
  echo "sensitivity: $name ($overrides)"
  nice -n 10 "$run" "$d/case.json" --out "$d" --quiet > "$d/run.log" 2>&1 || { echo "sensitivity: $name failed, see $d/run.log"; exit 3; }
done
