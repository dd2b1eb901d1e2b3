"""The report's figures: for each, a data function (numbers out of a Results,
nothing drawn) and a draw function that plots exactly those numbers.

Keeping the two apart is what the tests rely on: a data function is checked
against a result with a known answer, and a draw function uses nothing but its
data dictionary, so what is checked is what is plotted.

Units on the axes: lengths in m, times in s (physical), velocities in
1e-4 m/s (the paper's unit), fluxes in a power of ten of m^3/s chosen for the
data. The exchanger is drawn to scale (equal aspect): walls at x = 0 and
x = width, outlet z = 0, tubes as circles of their true radius.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional

import numpy as np

VELOCITY_UNIT = 1e-4  # [m/s] per axis unit, as the paper reports velocities
VELOCITY_LABEL = "1e-4 m/s"
TUBE_COLOUR = "0.55"
NO_MATERIAL = 0.05  # cells with a lower solid fraction hold no bed (inside tubes, above the bed)

def ten_power(values, default=0) -> int:
    """The exponent that brings the largest magnitude into [1, 1000)."""
    v = np.asarray(values, dtype=float)
    v = np.abs(v[np.isfinite(v)])
    if v.size == 0 or v.max() == 0:
        return default
    return int(math.floor(math.log10(v.max()) / 3.0) * 3) if v.max() >= 1000 or v.max() < 1 else 0


def round_value(v: float) -> float:
    """1, 2 or 5 times a power of ten, close to v (for scale arrows)."""
    if not (v > 0 and math.isfinite(v)):
        return 1.0
    e = math.floor(math.log10(v))
    m = v / 10 ** e
    return (1 if m < 1.5 else 2 if m < 3.5 else 5 if m < 7.5 else 10) * 10 ** e


# --------------------------------------------------------------- geometry

def geometry_data(r) -> Dict:
    g = r.geometry
    return {"width": float(g.width), "height": float(g.height),
            "tubes": [(float(x), float(z), float(rad)) for x, z, rad in zip(g.tubes.x, g.tubes.z, g.tubes.radius)]}


def draw_exchanger(ax, geo, tube_colour=TUBE_COLOUR, z_top=None, tubes_on_top=True):
    """Walls, outlet and inlet lines, tubes to scale; equal aspect."""
    from matplotlib.patches import Circle

    w, h = geo["width"], geo["height"]
    top = z_top if z_top is not None else h
    ax.plot([0, 0], [0, top], color="k", lw=2, solid_capstyle="butt")
    ax.plot([w, w], [0, top], color="k", lw=2, solid_capstyle="butt")
    ax.axhline(0.0, color="k", lw=0.8, ls="--")
    if top > h:
        ax.axhline(h, color="0.3", lw=0.6, ls=":")
    for x, z, rad in geo["tubes"]:
        ax.add_patch(Circle((x, z), rad, facecolor=tube_colour, edgecolor="k", lw=0.6,
                            zorder=5 if tubes_on_top else 1))
    ax.set_aspect("equal")
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")


def _figsize(geo, panels=1, z_span=None, colourbar=False, per_panel_min=2.4):
    """A figure width that keeps the exchanger legible; height from the aspect."""
    w = geo["width"]
    h = z_span if z_span is not None else geo["height"]
    panel_w = max(per_panel_min, min(11.0 / panels, 3.2 * w))
    panel_h = panel_w * h / w
    return (panel_w * panels + (1.2 if colourbar else 0.4), max(2.4, panel_h + 1.1))


def _legend_below(fig, ax, ncol=3, rows=None):
    """A legend under the whole figure, so that it neither covers the map nor squeezes it."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        fig.tight_layout()
        return
    rows = rows or int(math.ceil(len(handles) / ncol))
    height = fig.get_figheight()
    frac = min(0.4, (0.28 * rows + 0.15) / height)
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, frac, 1, 1))


# ------------------------------------------------------- Fig. 3 flow pattern

