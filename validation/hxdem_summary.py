"""Reads what hxdem-run leaves in its output directory, for the validation scripts.

    load(RUN_DIR)                      summary.json: the protobuf JSON of hxdem.v1.JobResults
    resolved_config(CASE, HXDEM_RUN)   `hxdem-run CASE --resolved-config` (defaults applied)
    run_config(RUN_DIR, HXDEM_RUN)     the resolved config of the case.json beside summary.json

summary.json is the same document as `hxdem results --format json` (proto/hxdem/v1/
service.proto, message JobResults): lowerCamelCase keys, int64 fields as JSON
strings and NaN as "NaN" (protobuf's JSON mapping). load() turns those back
into Python ints and floats; the keys stay as written (stats.caseHash,
stats.timeScale, meanResidenceTime, tracersOut, tracers[].id, ...).

The run's configuration (width, depth, baffle speed, ...) is not part of the
results: it is the case's, resolved by hxdem-run (the case as given is in
results.h5 and, for the scripts here, in the case.json they ran).
Only the standard library.
"""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_HXDEM_RUN = os.environ.get("HXDEM_RUN", os.path.join(REPO, "build", "server", "runner", "hxdem-run"))

# int64 fields of JobResults and its messages (JSON strings in protobuf's mapping).
_INT64 = {"particles", "steps", "settleSteps", "dischargeSteps", "tracersTotal", "tracersOut", "count",
          "censored", "id", "samples", "size"}
_FLOAT_WORDS = {"NaN", "Infinity", "-Infinity"}


def _numbers(o, key=None):
    if isinstance(o, dict):
        return {k: _numbers(v, k) for k, v in o.items()}
    if isinstance(o, list):
        return [_numbers(v, key) for v in o]
    if isinstance(o, str):
        if key in _INT64:
            return int(o)
        if o in _FLOAT_WORDS:
            return float(o)
    return o


def load(run_dir):
    """summary.json of RUN_DIR with its int64 strings as ints and "NaN" as float('nan')."""
    path = os.path.join(run_dir, "summary.json")
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        sys.exit(f"{path}: cannot read it ({e.strerror}); give an hxdem-run --out directory")
    if "stats" not in doc or "config" in doc:
        sys.exit(f"{path}: not the JobResults JSON of a current hxdem-run (no 'stats', or the old "
                 "hand-written layout with 'config'); rerun the case with this build")
    return _numbers(doc)


def resolved_config(case_path, hxdem_run=DEFAULT_HXDEM_RUN):
    """The configuration CASE resolves to: `hxdem-run CASE --resolved-config` as a dict."""
    try:
        out = subprocess.run([hxdem_run, case_path, "--resolved-config"], capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"cannot run {hxdem_run} ({e.strerror}): build it (scripts/setup.sh) or give --hxdem-run / "
                 "HXDEM_RUN")
    if out.returncode != 0:
        sys.exit(f"{hxdem_run} {case_path} --resolved-config failed:\n{out.stderr}")
    return json.loads(out.stdout)


def run_config(run_dir, hxdem_run=DEFAULT_HXDEM_RUN):
    """The resolved config of RUN_DIR/case.json (validation/sensitivity.sh writes it); None without one."""
    case = os.path.join(run_dir, "case.json")
    return resolved_config(case, hxdem_run) if os.path.exists(case) else None


def baffle_solid_fraction(results, geometry):
    """Solid fraction of the solids discharged during the averaging window (the bed on the baffle):
    the mass balance's expected flux is baffle speed x width x depth x that fraction
    (DischargedSolidFraction, engine/src/discharge_recorder.cc)."""
    return results["massBalance"][0]["expected"] / (
        geometry["baffle_speed"] * geometry["width"] * geometry["depth"])
