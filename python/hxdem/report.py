"""The report of one result: every figure as PNG and SVG, a summary table, and
an HTML page (report.html) that shows them all.

    python3 -m hxdem.report RESULTS.h5|DIR --out OUT

The page embeds the PNGs (it opens stand-alone, e.g. as a mail attachment)
and links each PNG and SVG file beside it; it loads nothing from the network.
"""
from __future__ import annotations

import argparse
import base64
import html
import math
import os
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import paper
from .results import Results, ResultsError, load

REQUIRED = ("numpy", "h5py", "matplotlib")
DEBIAN_PACKAGES = "python3-numpy python3-h5py python3-matplotlib"


def check_modules() -> Optional[str]:
    """None, or a message naming the missing Python modules and the packages to install."""
    missing = []
    for m in REQUIRED:
        try:
            __import__(m)
        except ImportError:
            missing.append(m)
    if missing:
        return (f"the report needs the Python module(s) {', '.join(missing)}; install them with "
                f"`apt-get install {DEBIAN_PACKAGES}` (scripts/setup.sh does)")
    return None


def _matplotlib():
    import matplotlib
    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 130, "font.size": 9, "svg.fonttype": "none",
                         "savefig.bbox": "tight"})
    return plt


# ------------------------------------------------------------- summary table

def _region(r: Results, name: str):
    names = list(r.regions.name)
    return names.index(name) if name in names else None


def _fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if isinstance(v, (int, np.integer)):
        return f"{int(v):,}"
    return f"{v:.{digits}g}"


def summary_rows(r: Results) -> List[Dict]:
    """Rows of the summary table: quantity, unit, our value (number or text), the paper's (paper case only)."""
    on_paper = r.is_paper_case
    rows: List[Dict] = []

    def add(group, quantity, unit, ours, paper_value=None, text=None, error=None, key=None):
        # `key` identifies the row across results (compare); the quantity may name a bin.
        rows.append({"group": group, "quantity": quantity, "unit": unit, "value": ours, "error": error,
                     "text": text, "paper": paper_value if on_paper else None, "key": key or quantity})

    run = r.run
    add("run", "case", "", None, text=r.name or "(unnamed)")
    add("run", "time-scale factor K", "-", float(r.time_scale))
    add("run", "particles", "", int(run.get("particles", 0)))
    add("run", "time steps (settle + discharge)", "", int(run.get("steps", 0)),
        text=f"{int(run.get('steps', 0)):,} ({int(run.get('settle_steps', 0)):,} + "
             f"{int(run.get('discharge_steps', 0)):,})")
    add("run", "time step dt", "s", run.get("dt"))
    add("run", "discharge, physical", "s", run.get("discharge_physical_time"))
    add("run", "wall time", "s", run.get("wall_seconds"))
    add("run", "throughput", "particle-steps/s", run.get("particle_steps_per_second"))
    add("run", "threads", "", int(run.get("threads", 0)))
    if r.replicas > 1:
        add("run", "replicas pooled (seeds from run/seed on)", "", r.replicas)
    add("run", "engine version", "", None, text=r.engine_version)
    add("run", "case hash", "", None, text=r.case_hash)

    add("residence", "mean residence time, physical", "s", r.mean_residence_time)
    add("residence", "tracers out / tagged", "", r.tracers_out, text=f"{r.tracers_out} / {r.tracers_total}")
    rt = np.asarray(r.residence.rt, dtype=float)
    rt = rt[np.isfinite(rt)]
    add("residence", "RT spread (standard deviation over tracers)", "-", float(rt.std(ddof=1)) if rt.size > 1
        else None)
    means = np.asarray(r.rt_profile.mean, dtype=float)
    if np.isfinite(means).any():
        labels = list(r.rt_profile.label)
        i_lo, i_hi = int(np.nanargmin(means)), int(np.nanargmax(means))
        add("residence", f"RT, smallest bin mean ({labels[i_lo]})", "-", float(means[i_lo]), paper.RT_MIN,
            key="RT, smallest bin mean")
        add("residence", f"RT, largest bin mean ({labels[i_hi]})", "-", float(means[i_hi]), paper.RT_MAX,
            key="RT, largest bin mean")

    def region_error(column, i, scale=1.0):
        # The stored standard error (batch means, or between replicas when
        # pooled); None where the file has none or it is NaN (too few batches).
        if column not in r.regions:
            return None
        e = float(r.regions[column][i])
        return e / scale if math.isfinite(e) else None

    for i, (name, vz) in enumerate(zip(r.regions.name, r.regions.vz)):
        add("regions", f"{name}: downward speed -v_z", "1e-4 m/s", -float(vz) / 1e-4,
            paper.REGION_DOWNWARD_SPEED.get(name, math.nan) / 1e-4 if name in paper.REGION_DOWNWARD_SPEED
            else None, error=region_error("vz_std_error", i, 1e-4))
    for i, (name, vx) in enumerate(zip(r.regions.name, r.regions.vx)):
        add("regions", f"{name}: horizontal v_x", "1e-4 m/s", float(vx) / 1e-4,
            error=region_error("vx_std_error", i, 1e-4))
    for i, (name, phi) in enumerate(zip(r.regions.name, r.regions.solid_fraction)):
        add("regions", f"{name}: solid fraction", "-", float(phi), error=region_error("solid_fraction_std_error", i))
    c, l = _region(r, "MFRC"), _region(r, "MFRL")
    if c is not None and l is not None and r.regions.area[l] > 0:
        add("regions", "flow area ratio MFRC : MFRL", "-", float(r.regions.area[c] / r.regions.area[l]),
            paper.AREA_RATIO_MFRC_MFRL)

    for name, v, e in zip(r.voidage.name, r.voidage.voidage, r.voidage.std_error):
        p = paper.voidage_of(name)
        add("voidage", f"voidage, {name}", "%", 100 * float(v), None if p is None else 100 * p,
            error=100 * float(e))

    rel = np.asarray(r.mass_balance.relative_error, dtype=float)
    rel = rel[np.isfinite(rel)]  # NaN: no window to average over
    if rel.size:
        add("mass balance", "flux through the planes vs the baffle flux", "%", None,
            text=f"{100 * rel.min():+.1f} … {100 * rel.max():+.1f} % over {rel.size} planes")
    return rows