def flow_pattern_data(r) -> Dict:
    """Bulk and tracer particles (x, z, radius) at each pattern time."""
    tr = r.tracers
    frames = []
    radius_by_id = {int(i): float(rad) for i, rad in zip(r.final.id, r.final.radius)}
    for f, t in enumerate(tr.time):
        tracer_xz = np.asarray(tr.position[f][:, [0, 2]], dtype=float) if len(tr.id) else np.zeros((0, 2))
        keep = np.all(np.isfinite(tracer_xz), axis=1)
        frame = {"time": float(t), "tracer_xz": tracer_xz[keep],
                 "tracer_radius": np.array([radius_by_id.get(int(i), 0.02) for i in np.asarray(tr.id)[keep]]),
                 "bulk_xz": None, "bulk_radius": None}
        if r.bed is not None and f < len(r.bed.time):
            bed = np.asarray(r.bed.position[f][:, [0, 2]], dtype=float)
            ids = np.asarray(r.bed.id)
            is_tracer = np.isin(ids, np.asarray(tr.id))
            ok = np.all(np.isfinite(bed), axis=1) & ~is_tracer
            frame["bulk_xz"] = bed[ok]
            frame["bulk_radius"] = np.array([radius_by_id.get(int(i), 0.02) for i in ids[ok]])
        frames.append(frame)
    top = max([r.geometry.height] + [float(np.nanmax(fr["bulk_xz"][:, 1])) if fr["bulk_xz"] is not None
                                     and len(fr["bulk_xz"]) else 0.0 for fr in frames])
    return {"geometry": geometry_data(r), "frames": frames, "z_top": min(top + 0.05, 2.5 * r.geometry.height),
            "has_bulk": r.bed is not None}


def draw_flow_pattern(data):
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    geo, frames = data["geometry"], data["frames"]
    n = max(1, len(frames))
    narrow = geo["width"] < data["z_top"]
    cols = min(n, 6 if narrow else 2)
    rows = int(math.ceil(n / cols))
    z_lo = -0.05 * geo["height"]
    fw, fh = _figsize(geo, cols, z_span=data["z_top"] - z_lo)
    fig, axes = plt.subplots(rows, cols, figsize=(fw, fh * rows * 0.9), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.axis("off")
            continue
        fr = frames[k]
        for xz, rad, colour in ((fr["bulk_xz"], fr["bulk_radius"], "#c9b79c"),
                                (fr["tracer_xz"], fr["tracer_radius"], "#c0392b")):
            if xz is None or len(xz) == 0:
                continue
            d = 2 * rad
            ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=xz,
                                                transOffset=ax.transData, facecolors=colour,
                                                edgecolors="none", zorder=3 if colour == "#c0392b" else 2,
                                                rasterized=True))  # thousands of discs: a raster in the SVG
        draw_exchanger(ax, geo, z_top=data["z_top"])
        ax.set_ylim(z_lo, data["z_top"])
        ax.set_title(f"t = {fr['time']:.0f} s", fontsize=10)
        if k % cols:
            ax.set_ylabel("")
    fig.suptitle("Flow pattern: tracer layer (red)" + (" in the bulk (tan)" if data["has_bulk"] else "")
                 + ", physical time", fontsize=11)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------- Fig. 4 RT profile

def rt_profile_data(r) -> Dict:
    """Each tracer's RT at its initial x, the censored ones, and the binned
    profile as the results store it: each bin's mean with the engine's 95 %
    bootstrap interval of that mean, its censored tracers (still inside at the
    stop) and the mean with those counted at the stop time (a lower bound).

    Nothing is re-estimated here. A file written before the engine stored the
    interval has none (NaN, `ci_stored` False); its censored counts per bin
    are then counted from the tracers that did not leave."""
    res = r.residence
    x0 = np.asarray(res.x0, dtype=float)
    rt = np.asarray(res.rt, dtype=float)
    left = np.isfinite(rt)
    prof = r.rt_profile
    bx0, bx1 = np.asarray(prof.x0, dtype=float), np.asarray(prof.x1, dtype=float)
    nan = np.full(bx0.size, math.nan)
    stored = "ci95_low" in prof and "ci95_high" in prof
    if "censored" in prof:
        censored = np.asarray(prof["censored"], dtype=np.int64)
    else:
        out = x0[~left]
        censored = np.array([int(np.count_nonzero((out >= a) & ((out <= b) if b == bx1.max() else (out < b))))
                             for a, b in zip(bx0, bx1)], dtype=np.int64)
    return {"geometry": geometry_data(r), "x0": x0[left], "rt": rt[left], "censored_x0": x0[~left],
            "bin_x0": bx0, "bin_x1": bx1, "bin_mean": np.asarray(prof.mean, dtype=float),
            "bin_count": np.asarray(prof["count"]), "bin_label": list(prof.label), "bin_censored": censored,
            "ci_low": np.asarray(prof["ci95_low"], dtype=float) if stored else nan,
            "ci_high": np.asarray(prof["ci95_high"], dtype=float) if stored else nan, "ci_stored": stored,
            "mean_censored_at_stop": np.asarray(prof["mean_censored_at_stop"], dtype=float)
            if "mean_censored_at_stop" in prof else nan,
            "mean_time": r.mean_residence_time}


