"""One page comparing several results: the RT profiles overlaid, each curve
named by the case parameters in which its run differs from the others, and
the summary tables side by side with each value's difference from the first.

    python3 -m hxdem.compare A.h5 B.h5 [C ...] --out OUT
"""
from __future__ import annotations

import argparse
import html
import json
import math
import os
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import figures
from .report import _fmt, _matplotlib, check_modules, page, save_figure, summary_rows
from .results import Results, ResultsError, load

IGNORED = ("name", "description")  # labels, not parameters


def flatten(case: dict, prefix: str = "") -> Dict[str, str]:
    """Dotted paths of a case (protobuf JSON) to their values as JSON text: {"tubeGrid.diameter": "0.12"}."""
    out = {}
    for k, v in case.items():
        path = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.update(flatten(v, path))
        else:
            out[path] = json.dumps(v, sort_keys=True)
    return out


def differing_parameters(results: Sequence[Results]) -> List[str]:
    """The case paths whose values are not the same in every result (a missing one counts as different)."""
    flat = [flatten(r.case) for r in results]
    keys = sorted(set().union(*flat))
    return [k for k in keys if k.split(".")[0] not in IGNORED and len({f.get(k) for f in flat}) > 1]


def curve_labels(results: Sequence[Results]) -> List[str]:
    diff = differing_parameters(results)
    labels = []
    for k, r in enumerate(results):
        flat = flatten(r.case)
        parts = [f"{p}={json.loads(flat[p]) if p in flat else '(default)'}" for p in diff]
        labels.append(", ".join(parts) if parts else f"{r.name or 'run'} #{k + 1} (same case)")
    return labels


def rt_overlay_data(results: Sequence[Results], labels: Optional[Sequence[str]] = None) -> Dict:
    """`labels`: one name per result (e.g. a sweep's values); default: the differing parameters."""
    labels = list(labels) if labels else curve_labels(results)
    curves = []
    for r, label in zip(results, labels):
        d = figures.rt_profile_data(r)
        curves.append({"label": label, "bin_x0": d["bin_x0"], "bin_x1": d["bin_x1"], "bin_mean": d["bin_mean"],
                       "ci_low": d["ci_low"], "ci_high": d["ci_high"]})
    return {"geometry": figures.geometry_data(results[0]), "curves": curves,
            "parameters": differing_parameters(results)}


def draw_rt_overlay(data):
    geo = data["geometry"]
    fig, ax = figures.rt_axes(geo, height=4.4)
    n = len(data["curves"])
    for k, c in enumerate(data["curves"]):
        colour = f"C{k % 10}"
        ax.hlines(c["bin_mean"], c["bin_x0"], c["bin_x1"], colors=colour, lw=2.2, label=c["label"])
        # Error bars side by side within each bin so that they do not hide each other.
        width = c["bin_x1"] - c["bin_x0"]
        x = c["bin_x0"] + width * (k + 1) / (n + 1)
        ax.errorbar(x, c["bin_mean"], yerr=np.vstack([c["bin_mean"] - c["ci_low"], c["ci_high"] - c["bin_mean"]]),
                    fmt="none", ecolor=colour, capsize=3, lw=1)
    ax.set_xlabel("initial x of the tracer [m]   (grey bands: tube columns of the first result)")
    ax.set_title("RT profiles (bin means, 95 % bootstrap confidence intervals)", fontsize=10)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=min(n, 3), frameon=False)
    fig.tight_layout()
    return fig


def comparison_rows(results: Sequence[Results]) -> List[Dict]:
    """One row per summary quantity: the values of every result and the difference from the first."""
    per_run = [{row["key"]: row for row in summary_rows(r)} for r in results]
    order: List[str] = []
    for rows in per_run:
        order += [k for k in rows if k not in order]
    out = []
    for key in order:
        cells = [rows.get(key) for rows in per_run]
        first = cells[0]
        base = first["value"] if first is not None and first["text"] is None else None
        row = {"key": key, "group": next(c["group"] for c in cells if c), "unit": next(c["unit"] for c in cells if c),
               "values": [], "differences": []}
        for c in cells:
            v = None if c is None else c["value"] if c["text"] is None else c["text"]
            row["values"].append({"value": v, "error": None if c is None else c["error"],
                                  "quantity": None if c is None else c["quantity"]})
            numeric = c is not None and c["text"] is None and isinstance(v, (int, float)) and base is not None \
                and isinstance(base, (int, float)) and math.isfinite(float(v)) and math.isfinite(float(base))
            row["differences"].append(float(v) - float(base) if numeric else None)
        out.append(row)
    return out


