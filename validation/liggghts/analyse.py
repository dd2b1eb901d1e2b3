#!/usr/bin/python3
"""The hxdem study's analyses, computed from a LIGGGHTS run's dumps.

    analyse.py DECK_DIR [--window T0 T1] [--json OUT.json]

DECK_DIR is what make_deck.py wrote and LIGGGHTS ran in (study.json,
tracers.dump, all.dump). The definitions are hxdem's (engine/src/study.cc,
engine/src/analysis.cc), applied to the dumps:
  - residence time: a tracer leaves when its centre first crosses z = 0, the
    time interpolated linearly between the two dumps around the crossing
    (hxdem checks every 10 steps, the tracer dump here every 50); RT = t /
    mean t over the tracers that left; RT bins by the x at the start of the
    discharge.
  - region velocities and solid fractions: every sample interval inside the
    averaging window, each particle counts with the volume of its sphere
    inside the area's x-z rectangles (extended over the depth); velocity =
    sum(m phi v) / sum(m phi) over all samples, solid fraction = mean over
    samples of solid volume / (area x depth), the area the part of the
    rectangles that can hold solids (inside the side walls, less every
    tube's cross-section inside: hxdem's AreaAccumulator, DiscRectArea);
    voidage = 1 - solid fraction.
  - errors: voidages, region velocities and solid fractions from batch
    means of the samples in time order, hxdem's rule (ErrorBatches in
    engine/src/analysis.cc): floor(window / (d / v_b)) batches, at most 10
    and at most one per sample, each at least the time the bed takes to move
    one largest diameter; none (NaN) below 2 batches. RT bins from a
    bootstrap over the bin's tracers (2,000 resamples, 95 % percentile
    interval; the normalising mean held fixed).
  - mass balance: net solid volume crossing each plane between samples in
    the window over the window's time, against the baffle flux v_b W D phi_b,
    phi_b the solid fraction of the solids that crossed the outlet while the
    flux was counted: below the outlet they ride on the baffle, so at the
    window's last frame they fill the slab v_b x (counted time) deep under
    z = 0 (hxdem's DischargedSolidFraction in engine/src/discharge_recorder.cc).
  - the window is [average_start_fraction, average_end_fraction] x H / v_b,
    and ends when the last tracer leaves (hxdem stops the run there), or at
    the first sample at which the bed surface lies below the inlet (z = H) +
    surface_margin, whichever is first: hxdem's rule (BedSurfaceHeight in
    engine/src/analysis.cc: columns at least two largest diameters wide, the
    highest particle top in each, the lowest column).
Times are physical (simulated x K), velocities physical (simulated / K).

The dumps are read a frame at a time and reduced as they are read (the paper
case's all.dump is 1.5 GB, 1,488 frames of 19,201 spheres): the memory is a
few frames' worth, whatever the length of the run.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

# Gauss-Legendre nodes for the z integral of the sphere-rectangle volume.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(48)


def _chord_integral(s, rho):
    """Integral of the chord 2 sqrt(rho^2 - s^2) from -rho to s (clamped)."""
    rho = np.maximum(rho, 0.0)
    safe = np.where(rho > 0, rho, 1.0)
    u = np.clip(s / safe, -1.0, 1.0)
    inner = s * np.sqrt(np.maximum(rho * rho - s * s, 0.0)) + rho * rho * np.arcsin(u) + 0.5 * math.pi * rho * rho
    out = np.where(s <= -rho, 0.0, np.where(s >= rho, math.pi * rho * rho, inner))
    return np.where(rho > 0, out, 0.0)


def disc_rect_area(cx, cz, r, rect):
    """Area of the disc of radius r centred at (cx, cz) inside the rectangle x0<=x<=x1, z0<=z<=z1: a tube's
    cross-section inside an area. hxdem's DiscRectArea (engine/src/analysis.cc): the chord's integral
    1/2 (u h + r^2 asin(u/r)), h = sqrt(r^2 - u^2), on pieces split where the circle crosses z0 or z1."""
    x0, x1, z0, z1 = rect
    a, b = max(x0 - cx, -r), min(x1 - cx, r)
    lo, hi = z0 - cz, z1 - cz
    if not (a < b) or not (lo < hi) or hi <= -r or lo >= r:
        return 0.0

    def h(u):
        return math.sqrt(max(0.0, r * r - u * u))

    def chord(u):
        return 0.5 * (u * h(u) + r * r * math.asin(min(1.0, max(-1.0, u / r))))

    cuts = [a, b]
    for e in (lo, hi):
        if abs(e) < r:
            cuts += [s for s in (-h(e), h(e)) if a < s < b]
    cuts.sort()
    area = 0.0
    for u0, u1 in zip(cuts, cuts[1:]):
        if not u1 > u0:
            continue
        hm = h(0.5 * (u0 + u1))
        if not min(hi, hm) > max(lo, -hm):
            continue
        part = chord(u1) - chord(u0)
        top = hi * (u1 - u0) if hi < hm else part
        bottom = lo * (u1 - u0) if lo > -hm else -part
        area += top - bottom
    return area


def solids_area(rects, width, tubes):
    """An area's part that can hold solids [m^2], hxdem's rule (AreaAccumulator): its rectangles inside the side
    walls 0 <= x <= width, less every tube's cross-section inside them."""
    s = 0.0
    for r in rects:
        inside = (max(r["x0"], 0.0), min(r["x1"], width), r["z0"], r["z1"])
        s += max(0.0, inside[1] - inside[0]) * (inside[3] - inside[2])
        s -= sum(disc_rect_area(t["x"], t["z"], t["radius"], inside) for t in tubes)
    return s


