#!/usr/bin/env python3
"""Replays a finished run's tracer exits through the discharge-end estimates.

    validation/progress_replay.py OUT/summary.json [--every 12] [--rows 20]

A run's progress bar predicts when its discharge will end: when the last tracer
leaves, or at stop.maxPhysicalTime (engine/include/hxdem/progress_estimate.h).
This script takes the exit times of a finished run (summary.json, the
JobResults JSON of `hxdem-run` or `hxdem results --format json`), feeds the
tracer counts to two estimates every --every seconds of physical time, with the
same sliding window as the engine (the last quarter of the discharge so far),
and prints, beside the run's real end:
  - linear: the window's exit rate extrapolated to the last tracer (the engine's
    rule before 15 Dec 2026);
  - exponential: the tracers inside emptying exponentially, the last of n
    leaving tau * H(n) after now (the engine's rule since).
It is the evidence for that choice, and a way to check it on any new case.
The time limit is not in summary.json; give it with --max-time (default: the
run's discharge time, which is the limit when tracers were left at the stop).
"""
import argparse
import json
import math
import sys


def exit_times(summary):
    times = []
    for t in summary.get("tracers", []):
        v = t.get("time")
        if isinstance(v, (int, float)) and math.isfinite(v) and v > 0:
            times.append(float(v))
    return sorted(times)


def harmonic(n):
    return sum(1.0 / k for k in range(1, n + 1))


def estimate(kind, window, total, max_t):
    t, out = window[-1]
    if out >= total:
        return min(t, max_t)
    t0, out0 = window[0]
    if out <= out0 or t <= t0:
        return max_t
    if kind == "linear":
        end = t + (total - out) / ((out - out0) / (t - t0))
    else:
        tau = (t - t0) / math.log((total - out0) / (total - out))
        end = t + tau * harmonic(total - out)
    return min(max(end, t), max_t)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summary")
    ap.add_argument("--every", type=float, default=12.0, help="physical seconds between observations")
    ap.add_argument("--rows", type=int, default=20, help="rows printed once tracers leave")
    ap.add_argument("--max-time", type=float, default=None, help="stop.maxPhysicalTime [s]")
    a = ap.parse_args(argv)
    with open(a.summary) as f:
        s = json.load(f)
    total = int(s["tracersTotal"])
    times = exit_times(s)
    end = float(s["stats"]["dischargePhysicalTime"])
    max_t = a.max_time if a.max_time is not None else end
    print(f"{len(times)} of {total} tracers out; the discharge ended at {end:.0f} s physical "
          f"(limit {max_t:.0f} s); predicted end [s]:")
    print(f"{'t [s]':>7} {'inside':>6} {'linear':>7} {'exponential':>11}")
    window, rows, t, first = [], [], a.every, None
    while t < end:
        out = sum(1 for x in times if x <= t)
        window.append((t, out))
        while len(window) > 2 and window[1][0] <= 0.75 * t:
            window.pop(0)
        if out > 0 and first is None:
            first = t
        rows.append((t, total - out, estimate("linear", window, total, max_t),
                     estimate("exponential", window, total, max_t)))
        t += a.every
    shown = [r for r in rows if first is not None and r[0] >= first]
    step = max(1, len(shown) // max(1, a.rows))
    for r in shown[::step]:
        print(f"{r[0]:7.0f} {r[1]:6d} {r[2]:7.0f} {r[3]:11.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
