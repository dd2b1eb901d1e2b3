#!/usr/bin/python3
"""Side-by-side table: an hxdem run beside a LIGGGHTS run of the same case.

    compare.py HXDEM_OUT_DIR LIGGGHTS_DECK_DIR [--window T0 T1] [--json OUT] [--analysis IN]

HXDEM_OUT_DIR holds hxdem-run's summary.json (the JobResults JSON);
LIGGGHTS_DECK_DIR the deck make_deck.py wrote and LIGGGHTS ran (analysed here
with analyse.py, over the same window as hxdem unless --window is given, or
read from --analysis, the JSON an earlier --json wrote). The deck's
study.json is the resolved configuration of the case both codes ran
(hxdem-run --resolved-config): the geometry for the solid fraction above the
baffle comes from there. Errors:
  - RT bins: 95 % bootstrap interval of the bin mean, for both codes, from
    their tracers' residence times (the same function);
  - region velocities and voidages: the standard error from batch means of
    the window's samples, one rule for both codes (hxdem's ErrorBatches:
    batches at least d / v_b long, the time the bed moves one diameter, at
    most 10; none below 2 batches). hxdem reports them (summary.json),
    analyse.py computes them for LIGGGHTS. The seed-to-seed spread in
    docs/validation.md is the check that these errors are not too small.
"""
import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))
import analyse  # noqa: E402
import hxdem_summary  # noqa: E402


def fmt(v, scale=1.0, digits=3):
    if not finite(v):
        return "—"
    return f"{v * scale:.{digits}f}"


def pm(v, e, scale=1.0, digits=3):
    if not finite(e):
        return fmt(v, scale, digits)
    return f"{fmt(v, scale, digits)} ± {fmt(e, scale, digits)}"


def finite(v):
    return v is not None and math.isfinite(v)  # analyse.to_json writes NaN as null


def signed_percent(v):
    return f"{v * 100:+.1f} %" if finite(v) else "—"


def ci(row):
    if not finite(row.get("ci_lo")):
        return fmt(row["mean"])
    return f"{fmt(row['mean'])} [{fmt(row['ci_lo'])}, {fmt(row['ci_hi'])}]"


def hxdem_side(summary):
    res = summary["tracers"]
    x0 = [r["x0"] for r in res]
    t = [r["time"] for r in res]  # NaN: did not leave
    edges = [b["x0"] for b in summary["rtProfile"]] + [summary["rtProfile"][-1]["x1"]]
    labels = [b["label"] for b in summary["rtProfile"]]
    bins, mean_t = analyse.rt_profile(x0, t, edges, labels)
    return bins, mean_t, edges


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("hxdem_dir")
    ap.add_argument("liggghts_dir")
    ap.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"))
    ap.add_argument("--json", help="also write LIGGGHTS's analysed results here")
    ap.add_argument("--analysis", help="LIGGGHTS's analysed results from an earlier --json (no dumps read)")
    args = ap.parse_args()
    hx = hxdem_summary.load(args.hxdem_dir)
    hx_bins, hx_mean, edges = hxdem_side(hx)
    cfg_path = os.path.join(args.liggghts_dir, "study.json")
    cfg = json.load(open(cfg_path))
    K = hx["stats"]["timeScale"]
    if not math.isclose(cfg["geometry"]["time_scale"], K, rel_tol=1e-9):
        sys.exit(f"compare: hxdem ran at K = {K:g} but the deck's case at K = {cfg['geometry']['time_scale']:g}: "
                 "not the same case (validation/liggghts/run_both.sh runs both from one case.json)")
    if args.analysis:
        with open(args.analysis) as f:
            lg = json.load(f)
    else:
        if not cfg["analysis"]["rt_bin_edges"]:
            cfg["rt_bin_edges_from_hxdem"] = edges
            json.dump(cfg, open(cfg_path, "w"), indent=2)
        lg = analyse.analyse(args.liggghts_dir, args.window)
        if args.json:
            with open(args.json, "w") as f:
                f.write(analyse.to_json(lg))
    rows = []
    add = rows.append
    add(("quantity", "hxdem", "LIGGGHTS"))
    add(("rolling model", cfg["numerics"]["rolling_model"], "cdt"))
    add(("particles", str(hx["stats"]["particles"]), str(lg["particles"])))
    add(("tracers out / total", f"{hx['tracersOut']} / {hx['tracersTotal']}",
         f"{lg['tracers']['out']} / {lg['tracers']['total']}"))
    add(("mean residence time [s]", fmt(hx_mean, digits=1), fmt(lg["tracers"]["mean_residence_time"], digits=1)))
    for h, l in zip(hx_bins, lg["rt_profile"]):
        add((f"RT {h['label']} (n, left at stop)", f"{ci(h)} ({h['count']}, {h['censored']})",
             f"{ci(l)} ({l['count']}, {l['censored']})"))
    lreg = {r["name"]: r for r in lg["regions"]}
    for r in hx["regions"]:
        l = lreg.get(r["name"])
        add((f"v_z {r['name']} [1e-4 m/s]", pm(r.get("vz"), r.get("vzStdError"), 1e4, 2),
             pm(l["vz"], l.get("vz_err"), 1e4, 2) if l else "—"))
    for r in hx["regions"]:
        l = lreg.get(r["name"])
        add((f"v_x {r['name']} [1e-4 m/s]", pm(r.get("vx", 0.0), r.get("vxStdError"), 1e4, 2),
             pm(l.get("vx"), l.get("vx_err"), 1e4, 2) if l else "—"))
    lvoid = {v["name"]: v for v in lg["voidages"]}
    for v in hx["voidages"]:
        l = lvoid.get(v["name"])
        add((f"voidage {v['name']} [%]", pm(v["voidage"], v["stdError"], 100, 1),
             pm(l["voidage"], l["err"], 100, 1) if l else "—"))
    for h, l in zip(hx["massBalance"], lg["mass_balance"]):
        add((f"mass balance z = {h['z']:.3g} m", signed_percent(h["relativeError"]),
             signed_percent(l["relative_error"])))
    phi_hx = hxdem_summary.baffle_solid_fraction(hx, cfg["geometry"])
    add(("solid fraction above the baffle", fmt(phi_hx), fmt(lg["baffle_layer_solid_fraction"])))
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    print(f"K = {K:g}; LIGGGHTS window {lg['window'][0]:.0f}-{lg['window'][1]:.0f} s physical, "
          f"{lg['samples']} samples")
    # Each code averages only while its own bed surface stands above the inlet
    # + margin (the same rule, hxdem's DischargeRecorder and analyse.py), so
    # the two windows may end at different times: both are shown.
    hw = hx.get("averagingWindow")
    if hw:
        print(f"hxdem: {hw.get('note') or 'averaging window [%.1f, %.1f] s' % (hw['start'], hw['end'])} "
              f"({hw.get('samples', 0)} samples)")
    if lg.get("window_note"):
        print(f"LIGGGHTS: {lg['window_note']}")
    print("errors ±: batch means, " + "; ".join(
        f"{name} {nb} batches" if nb and nb >= 2 else f"{name} too few samples for 2 batches"
        for name, nb in (("hxdem", (hw or {}).get("errorBatches")), ("LIGGGHTS", lg.get("error_batches")))))
    for k, r in enumerate(rows):
        print("| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |")
        if k == 0:
            print("| " + " | ".join("-" * w[i] for i in range(3)) + " |")


if __name__ == "__main__":
    main()