def sphere_rect_volume(xc, zc, r, rect):
    """Volume of spheres (centres xc, zc; radii r; arrays) inside the prism x0<=x<=x1, z0<=z<=z1."""
    x0, x1, z0, z1 = rect
    vol = np.zeros_like(xc)
    near = (x1 > xc - r) & (x0 < xc + r) & (z1 > zc - r) & (z0 < zc + r)
    if not near.any():
        return vol
    xc, zc, r = xc[near], zc[near], r[near]
    a, b = x0 - xc, x1 - xc
    ta = np.arcsin(np.clip((z0 - zc) / r, -1.0, 1.0))
    tb = np.arcsin(np.clip((z1 - zc) / r, -1.0, 1.0))
    half = 0.5 * (tb - ta)
    t = (ta + tb)[:, None] * 0.5 + half[:, None] * _GL_X[None, :]
    rho = r[:, None] * np.cos(t)
    area = _chord_integral(b[:, None], rho) - _chord_integral(a[:, None], rho)
    v = (area * rho * _GL_W[None, :]).sum(axis=1) * half
    inside = (a <= -r) & (b >= r) & (z0 <= zc - r) & (z1 >= zc + r)
    v = np.where(inside, 4.0 / 3.0 * math.pi * r ** 3, v)
    vol[near] = v
    return vol


def dump_frames(path):
    """The frames of a LAMMPS text dump, one at a time: yields (step, columns, data[atom, column]).

    A frame cut short at the end of the file (a dump still being written) is
    left out; the atom count must stay that of the first frame."""
    with open(path) as f:
        n = cols = None
        while True:
            head = [f.readline() for _ in range(9)]
            if not head[8].endswith("\n"):
                return
            step, count = int(head[1]), int(head[3])
            if n is None:
                n, cols = count, head[8].split()[2:]
            elif count != n:
                sys.exit(f"analyse: {path}: the frame of step {step} has {count} atoms, the first had {n}: "
                         "analyse.py needs a constant atom count (dump_modify sort id, no inserted or deleted atoms)")
            body = [f.readline() for _ in range(n)]
            if n and not body[-1].endswith("\n"):
                return
            yield step, cols, np.array(" ".join(body).split(), dtype=float).reshape(n, len(cols))


MAX_ERROR_BATCHES = 10  # hxdem's kMaxErrorBatches