def comparison_html(results, labels, rows) -> str:
    head = "<tr><th>quantity</th><th>unit</th>" + "".join(
        f"<th>#{k + 1}</th>" + (f"<th>#{k + 1} − #1</th>" if k else "") for k in range(len(results))) + "</tr>"
    body, group = [], None
    for row in rows:
        if row["group"] != group:
            group = row["group"]
            body.append(f"<tr><th colspan='{2 * len(results) + 1}'>{html.escape(group)}</th></tr>")
        cells = [f"<td>{html.escape(row['key'])}</td><td>{html.escape(row['unit'])}</td>"]
        for k, (v, d) in enumerate(zip(row["values"], row["differences"])):
            value = v["value"]
            text = value if isinstance(value, str) else _fmt(value, 4)
            if v["error"] is not None and value is not None and not isinstance(value, str):
                text += f" ± {_fmt(v['error'], 2)}"
            if v["quantity"] and v["quantity"] != row["key"]:
                text += f" {v['quantity'][len(row['key']):].strip()}"
            cells.append(f"<td class='n'>{html.escape(text)}</td>")
            if k:
                cells.append(f"<td class='n'>{'' if d is None else html.escape(f'{d:+.4g}')}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    runs = "".join(f"<li>#{k + 1}: <b>{html.escape(label)}</b> — {html.escape(r.name or '')}, K = {r.time_scale:g}, "
                   f"case hash {html.escape(r.case_hash)}, <code>{html.escape(os.path.abspath(r.path))}</code></li>"
                   for k, (r, label) in enumerate(zip(results, labels)))
    return f"<ol>{runs}</ol><table>{head}{''.join(body)}</table>"


def make_comparison(results: Sequence[Results], out_dir: str, labels: Optional[Sequence[str]] = None) -> Dict:
    """`labels`: one curve name per result (`hxdem compare --group` passes each job's swept values);
    default: the case parameters in which the results differ."""
    if len(results) < 2:
        raise ValueError("compare needs two or more results")
    if labels and len(labels) != len(results):
        raise ValueError(f"{len(labels)} labels for {len(results)} results; give one per result")
    _matplotlib()
    os.makedirs(out_dir, exist_ok=True)
    data = rt_overlay_data(results, labels)
    info = save_figure(draw_rt_overlay(data), out_dir, "rt_profiles")
    diff = data["parameters"]
    named_by = "its values of the swept parameters" if labels else "the case parameters in which the results differ"
    info.update(title="RT profiles", caption="RT profiles of every result overlaid; each curve is named by "
                + named_by + (f" ({', '.join(diff)})." if diff else " (none: the cases are the same)."))
    labels = [c["label"] for c in data["curves"]]
    rows = comparison_rows(results)
    intro = ("<p class='note'>Differences are each result minus result #1, in the row's unit. Times physical, "
             "velocities in 1e-4 m/s (v_z &lt; 0 downward), voidages in % with standard errors.</p>")
    text = page(f"hxdem comparison of {len(results)} results", intro, [info],
                comparison_html(results, labels, rows))
    path = os.path.join(out_dir, "compare.html")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return {"html": path, "figures": [info], "data": data, "rows": rows, "labels": labels}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="hxdem compare", description="Compare hxdem results on one page.")
    p.add_argument("results", nargs="+", help="results.h5 files or hxdem-run output directories (two or more)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--label", action="append", default=[],
                   help="the name of a result's curve, once per result in their order (default: the case "
                        "parameters in which they differ)")
    a = p.parse_args(argv)
    why = check_modules()
    if why:
        print(f"hxdem compare: {why}", file=sys.stderr)
        return 2
    if len(a.results) < 2:
        print("hxdem compare: give two or more results to compare", file=sys.stderr)
        return 2
    try:
        results = [load(x) for x in a.results]
    except ResultsError as e:
        print(f"hxdem compare: {e}", file=sys.stderr)
        return 2
    if a.label and len(a.label) != len(results):
        print(f"hxdem compare: {len(a.label)} --label for {len(results)} results; give one per result or none",
              file=sys.stderr)
        return 2
    out = make_comparison(results, a.out, a.label or None)
    print(f"wrote {out['html']} comparing {len(results)} results ({', '.join(out['labels'])})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
