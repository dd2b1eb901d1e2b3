#!/usr/bin/env python3
"""Tabulates hxdem runs side by side (the sensitivity tables of docs/validation.md).

    sensitivity_table.py RUN_DIR... [--mean NAME=DIR,DIR,...]

Each RUN_DIR holds hxdem-run's summary.json (the JobResults JSON) and the
case.json it ran (validation/sensitivity.sh writes both); the column is named
after the folder. The solid fraction above the baffle needs the run's
geometry, which hxdem-run --resolved-config gives from that case.json ("—"
without one). --mean adds a column with the mean of the named runs and,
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
    for r in s["regions"]:
        q[f"v_z {r['name']} [1e-4 m/s]"] = 1e4 * r["vz"]
    for b in s["rtProfile"]:
        q[f"RT {b['label']}"] = (b["mean"] if math.isfinite(b["mean"]) else None, b["count"])
    rts = [t["rt"] for t in s["tracers"] if math.isfinite(t["rt"])]
    q["mean residence time [s]"] = s["meanResidenceTime"]
    q["RT max"] = max(rts) if rts else float("nan")
    q["tracers with RT > 1.5"] = sum(1 for r in rts if r > 1.5)
    q["tracers left at the stop"] = s["tracersTotal"] - s["tracersOut"]
    q["discharge end [s physical]"] = st["dischargePhysicalTime"]
    q["mass balance range [%]"] = (100 * min(m["relativeError"] for m in mb),
                                   100 * max(m["relativeError"] for m in mb))
    q["wall time [s]"] = st["wallTime"]
    return q


def cell(v, key):
    if isinstance(v, tuple):
        if key.startswith("RT "):
            return f"{v[0]:.3f} ({v[1]})" if v[0] is not None else f"— ({v[1]})"
        if key.startswith("mass balance"):
            return f"{v[0]:+.1f} … {v[1]:+.1f}"
        return f"{v[0]:.1f} ± {v[1]:.1f}"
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
