#!/usr/bin/env python3
"""Tabulates hxdem runs side by side (the sensitivity tables of docs/validation.md).

    sensitivity_table.py RUN_DIR... [--mean NAME=DIR,DIR,...]

Each RUN_DIR holds hxdem-run's summary.json (the JobResults JSON) and the
case.json it ran (validation/sensitivity.sh writes both); the column is named
after the folder. The solid fraction above the baffle needs the run's
geometry, which hxdem-run --resolved-config gives from that case.json ("—"
without one). Region velocities and solid fractions carry their standard
error ("mean ± error": batch means, or between replicas for a pooled run),
voidages theirs. --mean adds a column with the mean of the named runs and,
below each mean, the sample standard deviation across them (e.g. seeds).
Only the standard library and hxdem-run.
"""
import argparse
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hxdem_summary  # noqa: E402


def load(d, hxdem_run):
    s = hxdem_summary.load(d)
    cfg = hxdem_summary.run_config(d, hxdem_run)
    st = s["stats"]
    q = {}
    q["particles"] = st["particles"]
    q["settle steps"] = st["settleSteps"]
    q["dt [s]"] = st["dt"]
    mb = s["massBalance"]
    # The solid fraction needs the run's geometry: its case.json, resolved by hxdem-run.
    q["solid fraction above the baffle"] = (hxdem_summary.baffle_solid_fraction(s, cfg["geometry"])
                                            if cfg else None)
    for v in s["voidages"]:
        q[f"voidage {v['name']} [%]"] = (100 * v["voidage"], 100 * v["stdError"])
    # Region numbers with their standard errors (batch means, or between
    # replicas for a pooled run); None where the results have none.
    for r in s["regions"]:
        q[f"v_z {r['name']} [1e-4 m/s]"] = (1e4 * r.get("vz", 0.0), scaled(r.get("vzStdError"), 1e4))
    for r in s["regions"]:
        q[f"v_x {r['name']} [1e-4 m/s]"] = (1e4 * r.get("vx", 0.0), scaled(r.get("vxStdError"), 1e4))
    for r in s["regions"]:
        q[f"solid fraction {r['name']}"] = (r.get("solidFraction", 0.0), scaled(r.get("solidFractionStdError"), 1))
    for b in s["rtProfile"]:
        q[f"RT {b['label']}"] = (b["mean"] if math.isfinite(b["mean"]) else None, b["count"])
    rts = [t["rt"] for t in s["tracers"] if math.isfinite(t["rt"])]
    q["mean residence time [s]"] = s["meanResidenceTime"]
    q["RT max"] = max(rts) if rts else float("nan")
    q["tracers with RT > 1.5"] = sum(1 for r in rts if r > 1.5)
    q["tracers left at the stop"] = s["tracersTotal"] - s["tracersOut"]
    q["discharge end [s physical]"] = st["dischargePhysicalTime"]
    errors = [m["relativeError"] for m in mb if math.isfinite(m.get("relativeError", math.nan))]
    q["mass balance range [%]"] = (100 * min(errors), 100 * max(errors)) if errors else None
    q["wall time [s]"] = st["wallTime"]
    return q


def scaled(error, factor):
    """A standard error in the table's unit; None where absent or NaN (too few batches)."""
    return factor * error if isinstance(error, (int, float)) and math.isfinite(error) else None


def cell(v, key):
    if isinstance(v, tuple):
        if key.startswith("RT "):
            return f"{v[0]:.3f} ({v[1]})" if v[0] is not None else f"— ({v[1]})"
        if key.startswith("mass balance"):
            return f"{v[0]:+.1f} … {v[1]:+.1f}"
        digits = 2 if key.startswith("v_") else 3 if key.startswith("solid") else 1
        return f"{v[0]:.{digits}f}" + (f" ± {v[1]:.{digits}f}" if v[1] is not None else "")
    if isinstance(v, int):
        return str(v)
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if key.startswith("dt"):
        return f"{v:.3g}"
    if key.startswith("solid") or key.startswith("RT"):
        return f"{v:.3f}"
    return f"{v:.2f}" if abs(v) < 100 else f"{v:.0f}"


def first(v):
    return v[0] if isinstance(v, tuple) else v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--mean", action="append", default=[], help="NAME=DIR,DIR,... mean and std across runs")
    ap.add_argument("--hxdem-run", default=hxdem_summary.DEFAULT_HXDEM_RUN,
                    help="hxdem-run that resolves each RUN_DIR/case.json (default: build/server/runner/hxdem-run)")
    args = ap.parse_args()
    cols = [(os.path.basename(os.path.normpath(d)), load(d, args.hxdem_run)) for d in args.runs]
    for spec in args.mean:
        name, dirs = spec.split("=", 1)
        qs = [load(d, args.hxdem_run) for d in dirs.split(",")]
        mean, sd = {}, {}
        for k in qs[0]:
            if k.startswith("mass balance") or k.startswith("wall time"):
                continue  # a range, and the machine's load: no mean
            vals = [first(q[k]) for q in qs if first(q[k]) is not None]
            if vals and all(isinstance(v, (int, float)) for v in vals):
                mean[k] = statistics.fmean(vals)
                sd[k] = statistics.stdev(vals) if len(vals) > 1 else float("nan")
        cols.append((f"{name} mean", mean))
        cols.append((f"{name} s.d.", sd))
    keys = list(cols[0][1].keys())
    rows = [["quantity"] + [c[0] for c in cols]]
    for k in keys:
        rows.append([k] + [cell(c[1].get(k), k) for c in cols])
    w = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for n, r in enumerate(rows):
        print("| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |")
        if n == 0:
            print("| " + " | ".join("-" * x for x in w) + " |")


if __name__ == "__main__":
    main()