def error_batches(samples, duration, correlation_time):
    """hxdem's ErrorBatches: batches at least correlation_time long, at most 10 and one per sample."""
    if samples < 2:
        return 0
    fit = MAX_ERROR_BATCHES
    if correlation_time > 0:
        fit = math.floor(duration / correlation_time * (1.0 + 1e-9))
    return int(min(fit, MAX_ERROR_BATCHES, samples))


def batch_error(values, nb):
    """Standard error of the mean from nb consecutive batch means (hxdem's BatchMeansError)."""
    values = np.asarray(values, dtype=float)
    return ratio_batch_error(values, np.ones_like(values), nb)


def ratio_batch_error(num, den, nb):
    """Batch-means error of sum(num)/sum(den) over samples in time order (hxdem's RatioBatchMeansError):
    each batch's ratio of sums about the whole ratio; batches with no denominator left out."""
    num, den = np.asarray(num, float), np.asarray(den, float)
    nb = min(nb, len(num))
    if nb < 2 or not den.sum() > 0:
        return float("nan")
    idx = (np.arange(len(num)) * nb) // len(num)
    sums = [(num[idx == b].sum(), den[idx == b].sum()) for b in range(nb)]
    ratios = np.array([n_ / d_ for n_, d_ in sums if d_ > 0])
    if len(ratios) < 2:
        return float("nan")
    whole = num.sum() / den.sum()
    return float(math.sqrt(((ratios - whole) ** 2).sum() / (len(ratios) - 1) / len(ratios)))


def bed_surface(x, z, r, width, column_width):
    """hxdem's BedSurfaceHeight: the lowest over columns of the highest particle top (-inf: an empty column)."""
    n = max(1, int(math.floor(width / column_width * (1.0 + 1e-9))))  # as hxdem: 0.6 / 0.2 is 3 columns
    inside = (x >= 0.0) & (x <= width)
    col = np.minimum(n - 1, (x[inside] / width * n).astype(int))
    top = np.full(n, -np.inf)
    np.maximum.at(top, col, z[inside] + r[inside])
    return float(top.min())


def rt_profile(x0, times, edges, labels, rng_seed=1, resamples=2000):
    """RT bins as hxdem's RtProfile, plus censored counts and a bootstrap interval of each bin's mean RT."""
    x0, times = np.asarray(x0, float), np.asarray(times, float)
    left = np.isfinite(times)
    mean_t = times[left].mean() if left.any() else float("nan")
    rt = times / mean_t
    rng = np.random.default_rng(rng_seed)
    out = []
    for b in range(len(edges) - 1):
        last = b == len(edges) - 2
        inb = (x0 >= edges[b]) & ((x0 < edges[b + 1]) | (last & (x0 == edges[b + 1])))
        vals = rt[inb & left]
        row = dict(label=labels[b] if b < len(labels) else f"bin {b + 1}", x0=edges[b], x1=edges[b + 1],
                   count=int(len(vals)), censored=int((inb & ~left).sum()),
                   mean=float(vals.mean()) if len(vals) else float("nan"), ci_lo=float("nan"), ci_hi=float("nan"))
        if len(vals) >= 2:
            boots = rng.choice(vals, size=(resamples, len(vals)), replace=True).mean(axis=1)
            row["ci_lo"], row["ci_hi"] = (float(v) for v in np.percentile(boots, [2.5, 97.5]))
        out.append(row)
    return out, float(mean_t)