def _cell(row, key="value"):
    if key == "value" and row["text"] is not None:
        return row["text"]
    v = row[key]
    s = _fmt(v, 4)
    if key == "value" and row["error"] is not None and v is not None:
        s += f" ± {_fmt(row['error'], 2)}"
    return s


# ---------------------------------------------------------------------- HTML

_CSS = """body{font-family:sans-serif;max-width:1150px;margin:1.5em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.8em;border-bottom:1px solid #ccc}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.9em;color:#444}table{border-collapse:collapse;font-size:.9em}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}
th{background:#f2f2f2}.note{font-size:.85em;color:#555}"""

# Sets <body data-images="ok N"> or "missing: a, b" once the page has loaded,
# so a headless browser's DOM dump tells whether every image rendered.
_IMAGE_CHECK = """<script>window.addEventListener('load',function(){var bad=[],n=0;
document.querySelectorAll('img').forEach(function(i){n++;if(!i.complete||i.naturalWidth===0)bad.push(i.alt);});
document.body.setAttribute('data-images',bad.length?'missing: '+bad.join(', '):'ok '+n);});</script>"""


def summary_html(rows: Sequence[Dict], with_paper: bool) -> str:
    head = "<tr><th>quantity</th><th>unit</th><th>hxdem</th>" + ("<th>paper</th>" if with_paper else "") + "</tr>"
    body = []
    group = None
    for row in rows:
        if row["group"] != group:
            group = row["group"]
            body.append(f"<tr><th colspan='{4 if with_paper else 3}'>{html.escape(group)}</th></tr>")
        cells = [html.escape(row["quantity"]), html.escape(row["unit"])]
        body.append("<tr><td>" + "</td><td>".join(cells) + f"</td><td class='n'>{html.escape(_cell(row))}</td>"
                    + (f"<td class='n'>{html.escape(_cell(row, 'paper'))}</td>" if with_paper else "") + "</tr>")
    return "<table>" + head + "".join(body) + "</table>"


