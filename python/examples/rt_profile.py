# The report's RT profile (paper Fig. 4) in a few lines: every tracer's
# residence time against its initial x, the binned mean, the tube columns.
# usage: python3 rt_profile.py RESULTS.h5|DIR OUT.png   (PYTHONPATH=python)
import sys

import matplotlib.pyplot as plt
import numpy as np

import hxdem

r = hxdem.load(sys.argv[1])
rt, x0 = np.asarray(r.residence.rt), np.asarray(r.residence.x0)
fig, ax = plt.subplots(figsize=(7, 3.5))
for x, rad in zip(r.geometry.tubes.x, r.geometry.tubes.radius):
    ax.axvspan(x - rad, x + rad, color="0.9")
ax.plot(x0, rt, "o", ms=3, alpha=0.6, label="tracer")
ax.hlines(r.rt_profile.mean, r.rt_profile.x0, r.rt_profile.x1, colors="C3", lw=2, label="bin mean")
ax.set_xlabel(f"initial x [{r.residence.x0.unit}]")
ax.set_ylabel("RT = t / t_mean [-]")
ax.set_title(f"{r.name}, K = {r.time_scale:g}: {np.isnan(rt).sum()} tracers did not leave")
ax.legend()
fig.savefig(sys.argv[2], bbox_inches="tight")