def analyse(deck_dir, window=None):
    cfg = json.load(open(os.path.join(deck_dir, "study.json")))
    g, an, num = cfg["geometry"], cfg["analysis"], cfg["numerics"]
    K, dt = g["time_scale"], num["dt"]
    d = max(s["diameter"] for s in cfg["sizes"])
    density = cfg["materials"]["particle"]["density"]

    # Residence times: each tracer's first frame below z = 0, interpolated
    # with the frame before, frame by frame.
    x0 = exit_t = z_prev = None
    t_prev = None
    for step, cols, tr in dump_frames(os.path.join(deck_dir, "tracers.dump")):
        ci = {c: k for k, c in enumerate(cols)}
        t = step * dt * K
        z = tr[:, ci["z"]]
        if x0 is None:
            x0 = tr[:, ci["x"]].copy()
            exit_t = np.full(len(z), np.nan)
            exit_t[z < 0.0] = t
        else:
            new = np.isnan(exit_t) & (z < 0.0)
            zp, zn = z_prev[new], z[new]
            frac = np.where(zp > zn, zp / np.where(zp > zn, zp - zn, 1.0), 1.0)
            exit_t[new] = t_prev + frac * (t - t_prev)
        z_prev, t_prev = z, t
    if x0 is None:
        sys.exit(f"analyse: {os.path.join(deck_dir, 'tracers.dump')} holds no frame")
    t_last = t_prev
    edges = an["rt_bin_edges"] or cfg.get("rt_bin_edges_from_hxdem") or []
    if len(edges) < 2:
        sys.exit("analyse: the case has automatic RT bins; give analysis.rtBinEdges in the case")
    bins, mean_t = rt_profile(x0, exit_t, edges, an["rt_bin_labels"])
    n_out = int(np.isfinite(exit_t).sum())
    t_stop = float(np.nanmax(exit_t)) if n_out == len(exit_t) else float(t_last)

    # Samples of every particle, frame by frame: the window is known before
    # the first frame but for its end at the first sample with the bed
    # surface below the inlet + margin (hxdem's DischargeRecorder: averages
    # only while the exchanger is full), and no frame from that one on is
    # averaged, so reading stops there. The default margin is the case
    # library's (2 mean diameters) for a study.json written before the field
    # existed.
    t0, t1 = window if window else (an["average_start_fraction"] * an["reference_time"],
                                     an["average_end_fraction"] * an["reference_time"])
    requested = (t0, t1)
    t1 = min(t1, t_stop)
    margin = an.get("surface_margin", 2.0 * d)
    level = g["height"] + margin
    depth = g["depth"]
    planes = an["flux_planes_z"]
    areas = [("region", a) for a in an["regions"]] + [("voidage", a) for a in an["voidage_areas"]]
    # The solid fraction is over the part that can hold solids, as hxdem's: inside the walls, outside the tubes.
    area_m2 = [solids_area(a["rects"], g["width"], g.get("tubes", [])) for _, a in areas]
    series = [([], [], [], []) for _ in areas]  # per area and kept sample: m, m vx, m vz, solid fraction
    crossed = np.zeros(len(planes))
    flux_time = 0.0
    vol = None
    prev = last = None  # the frame before (index, time, z); the last kept frame (time, x, z, radius)
    samples = particles = 0
    surface_below_at = float("nan")
    for f_, (step, cols, al) in enumerate(dump_frames(os.path.join(deck_dir, "all.dump"))):
        ca = {c: k for k, c in enumerate(cols)}
        ts = step * dt * K
        x, zz, rr = al[:, ca["x"]], al[:, ca["z"]], al[:, ca["radius"]]
        if vol is None:
            vol, particles = 4.0 / 3.0 * math.pi * rr ** 3, len(rr)
        below = not bed_surface(x, zz, rr, g["width"], 2.0 * d) >= level
        if below:
            surface_below_at = float(ts)
        # A frame at or after the first one below the level is averaged only
        # if that frame closes the window exactly (hxdem: ts < surface_below_at
        # applies when surface_below_at < t1).
        if t0 <= ts <= t1 and not (below and ts < t1):
            for k, (_, area) in enumerate(areas):
                v = sum(sphere_rect_volume(x, zz, rr, (r["x0"], r["x1"], r["z0"], r["z1"])) for r in area["rects"])
                mw = density * v
                m, mvx, mvz, solid = series[k]
                m.append(mw.sum())
                mvx.append((mw * al[:, ca["vx"]]).sum() / K)
                mvz.append((mw * al[:, ca["vz"]]).sum() / K)
                solid.append(v.sum() / (area_m2[k] * depth))
            if f_ > 0:
                zp = prev[2]
                for k, zpl in enumerate(planes):
                    crossed[k] += vol[(zp >= zpl) & (zz < zpl)].sum() - vol[(zp < zpl) & (zz >= zpl)].sum()
                flux_time += ts - prev[1]
            last = (ts, x, zz, rr)
            samples += 1
        if below:
            break
        prev = (f_, ts, zz)
    if vol is None:
        sys.exit(f"analyse: {os.path.join(deck_dir, 'all.dump')} holds no frame")
    if not math.isnan(surface_below_at) and surface_below_at < t1:
        t1 = surface_below_at
        why = f"the bed surface fell below inlet + margin ({level:.3f} m) at {t1:.1f} s"
    else:
        why = f"the discharge ended at {t1:.1f} s" if t1 < requested[1] else ""
    t0 = min(t0, t1)
    note = (f"averaging window shortened to [{t0:.1f}, {t1:.1f}] s: {why}" if why
            else f"averaging window [{t0:.1f}, {t1:.1f}] s as requested")
    if samples < 2:
        sys.exit(f"analyse: fewer than 2 samples in the window [{t0}, {t1}] s")

    correlation_time = d / g["baffle_speed"]
    nb = error_batches(samples, t1 - t0, correlation_time)
    regions, voidages = [], []
    for k, (kind, area) in enumerate(areas):
        m, mvx, mvz, solid = (np.array(c) for c in series[k])
        if kind == "voidage":
            voidages.append(dict(name=area["name"], voidage=float(1.0 - solid.mean()), err=batch_error(solid, nb),
                                 samples=int(len(solid))))
            continue
        filled = m.sum() > 0
        regions.append(dict(name=area["name"], vx=float(mvx.sum() / m.sum()) if filled else float("nan"),
                            vz=float(mvz.sum() / m.sum()) if filled else float("nan"),
                            vx_err=ratio_batch_error(mvx, m, nb), vz_err=ratio_batch_error(mvz, m, nb),
                            area=area_m2[k], solid_fraction=float(solid.mean()),
                            solid_fraction_err=batch_error(solid, nb), samples=int(len(solid))))

    # Mass balance: the crossings were summed above; phi_b from the last
    # kept frame's slab under the outlet.
    t_end, x, zz, rr = last
    lo = max(g["baffle_z0"] - g["baffle_speed"] * t_end, -g["baffle_speed"] * flux_time)
    slab = sphere_rect_volume(x, zz, rr, (0.0, g["width"], lo, 0.0)).sum()
    phi_b = float(slab / (g["width"] * -lo * depth)) if lo < 0 else float("nan")
    expected = g["baffle_speed"] * g["width"] * depth * phi_b
    flux = [dict(z=zpl, measured=crossed[k] / flux_time, expected=expected,
                 relative_error=crossed[k] / flux_time / expected - 1.0 if expected > 0 else float("nan")) for k, zpl in enumerate(planes)]
    return dict(code="LIGGGHTS 3.8.0", deck=os.path.abspath(deck_dir), window=[t0, t1], samples=samples,
                requested_window=list(requested), window_note=note, surface_below_at=surface_below_at,
                error_batches=nb, correlation_time=correlation_time,
                tracers=dict(total=int(len(exit_t)), out=n_out, not_out=int(len(exit_t) - n_out),
                             mean_residence_time=mean_t),
                residence=[dict(x0=float(a), time=float(b)) for a, b in zip(x0, exit_t)],
                rt_profile=bins, regions=regions, voidages=voidages, mass_balance=flux,
                baffle_layer_solid_fraction=phi_b, particles=particles, discharge_end=t_stop)


def to_json(obj):
    """JSON text with NaN written as null (JSON has no NaN), as hxdem's summary does."""
    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, list):
            return [clean(v) for v in o]
        return o
    return json.dumps(clean(obj), indent=2) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("deck_dir")
    ap.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                    help="averaging window, physical seconds (default: the case's)")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()
    res = analyse(args.deck_dir, args.window)
    text = to_json(res)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
