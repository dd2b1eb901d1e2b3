#!/usr/bin/python3
"""Side-by-side table: an hxdem run beside a LIGGGHTS run of the same case.

    compare.py HXDEM_OUT_DIR LIGGGHTS_DECK_DIR [--window T0 T1] [--markdown]

HXDEM_OUT_DIR holds hxdem-run's summary.json; LIGGGHTS_DECK_DIR the deck
make_deck.py wrote and LIGGGHTS ran (analysed here with analyse.py, over the
same window as hxdem unless --window is given). Errors:
  - RT bins: 95 % bootstrap interval of the bin mean, for both codes, from
    their tracers' residence times (the same function);
  - voidages: 10 batch means (hxdem reports them; analyse.py computes them);
  - region velocities: 10 batch means for LIGGGHTS; hxdem keeps no
    per-sample region velocities, so none is shown (the seed-to-seed spread
    in docs/validation.md is the honest one).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyse  # noqa: E402


def fmt(v, scale=1.0, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v * scale:.{digits}f}"


def pm(v, e, scale=1.0, digits=3):
    if e is None or not math.isfinite(e):
        return fmt(v, scale, digits)
    return f"{fmt(v, scale, digits)} ± {fmt(e, scale, digits)}"


def ci(row):
    if not math.isfinite(row.get("ci_lo", float("nan"))):
        return fmt(row["mean"])
    return f"{fmt(row['mean'])} [{fmt(row['ci_lo'])}, {fmt(row['ci_hi'])}]"


def hxdem_side(summary):
    res = summary["residence"]
    x0 = [r["x0_m"] for r in res]
    t = [float("nan") if r["residence_time_s"] is None else r["residence_time_s"] for r in res]
    edges = [b["x0_m"] for b in summary["rt_profile"]] + [summary["rt_profile"][-1]["x1_m"]]
    labels = [b["label"] for b in summary["rt_profile"]]
    bins, mean_t = analyse.rt_profile(x0, t, edges, labels)
    return bins, mean_t, edges


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("hxdem_dir")
    ap.add_argument("liggghts_dir")
    ap.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"))
    ap.add_argument("--json", help="also write LIGGGHTS's analysed results here")
    args = ap.parse_args()
    hx = json.load(open(os.path.join(args.hxdem_dir, "summary.json")))
    hx_bins, hx_mean, edges = hxdem_side(hx)
    cfg_path = os.path.join(args.liggghts_dir, "study.json")
    cfg = json.load(open(cfg_path))
    if not cfg["analysis"]["rt_bin_edges"]:
        cfg["rt_bin_edges_from_hxdem"] = edges
        json.dump(cfg, open(cfg_path, "w"), indent=2)
    lg = analyse.analyse(args.liggghts_dir, args.window)
    if args.json:
        with open(args.json, "w") as f:
            f.write(analyse.to_json(lg))
    K = hx["time_scale_K"]
    rows = []
    add = rows.append
    add(("quantity", "hxdem", "LIGGGHTS"))
    add(("rolling model", cfg["numerics"]["rolling_model"], "cdt"))
    add(("particles", str(hx["run"]["particles"]), str(lg["particles"])))
    add(("tracers out / total", f"{hx['tracers']['out']} / {hx['tracers']['total']}",
         f"{lg['tracers']['out']} / {lg['tracers']['total']}"))
    add(("mean residence time [s]", fmt(hx_mean, digits=1), fmt(lg["tracers"]["mean_residence_time"], digits=1)))
    for h, l in zip(hx_bins, lg["rt_profile"]):
        add((f"RT {h['label']} (n, left at stop)", f"{ci(h)} ({h['count']}, {h['censored']})",
             f"{ci(l)} ({l['count']}, {l['censored']})"))
    lreg = {r["name"]: r for r in lg["regions"]}
    for r in hx["regions"]:
        l = lreg.get(r["name"])
        add((f"v_z {r['name']} [1e-4 m/s]", fmt(r["vz_m_per_s"], 1e4, 2), pm(l["vz"], l["vz_err"], 1e4, 2) if l else "—"))
    lvoid = {v["name"]: v for v in lg["voidages"]}
    for v in hx["voidages"]:
        l = lvoid.get(v["name"])
        add((f"voidage {v['name']} [%]", pm(v["voidage"], v["voidage_std_error"], 100, 1),
             pm(l["voidage"], l["err"], 100, 1) if l else "—"))
    for h, l in zip(hx["mass_balance"], lg["mass_balance"]):
        add((f"mass balance z = {h['z_m']:.3g} m", f"{h['relative_error'] * 100:+.1f} %",
             f"{l['relative_error'] * 100:+.1f} %"))
    phi_hx = hx["mass_balance"][0]["expected_m3_per_s"] / (
        hx["config"]["baffle_speed_m_per_s"] * hx["config"]["width_m"] * hx["config"]["depth_m"])
    add(("solid fraction above the baffle", fmt(phi_hx), fmt(lg["baffle_layer_solid_fraction"])))
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    print(f"K = {K:g}; LIGGGHTS window {lg['window'][0]:.0f}-{lg['window'][1]:.0f} s physical, "
          f"{lg['samples']} samples")
    for k, r in enumerate(rows):
        print("| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |")
        if k == 0:
            print("| " + " | ".join("-" * w[i] for i in range(3)) + " |")


if __name__ == "__main__":
    main()