def rt_axes(geo, height=4.2):
    """A figure for RT against x: tube columns as grey bands, walls as thick lines, RT = 1 dashed."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(6.5, min(11.0, 3.5 * geo["width"])), height))
    for x, _, rad in geo["tubes"]:
        ax.axvspan(x - rad, x + rad, color="0.88", zorder=0)
    ax.axvline(0.0, color="k", lw=2)
    ax.axvline(geo["width"], color="k", lw=2)
    ax.axhline(1.0, color="0.4", lw=0.8, ls="--", zorder=1)
    ax.set_xlim(-0.02 * geo["width"], 1.02 * geo["width"])
    ax.set_ylabel("RT = t / t_mean [-]")
    return fig, ax


def draw_rt_profile(data):
    geo = data["geometry"]
    fig, ax = rt_axes(geo)
    ax.plot(data["x0"], data["rt"], "o", ms=3, color="#5b7fa3", alpha=0.6, label="tracer", zorder=2)
    centres = 0.5 * (data["bin_x0"] + data["bin_x1"])
    ax.hlines(data["bin_mean"], data["bin_x0"], data["bin_x1"], colors="#c0392b", lw=2.2,
              label="bin mean", zorder=4)
    if data["ci_stored"]:
        lo, hi = data["bin_mean"] - data["ci_low"], data["ci_high"] - data["bin_mean"]
        ax.errorbar(centres, data["bin_mean"], yerr=np.vstack([lo, hi]), fmt="none", ecolor="#c0392b",
                    capsize=4, lw=1.2, zorder=4, label="95 % bootstrap CI of the mean")
    has_censored = (data["bin_censored"] > 0) & np.isfinite(data["mean_censored_at_stop"])
    if has_censored.any():
        ax.hlines(data["mean_censored_at_stop"][has_censored], data["bin_x0"][has_censored],
                  data["bin_x1"][has_censored], colors="#c0392b", lw=1.2, linestyles=":", zorder=4,
                  label="mean with censored at the stop time (lower bound)")
    finite = np.concatenate([data["rt"], data["ci_high"][np.isfinite(data["ci_high"])],
                             data["mean_censored_at_stop"][has_censored]])
    finite = finite[np.isfinite(finite)]
    top = float(np.max(finite)) * 1.06 if finite.size else 1.5
    bottom = float(np.nanmin(np.concatenate([data["rt"], [1.0]]))) * 0.94 if data["rt"].size else 0.5
    if data["censored_x0"].size:
        ax.plot(data["censored_x0"], np.full(data["censored_x0"].size, top), "^", ms=6, mfc="none",
                color="k", clip_on=False, zorder=5, label=f"did not leave ({data['censored_x0'].size})")
        top *= 1.03
    # Each bin's tracer count, and its censored tracers, under the top edge.
    for a, b, n, c in zip(data["bin_x0"], data["bin_x1"], data["bin_count"], data["bin_censored"]):
        ax.text(0.5 * (a + b), top, f"n={int(n)}" + (f"\n{int(c)} censored" if c else ""), ha="center",
                va="top", fontsize=7, color="0.25", zorder=6)
    top *= 1.07
    ax.set_ylim(bottom, top)
    ax.set_xlabel("initial x of the tracer [m]   (grey bands: tube columns; thick lines: walls)")
    title = f"Residence time across the width (t_mean = {data['mean_time']:.0f} s physical)"
    if not data["ci_stored"]:
        title += "; no stored CI in this file"
    ax.set_title(title, fontsize=11)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4, frameon=False)
    fig.tight_layout()
    return fig


# --------------------------------------------------- Fig. 5 regions / slow zones

REGION_COLOURS = {"BL": "#8e44ad", "FAR": "#e67e22", "MFRC": "#27ae60", "MFRL": "#2980b9", "MFRR": "#16a085",
                  "MFR": "#27ae60"}


def regions_data(r) -> Dict:
    f = r.fields
    return {"geometry": geometry_data(r), "regions": r.geometry.regions or {},
            "x_edges": f.x0 + f.dx * np.arange(len(f.x) + 1), "z_edges": f.z0 + f.dz * np.arange(len(f.z) + 1),
            "slow": np.asarray(f.slow_cell, dtype=float).reshape(len(f.z), len(f.x)) if f.slow_cell.size else None,
            "empty": (np.asarray(f.solid_fraction).reshape(len(f.z), len(f.x)) < NO_MATERIAL)
            if f.solid_fraction.size else None,
            "threshold": r.geometry.slow_cell_threshold}


def draw_regions(data):
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Rectangle

    geo = data["geometry"]
    fig, (a, b) = plt.subplots(1, 2, figsize=_figsize(geo, 2, colourbar=False))
    for k, (name, rects) in enumerate(data["regions"].items()):
        colour = REGION_COLOURS.get(name.rstrip("0123456789"), f"C{k}")
        for i, (x0, x1, z0, z1) in enumerate(rects):
            a.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, facecolor=colour, alpha=0.45, edgecolor=colour,
                                  lw=1, label=name if i == 0 else None))
            a.text(0.5 * (x0 + x1), 0.5 * (z0 + z1), name, ha="center", va="center", fontsize=7, rotation=90
                   if (x1 - x0) < 0.15 * geo["width"] else 0, zorder=6)
    draw_exchanger(a, geo)
    a.set_ylim(-0.03 * geo["height"], 1.03 * geo["height"])
    a.set_title("Flow regions (definition)" if data["regions"] else "Flow regions: not in this file", fontsize=10)
    if data["slow"] is not None:
        shown = np.ma.masked_where(data["empty"], data["slow"]) if data["empty"] is not None else data["slow"]
        b.pcolormesh(data["x_edges"], data["z_edges"], shown, cmap=ListedColormap(["#dfe9f3", "#c0392b"]),
                     vmin=0, vmax=1, shading="flat")
    for name, rects in data["regions"].items():
        for x0, x1, z0, z1 in rects:
            b.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, fill=False, edgecolor="k", lw=0.6, ls=":"))
    draw_exchanger(b, geo)
    b.set_ylim(-0.03 * geo["height"], 1.03 * geo["height"])
    t = data["threshold"]
    b.set_title("Slow zones (red: |v_z| < %s x bulk)" % (f"{1 - t:.2f}" if t is not None else "(1 - t)"),
                fontsize=10)
    fig.tight_layout()
    return fig


# ----------------------------------------------------- Fig. 6 velocity field

def _grid(r, name):
    f = r.fields
    a = np.asarray(getattr(f, name), dtype=float)
    return a.reshape(len(f.z), len(f.x)) if a.size else np.full((len(f.z), len(f.x)), np.nan)


def velocity_data(r, max_arrows_across=30) -> Dict:
    """|v| on every cell, arrows of (v_x, v_z) on every `stride`-th cell, a scale arrow; velocities in 1e-4 m/s."""
    f = r.fields
    vx, vz = _grid(r, "vx") / VELOCITY_UNIT, _grid(r, "vz") / VELOCITY_UNIT
    empty = _grid(r, "solid_fraction") < NO_MATERIAL
    vx, vz = np.where(empty, np.nan, vx), np.where(empty, np.nan, vz)
    speed = np.hypot(vx, vz)
    stride = max(1, int(math.ceil(len(f.x) / max_arrows_across)))
    xs, zs = np.meshgrid(np.asarray(f.x), np.asarray(f.z))
    sel = (slice(None, None, stride), slice(None, None, stride))
    finite = speed[np.isfinite(speed)]
    scale = round_value(float(np.percentile(finite, 75))) if finite.size else 1.0
    return {"geometry": geometry_data(r), "x_edges": f.x0 + f.dx * np.arange(len(f.x) + 1),
            "z_edges": f.z0 + f.dz * np.arange(len(f.z) + 1), "speed": speed,
            "arrow_x": xs[sel], "arrow_z": zs[sel], "arrow_u": vx[sel], "arrow_w": vz[sel],
            "scale_arrow": scale, "stride": stride, "cell": (f.dx, f.dz)}


def draw_velocity(data):
    import matplotlib.pyplot as plt

    geo = data["geometry"]
    fig, ax = plt.subplots(figsize=_figsize(geo, 1, colourbar=True))
    finite = data["speed"][np.isfinite(data["speed"])]
    mesh = ax.pcolormesh(data["x_edges"], data["z_edges"], np.ma.masked_invalid(data["speed"]), cmap="YlGnBu",
                         shading="flat", vmin=0, vmax=float(np.percentile(finite, 99)) if finite.size else 1)
    fig.colorbar(mesh, ax=ax, label=f"|v| [{VELOCITY_LABEL}]", shrink=0.85)
    # Arrow length: an arrow of the scale value spans 0.8 of the arrow spacing.
    span = 0.8 * data["stride"] * data["cell"][0]
    q = ax.quiver(data["arrow_x"], data["arrow_z"], data["arrow_u"], data["arrow_w"], angles="xy",
                  scale_units="xy", scale=data["scale_arrow"] / span, color="k", width=0.004,
                  headwidth=3.5, zorder=4)
    ax.quiverkey(q, 1.0, 1.035, data["scale_arrow"], f"{data['scale_arrow']:g} x {VELOCITY_LABEL}",
                 labelpos="W", coordinates="axes", color="k", fontproperties={"size": 8})
    draw_exchanger(ax, geo)
    ax.set_ylim(data["z_edges"][0], data["z_edges"][-1])
    ax.set_title("Mean velocity", fontsize=10, loc="left")
    fig.tight_layout()
    return fig


# -------------------------------------------------- Fig. 7 horizontal velocity

def vx_data(r) -> Dict:
    f = r.fields
    vx = _grid(r, "vx") / VELOCITY_UNIT
    vx = np.where(_grid(r, "solid_fraction") < NO_MATERIAL, np.nan, vx)
    return {"geometry": geometry_data(r), "x_edges": f.x0 + f.dx * np.arange(len(f.x) + 1),
            "z_edges": f.z0 + f.dz * np.arange(len(f.z) + 1), "vx": vx}


def draw_vx(data):
    import matplotlib.pyplot as plt

    geo = data["geometry"]
    fig, ax = plt.subplots(figsize=_figsize(geo, 1, colourbar=True))
    finite = np.abs(data["vx"][np.isfinite(data["vx"])])
    lim = float(np.percentile(finite, 98)) if finite.size else 1.0
    mesh = ax.pcolormesh(data["x_edges"], data["z_edges"], np.ma.masked_invalid(data["vx"]), cmap="RdBu_r",
                         vmin=-lim or -1, vmax=lim or 1, shading="flat")
    fig.colorbar(mesh, ax=ax, label=f"v_x [{VELOCITY_LABEL}]  (red: +x, blue: -x)", shrink=0.85)
    draw_exchanger(ax, geo)
    ax.set_ylim(data["z_edges"][0], data["z_edges"][-1])
    ax.set_title("Horizontal velocity v_x", fontsize=10)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------- trajectories

def trajectories_data(r) -> Dict:
    return {"geometry": geometry_data(r),
            "paths": [{"id": t.id, "x": np.asarray(t.position)[:, 0], "z": np.asarray(t.position)[:, 2],
                       "time": np.asarray(t.time)} for t in r.trajectories if len(t.time)]}


def draw_trajectories(data):
    import matplotlib.pyplot as plt

    geo = data["geometry"]
    fig, ax = plt.subplots(figsize=_figsize(geo, 1))
    for k, p in enumerate(data["paths"]):
        ax.plot(p["x"], p["z"], "-", lw=1.2, color=f"C{k % 10}", label=f"#{p['id']}")
        ax.plot(p["x"][:1], p["z"][:1], "o", ms=4, color=f"C{k % 10}")
    draw_exchanger(ax, geo)
    ax.set_ylim(-0.05 * geo["height"], 1.05 * geo["height"])
    ax.set_title("Tracked tracers (o: start)", fontsize=10)
    _legend_below(fig, ax, ncol=4)
    return fig


# ------------------------------------------------------- Figs. 8-9 voidage

def voidage_data(r) -> Dict:
    """The solid-fraction map, the areas, and each area's voidage with its
    standard error (and the paper's value for the paper case)."""
    from . import paper

    f = r.fields
    v = r.voidage
    return {"geometry": geometry_data(r), "x_edges": f.x0 + f.dx * np.arange(len(f.x) + 1),
            "z_edges": f.z0 + f.dz * np.arange(len(f.z) + 1), "solid_fraction": _grid(r, "solid_fraction"),
            "areas": r.geometry.voidage_areas or {}, "names": list(v.name),
            "voidage": np.asarray(v.voidage, dtype=float), "std_error": np.asarray(v.std_error, dtype=float),
            "paper": [_or_nan(paper.voidage_of(n)) for n in v.name] if r.is_paper_case else None}


def _or_nan(value):
    return math.nan if value is None else value


def draw_voidage_map(data):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    geo = data["geometry"]
    fig, ax = plt.subplots(figsize=_figsize(geo, 1, colourbar=True))
    mesh = ax.pcolormesh(data["x_edges"], data["z_edges"], data["solid_fraction"], cmap="cividis", vmin=0,
                         vmax=max(0.65, float(np.nanmax(data["solid_fraction"])) if data["solid_fraction"].size
                                  else 0.65), shading="flat")
    fig.colorbar(mesh, ax=ax, label="solid fraction [-]", shrink=0.85)
    for k, (name, rects) in enumerate(data["areas"].items()):
        for i, (x0, x1, z0, z1) in enumerate(rects):
            ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, fill=False, edgecolor=f"C{k + 1}", lw=1.6,
                                   zorder=6, label=name if i == 0 else None))
    draw_exchanger(ax, geo, tubes_on_top=True)
    ax.set_ylim(data["z_edges"][0], data["z_edges"][-1])
    ax.set_title("Solid fraction, voidage areas", fontsize=10)
    _legend_below(fig, ax, ncol=1 if geo["width"] < 1.5 else 3)
    return fig