def page(title: str, intro: str, figures: Sequence[Dict], tables: str) -> str:
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{_CSS}</style>{_IMAGE_CHECK}</head><body>", f"<h1>{html.escape(title)}</h1>", intro,
             "<h2>Summary</h2>", tables]
    for fig in figures:
        with open(fig["png_path"], "rb") as fh:
            data = base64.b64encode(fh.read()).decode("ascii")
        parts.append(f"<h2 id='{fig['name']}'>{html.escape(fig['title'])}</h2><figure>"
                     f"<img alt='{fig['name']}' src='data:image/png;base64,{data}'>"
                     f"<figcaption>{html.escape(fig['caption'])} Files: <a href='{fig['png']}'>{fig['png']}</a>, "
                     f"<a href='{fig['svg']}'>{fig['svg']}</a>.</figcaption></figure>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def save_figure(fig, out_dir: str, name: str) -> Dict:
    import matplotlib.pyplot as plt

    png, svg = f"{name}.png", f"{name}.svg"
    fig.savefig(os.path.join(out_dir, png))
    fig.savefig(os.path.join(out_dir, svg))
    plt.close(fig)
    return {"name": name, "png": png, "svg": svg, "png_path": os.path.join(out_dir, png)}


def make_report(r: Results, out_dir: str) -> Dict:
    """Writes OUT/report.html and OUT/<figure>.png|.svg for every figure. Returns
    {"html": path, "figures": [...], "data": {name: figure data}}."""
    from . import figures

    _matplotlib()
    os.makedirs(out_dir, exist_ok=True)
    written, data = [], {}
    for name, caption, data_fn, draw_fn in figures.FIGURES:
        d = data_fn(r)
        data[name] = d
        info = save_figure(draw_fn(d), out_dir, name)
        info.update(caption=caption, title=caption.split(":")[0])
        written.append(info)
    rows = summary_rows(r)
    k = r.time_scale
    intro = (f"<p>{html.escape(r.case.get('description', '')) or ''}</p>"
             f"<p class='note'>Source: <code>{html.escape(os.path.abspath(r.path))}</code>. Times are physical "
             f"(simulated × K) and velocities physical (simulated / K), K = {k:g}. Velocities in 1e-4 m/s, "
             f"v_z &lt; 0 downward. Format version {r.format_version}"
             + ("; this file predates the bulk snapshots, the flux series and the stored geometry (format 2), "
                "so those parts are missing" if r.format_version < 2 else "") + ".</p>")
    notes = r.geometry.area_notes
    if notes:
        # Why a default region or area is missing from the tables, or cut at a wall.
        intro += ("<p class='note'>Left out of the default areas:</p><ul class='note'>"
                  + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    title = f"hxdem report: {r.name or 'case'} (K = {k:g})"
    text = page(title, intro, written, summary_html(rows, r.is_paper_case))
    path = os.path.join(out_dir, "report.html")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return {"html": path, "figures": written, "data": data, "summary": rows}


def markdown(r: Results, report: Dict, image_prefix: str) -> str:
    """The report as a Markdown fragment for the docs: the summary table (with the paper's column for the
    paper case) and a table of every figure, each image linked as IMAGE_PREFIX + its PNG file name."""
    with_paper = r.is_paper_case
    lines = [f"Result: {r.name or 'case'}, K = {r.time_scale:g}, {int(r.run.get('particles', 0)):,} particles, "
             f"engine {r.engine_version}, case hash {r.case_hash}.", "",
             "| quantity | unit | hxdem |" + (" paper |" if with_paper else ""),
             "| --- | --- | ---: |" + (" ---: |" if with_paper else "")]
    for row in report["summary"]:
        cells = [row["quantity"], row["unit"] or "", _cell(row)] + ([_cell(row, "paper")] if with_paper else [])
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    lines += ["", "| figure | what it shows |", "| --- | --- |"]
    for fig in report["figures"]:
        title, colon, rest = fig["caption"].partition(":")
        rest = rest.strip()
        if rest[1:2].isalpha():  # a word, not a symbol such as v_x
            rest = rest[:1].upper() + rest[1:]
        text = f"**{title.rstrip('.')}.**" + (f" {rest}" if colon and rest else "")
        lines.append(f"| ![{fig['name']}]({image_prefix}{fig['png']}) | " + text.replace("|", "\\|") + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="hxdem report", description="Figures and summary of one hxdem result.")
    p.add_argument("results", help="results.h5, or the directory hxdem-run wrote")
    p.add_argument("--out", required=True, help="output directory (created; files in it replaced)")
    p.add_argument("--markdown", metavar="FILE", help="also write the summary and the figure table as Markdown")
    p.add_argument("--image-prefix", default="", help="path put before each PNG name in --markdown's links")
    a = p.parse_args(argv)
    why = check_modules()
    if why:
        print(f"hxdem report: {why}", file=sys.stderr)
        return 2
    try:
        r = load(a.results)
    except ResultsError as e:
        print(f"hxdem report: {e}", file=sys.stderr)
        return 2
    try:
        out = make_report(r, a.out)
    except OSError as e:
        print(f"hxdem report: cannot write the report to {a.out}: {e} (choose a writable --out)", file=sys.stderr)
        return 2
    if a.markdown:
        with open(a.markdown, "w", encoding="utf-8") as fh:
            fh.write(markdown(r, out, a.image_prefix))
    print(f"wrote {out['html']} and {len(out['figures'])} figures (PNG and SVG) in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
