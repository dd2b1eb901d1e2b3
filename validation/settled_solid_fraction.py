#!/usr/bin/python3
"""Solid fraction of the settled bed of hxdem runs, away from walls, tubes and surface.

    settled_solid_fraction.py RUN_DIR...

Each RUN_DIR is an hxdem-run --out directory with results.h5 and the case.json
it ran (validation/sensitivity.sh writes both). The bed is the first frame of
particles/bed/position (the pattern of t = 0, taken 10 steps into the discharge:
the settled bed; the case must list 0 in output.patternTimes, as
cases/quick.json does). The box: the whole (periodic) depth, x from 2 d off each side wall, z
from 2 d above the highest tube to 2 d below the bed top (the highest sphere
top). Its solid fraction is the share of a grid of points 1/10 d apart that
lies inside a sphere (periodic images along y included). Also printed: the
bed top and the mean solid fraction from the baffle to the bed top, tubes
taken out (N v / ((W (top - baffle) - tube area) D)).

Needs numpy and h5py (Debian's python3-numpy, python3-h5py) and hxdem-run
(for the geometry, via hxdem_summary.run_config).
"""
import math
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hxdem_summary  # noqa: E402


def settled(run_dir, hxdem_run=hxdem_summary.DEFAULT_HXDEM_RUN):
    cfg = hxdem_summary.run_config(run_dir, hxdem_run)
    if cfg is None:
        sys.exit(f"{run_dir}: no case.json beside the results")
    g = cfg["geometry"]
    with h5py.File(os.path.join(run_dir, "results.h5"), "r") as f:
        times = f["particles/bed/position/time"][:]
        x = f["particles/bed/position/value"][0] if len(times) else None
    if len(cfg["sizes"]) != 1:
        sys.exit(f"{run_dir}: polydisperse beds need each particle's radius, which results.h5 does not hold")
    radius = 0.5 * cfg["sizes"][0]["diameter"]
    d = 2 * radius
    # The first frame is the pattern of t = 0, taken at the first observation of
    # the discharge (10 steps in): the baffle has moved by far less than a diameter.
    if x is None or times[0] * g["baffle_speed"] > 0.01 * d:
        sys.exit(f"{run_dir}: no bed frame at the start of the discharge (output.patternTimes must list 0)")
    width, depth, bottom = g["width"], g["depth"], g["baffle_z0"]
    top = float(x[:, 2].max() + radius)
    tube_top = max((t["z"] + t["radius"] for t in g["tubes"]), default=bottom)
    x0, x1, z0, z1 = 2 * d, width - 2 * d, tube_top + 2 * d, top - 2 * d
    if z1 - z0 < 2 * d:
        sys.exit(f"{run_dir}: the bed above the tubes ({tube_top:.3f} to {top:.3f} m) leaves no interior box")
    h = d / 10
    gx = np.arange(x0 + h / 2, x1, h)
    gy = np.arange(h / 2, depth, h)
    gz = np.arange(z0 + h / 2, z1, h)
    inside = np.zeros((len(gx), len(gy), len(gz)), dtype=bool)
    periodic = g["periodic_depth"]
    for p in x:
        for shift in ((-depth, 0.0, depth) if periodic else (0.0,)):
            c = p + np.array([0.0, shift, 0.0])
            ix = (gx > c[0] - radius) & (gx < c[0] + radius)
            iy = (gy > c[1] - radius) & (gy < c[1] + radius)
            iz = (gz > c[2] - radius) & (gz < c[2] + radius)
            if not (ix.any() and iy.any() and iz.any()):
                continue
            dx = (gx[ix] - c[0])[:, None, None]
            dy = (gy[iy] - c[1])[None, :, None]
            dz = (gz[iz] - c[2])[None, None, :]
            block = dx * dx + dy * dy + dz * dz < radius * radius
            sub = inside[np.ix_(ix, iy, iz)]
            inside[np.ix_(ix, iy, iz)] = sub | block
    tube_area = sum(math.pi * t["radius"] ** 2 for t in g["tubes"] if t["z"] < top)
    mean = len(x) * 4 / 3 * math.pi * radius ** 3 / ((width * (top - bottom) - tube_area) * depth)
    return dict(interior=float(inside.mean()), box=(x0, x1, z0, z1), top=top, mean=mean, particles=len(x))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("| run | particles | bed top [m] | mean solid fraction, baffle to top | interior solid fraction | box x, z [m] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for d in sys.argv[1:]:
        s = settled(d)
        b = s["box"]
        print(f"| {os.path.basename(os.path.normpath(d))} | {s['particles']} | {s['top']:.3f} | {s['mean']:.3f} | "
              f"{s['interior']:.3f} | {b[0]:.2f}–{b[1]:.2f}, {b[2]:.3f}–{b[3]:.3f} |")


if __name__ == "__main__":
    main()