def draw_voidage_bars(data):
    import matplotlib.pyplot as plt

    n = len(data["names"])
    fig, ax = plt.subplots(figsize=(max(4.5, 1.6 * n + 2), 3.6))
    x = np.arange(n)
    width = 0.38 if data["paper"] else 0.6
    ax.bar(x - (width / 2 if data["paper"] else 0), 100 * data["voidage"], width, yerr=100 * data["std_error"],
           capsize=5, color="#5b7fa3", label="hxdem (± standard error)")
    if data["paper"]:
        ax.bar(x + width / 2, 100 * np.asarray(data["paper"]), width, color="#c9b79c", label="paper")
    ax.set_xticks(x, [s.replace(" ", "\n", 1) for s in data["names"]], fontsize=8)
    ax.set_ylabel("voidage [%]")
    ax.set_ylim(0, 100)
    ax.set_title("Voidage of the areas (time average)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------- mass balance

def mass_balance_data(r) -> Dict:
    mb = r.mass_balance
    s = r.mass_balance_series
    data = {"z": np.asarray(mb.z, dtype=float), "measured": np.asarray(mb.measured, dtype=float),
            "expected": np.asarray(mb.expected, dtype=float), "series": None}
    values = [data["measured"], data["expected"]]
    if s is not None and len(s):
        m = np.asarray(s.measured, dtype=float).reshape(len(s), -1)
        # A window holds a few particle crossings: show a running mean over
        # about a fortieth of the discharge as well.
        span = max(1, len(s) // 40)
        kernel = np.ones(span) / span
        smooth = np.column_stack([np.convolve(m[:, k], kernel, mode="same") for k in range(m.shape[1])]) \
            if m.size else m
        norm = np.convolve(np.ones(len(s)), kernel, mode="same")  # edges: mean of the windows present
        # The baffle flux per window is that of the thin slab the baffle drew
        # below the outlet in it (as noisy as the crossings): smoothed alike.
        expected = np.asarray(s.expected, dtype=float)
        data["series"] = {"time": np.asarray(s.time, dtype=float), "measured": m,
                          "smoothed": smooth / norm[:, None] if m.size else m, "span": span,
                          "expected": expected,
                          "expected_smoothed": np.convolve(expected, kernel, mode="same") / norm}
        values += [m, data["series"]["expected"]]
    data["exponent"] = ten_power(np.concatenate([np.ravel(v) for v in values])) if values else 0
    return data


def draw_mass_balance(data):
    import matplotlib.pyplot as plt

    e = data["exponent"]
    unit = f"1e{e} m^3/s" if e else "m^3/s"
    s = 10.0 ** e
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    if data["series"] is not None:
        t = data["series"]["time"]
        for k, z in enumerate(data["z"]):
            ax.plot(t, data["series"]["measured"][:, k] / s, lw=0.5, alpha=0.25, color=f"C{k}")
            ax.plot(t, data["series"]["smoothed"][:, k] / s, lw=1.6, color=f"C{k}", label=f"plane z = {z:.3g} m")
        ax.plot(t, data["series"]["expected_smoothed"] / s, "k--", lw=1.5, label="baffle flux")
        span = data["series"]["span"]
        ax.set_xlabel("physical time [s]" + (f"   (thick: running mean of {span} sample windows; thin: each "
                                             "window)" if span > 1 else ""))
        ax.set_title("Mass balance: solids flux through each plane vs the baffle flux", fontsize=10)
    else:
        ax.bar(np.arange(len(data["z"])), data["measured"] / s, color="#5b7fa3", label="measured (steady part)")
        ax.axhline(float(np.mean(data["expected"])) / s if data["expected"].size else 0, color="k", ls="--",
                   label="baffle flux")
        ax.set_xticks(np.arange(len(data["z"])), [f"z = {z:.3g} m" for z in data["z"]])
        ax.set_title("Mass balance (steady average; no time series in this file)", fontsize=10)
    ax.set_ylabel(f"solids volume flux [{unit}]")
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    return fig


FIGURES = [
    # name, caption, data function, draw function
    ("flow_pattern", "Flow pattern (paper Fig. 3): the tracer layer and the bulk at the pattern times, "
     "cross-section to scale (walls, tubes), captioned in physical time.", flow_pattern_data, draw_flow_pattern),
    ("rt_profile", "Residence time profile (paper Fig. 4): every tracer's RT against its initial x, the binned "
     "mean with the engine's 95 % bootstrap confidence interval, each bin's tracer count and censored tracers, "
     "tube columns (grey) and walls; tracers that did not leave are marked at the top, and where a bin has any, "
     "its mean with them counted at the stop time (a lower bound) is dotted.", rt_profile_data, draw_rt_profile),
    ("regions", "Flow regions (paper Fig. 5): BL, FAR and the major flow regions over the geometry, beside the "
     "data-driven slow-zone map.", regions_data, draw_regions),
    ("velocity", "Velocity field (paper Fig. 6): arrows of the mean velocity over |v|, tubes in grey, with a "
     "scale arrow.", velocity_data, draw_velocity),
    ("vx", "Horizontal velocity (paper Fig. 7): v_x, showing the split at the upper tubes and the back-flow "
     "below them.", vx_data, draw_vx),
    ("trajectories", "Trajectories of the tracked tracer particles.", trajectories_data, draw_trajectories),
    ("voidage_map", "Voidage (paper Fig. 8): the time-averaged solid fraction with the voidage areas outlined.",
     voidage_data, draw_voidage_map),
    ("voidage_bars", "Voidage of the areas (paper Fig. 9), with standard errors.", voidage_data,
     draw_voidage_bars),
    ("mass_balance", "Mass balance: solids flux through each plane against the baffle flux, over time.",
     mass_balance_data, draw_mass_balance),
]


def figure_names() -> List[str]:
    return [f[0] for f in FIGURES]
