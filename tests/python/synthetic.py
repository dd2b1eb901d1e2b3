"""A synthetic result file with a known answer, in the layout of
server/runner/results_h5.cc (format 2), written with h5py.

- RT: tracers evenly across the width, RT = 1 in every bin except bin
  SLOW_BIN, where RT = SLOW_RT; two tracers that did not leave (NaN).
- Fields: a uniform velocity (VX, VZ) and solid fraction PHI on every cell.
- One tube, regions BL / MFRL / FAR / MFRR, two voidage areas.
"""
import json

import h5py
import numpy as np

WIDTH, HEIGHT, DEPTH = 1.0, 0.8, 0.1
TUBE = (0.5, 0.4, 0.06)
EDGES = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
SLOW_BIN, SLOW_RT = 3, 1.5
PER_BIN = 6
VX, VZ, PHI = 1.0e-5, -6.0e-4, 0.6
NX, NZ, DX, DZ = 10, 8, 0.1, 0.1
K = 500.0


def _ds(f, path, data, unit):
    d = f.create_dataset(path, data=data)
    d.attrs["unit"] = unit
    return d


def _strings(f, path, items):
    d = f.create_dataset(path, data=np.array(items, dtype=object), dtype=h5py.string_dtype())
    d.attrs["unit"] = "n/a"


def expected_bin_means(slow_rt=SLOW_RT):
    return [slow_rt if b == SLOW_BIN else 1.0 for b in range(len(EDGES) - 1)]


# The stored 95 % bootstrap interval of each bin's mean: deliberately not what
# the tracers would give (they all share one RT per bin, a zero-width
# interval), so a report that re-estimated it would be caught.
def stored_ci(slow_rt=SLOW_RT):
    means = np.array(expected_bin_means(slow_rt))
    return means - 0.05 * (1 + np.arange(means.size)), means + 0.1 * (1 + np.arange(means.size))


# Tracers still inside at the stop per bin (the two censored ones start at
# x = 0.45 and 0.55, both in bin [0.4, 0.6)), and the bin means with them
# counted at the stop time.
CENSORED = [0, 0, 2, 0, 0]
MEAN_CENSORED_AT_STOP = [1.0, 1.0, 1.3, 1.5, 1.0]


# The regions' standard errors (results_h5.cc /regions/*_std_error): MFRR's
# v_z has none (NaN, too few batches).
REGION_VX_ERR = [0.5e-5, 1.0e-6, 0.0, 2.0e-6]
REGION_VZ_ERR = [1.0e-5, 2.1e-5, 1.5e-5, float("nan")]
REGION_PHI_ERR = [0.001, 0.004, 0.002, 0.003]


def write(path, name="synthetic", format_version=2, time_scale=K, slow_rt=SLOW_RT, stored_intervals=True,
          region_errors=True):
    """`time_scale` goes into the case (timeScale) and the attributes, `slow_rt` is the RT of bin SLOW_BIN;
    `stored_intervals` False writes a file as engines did before they stored CIs and censored counts,
    `region_errors` False one from before the regions' standard errors."""
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "hxdem-results"
        f.attrs["format_version"] = np.int64(format_version)
        f.attrs["engine_version"] = "hxdem-engine test"
        f.attrs["case_hash"] = "0123abcd"
        f.attrs["case_json"] = json.dumps({"name": name, "timeScale": time_scale,
                                           "tubes": [{"x": TUBE[0], "z": TUBE[1], "diameter": 2 * TUBE[2]}]})
        f.attrs["time_scale"] = time_scale

        # Tracers: PER_BIN per bin at evenly spaced x, plus two censored.
        x0, rt = [], []
        for b in range(len(EDGES) - 1):
            for k in range(PER_BIN):
                x0.append(EDGES[b] + (k + 0.5) * (EDGES[b + 1] - EDGES[b]) / PER_BIN)
                rt.append(slow_rt if b == SLOW_BIN else 1.0)
        x0 += [0.45, 0.55]
        rt += [np.nan, np.nan]
        n = len(x0)
        ids = np.arange(100, 100 + n)
        mean_t = 1000.0
        obs = f.create_group("observables")
        obs.attrs["mean_residence_time"] = mean_t
        obs.attrs["tracers_total"] = np.int64(n)
        obs.attrs["tracers_out"] = np.int64(n - 2)
        obs.attrs["time_scale"] = K
        _ds(f, "/observables/residence/id", ids, "1")
        _ds(f, "/observables/residence/x0", np.array(x0), "m")
        _ds(f, "/observables/residence/time", np.array(rt) * mean_t, "s")
        _ds(f, "/observables/residence/rt", np.array(rt), "1")
        nb = len(EDGES) - 1
        means = np.array(expected_bin_means(slow_rt))
        _strings(f, "/observables/rt_profile/label", [f"No. {b + 1}" for b in range(nb)])
        _ds(f, "/observables/rt_profile/x0", np.array(EDGES[:-1]), "m")
        _ds(f, "/observables/rt_profile/x1", np.array(EDGES[1:]), "m")
        _ds(f, "/observables/rt_profile/count", np.full(nb, PER_BIN, dtype=np.int64), "1")
        _ds(f, "/observables/rt_profile/mean", means, "1")
        _ds(f, "/observables/rt_profile/min", means, "1")
        _ds(f, "/observables/rt_profile/max", means, "1")
        if stored_intervals:
            lo, hi = stored_ci(slow_rt)
            _ds(f, "/observables/rt_profile/ci95_low", lo, "1")
            _ds(f, "/observables/rt_profile/ci95_high", hi, "1")
            _ds(f, "/observables/rt_profile/censored", np.array(CENSORED, dtype=np.int64), "1")
            _ds(f, "/observables/rt_profile/mean_censored_at_stop", np.array(MEAN_CENSORED_AT_STOP), "1")

        g = f.create_group("fields")
        for k, v in {"nx": NX, "nz": NZ}.items():
            g.attrs[k] = np.int64(v)
        for k, v in {"x0": 0.0, "z0": 0.0, "dx": DX, "dz": DZ, "time_scale": K}.items():
            g.attrs[k] = v
        g.attrs["samples"] = np.int64(40)
        _ds(f, "/fields/vx", np.full((NZ, NX), VX), "m/s")
        _ds(f, "/fields/vz", np.full((NZ, NX), VZ), "m/s")
        _ds(f, "/fields/solid_fraction", np.full((NZ, NX), PHI), "1")
        slow = np.zeros((NZ, NX), dtype=np.int32)
        slow[4, 5] = 1
        _ds(f, "/fields/slow_cell", slow, "1")
        _ds(f, "/fields/x", (np.arange(NX) + 0.5) * DX, "m")
        _ds(f, "/fields/z", (np.arange(NZ) + 0.5) * DZ, "m")

        # Snapshots: 3 frames, tracers descend; the bed is 20 particles.
        times = np.array([0.0, 400.0, 800.0])
        pos = np.zeros((3, n, 3))
        for fr in range(3):
            pos[fr, :, 0] = x0
            pos[fr, :, 2] = 0.78 - 0.3 * fr
        pos[2, :2, :] = np.nan  # two tracers had left by the last frame
        for grp, ids_, p in (("tracers", ids, pos),):
            _ds(f, f"/particles/{grp}/id", ids_, "1")
            _ds(f, f"/particles/{grp}/position/step", np.arange(3, dtype=np.int64), "1")
            _ds(f, f"/particles/{grp}/position/time", times, "s")
            _ds(f, f"/particles/{grp}/position/value", p, "m")
        nbed = n + 20
        bed = np.zeros((3, nbed, 3))
        bed[:, :n, :] = pos
        bed[:, n:, 0] = np.linspace(0.05, 0.95, 20)
        bed[:, n:, 2] = 0.3
        bed_ids = np.concatenate([ids, np.arange(200, 220)])
        _ds(f, "/particles/bed/id", bed_ids, "1")
        _ds(f, "/particles/bed/position/step", np.arange(3, dtype=np.int64), "1")
        _ds(f, "/particles/bed/position/time", times, "s")
        _ds(f, "/particles/bed/position/value", bed, "m")
        _ds(f, "/particles/final/id", bed_ids, "1")
        _ds(f, "/particles/final/position", bed[2], "m")
        _ds(f, "/particles/final/velocity", np.zeros((nbed, 3)), "m/s")
        _ds(f, "/particles/final/radius", np.full(nbed, 0.02), "m")
        _ds(f, "/particles/final/tags", np.zeros(nbed, dtype=np.uint32), "1")

        f.create_group("trajectories")
        _ds(f, "/trajectories/102/time", np.array([0.0, 10.0, 20.0]), "s")
        _ds(f, "/trajectories/102/position", np.array([[0.5, 0, 0.79], [0.5, 0, 0.7], [0.52, 0, 0.6]]), "m")

        _strings(f, "/regions/name", ["BL", "MFRL", "FAR", "MFRR"])
        _ds(f, "/regions/vx", np.array([0.0, 1e-5, 0.0, -1e-5]), "m/s")
        _ds(f, "/regions/vz", np.array([-5.0e-4, -6.5e-4, -5.5e-4, -6.5e-4]), "m/s")
        _ds(f, "/regions/area", np.array([0.128, 0.28, 0.16, 0.28]), "m^2")
        _ds(f, "/regions/solid_fraction", np.full(4, PHI), "1")
        if region_errors:
            _ds(f, "/regions/vx_std_error", np.array(REGION_VX_ERR), "m/s")
            _ds(f, "/regions/vz_std_error", np.array(REGION_VZ_ERR), "m/s")
            _ds(f, "/regions/solid_fraction_std_error", np.array(REGION_PHI_ERR), "1")
            _ds(f, "/regions/samples", np.full(4, 40, dtype=np.int64), "1")
        _strings(f, "/voidage/name", ["below lower tubes", "major flow regions"])
        _ds(f, "/voidage/voidage", np.array([0.7, 0.42]), "1")
        _ds(f, "/voidage/std_error", np.array([0.02, 0.005]), "1")
        _ds(f, "/voidage/samples", np.array([40, 40], dtype=np.int64), "1")
        _ds(f, "/mass_balance/z", np.array([0.0, 0.4]), "m")
        _ds(f, "/mass_balance/measured", np.array([3.1e-5, 3.0e-5]), "m^3/s")
        _ds(f, "/mass_balance/expected", np.array([3.0e-5, 3.0e-5]), "m^3/s")
        _ds(f, "/mass_balance/relative_error", np.array([0.0333, 0.0]), "1")
        if format_version >= 2:
            _ds(f, "/mass_balance/series/time", np.array([10.0, 20.0, 30.0]), "s")
            _ds(f, "/mass_balance/series/measured", np.array([[3.0e-5, 2.9e-5], [3.1e-5, 3.0e-5],
                                                              [3.2e-5, 3.1e-5]]), "m^3/s")
            _ds(f, "/mass_balance/series/expected", np.array([3.0e-5, 3.0e-5, 3.0e-5]), "m^3/s")
            geo = f.create_group("geometry")
            for k, v in {"width": WIDTH, "height": HEIGHT, "depth": DEPTH, "baffle_z0": 0.0,
                         "slow_cell_threshold": 0.1}.items():
                geo.attrs[k] = v
            _ds(f, "/geometry/tubes/x", np.array([TUBE[0]]), "m")
            _ds(f, "/geometry/tubes/z", np.array([TUBE[1]]), "m")
            _ds(f, "/geometry/tubes/radius", np.array([TUBE[2]]), "m")
            _strings(f, "/geometry/regions/name", ["BL", "MFRL", "FAR", "MFRR"])
            _ds(f, "/geometry/regions/owner", np.array([0, 0, 1, 2, 3], dtype=np.int64), "1")
            _ds(f, "/geometry/regions/rects", np.array([[0, 0.08, 0, HEIGHT], [0.92, 1, 0, HEIGHT],
                                                        [0.08, 0.4, 0, HEIGHT], [0.4, 0.6, 0, HEIGHT],
                                                        [0.6, 0.92, 0, HEIGHT]]), "m")
            _strings(f, "/geometry/voidage_areas/name", ["below lower tubes", "major flow regions"])
            _ds(f, "/geometry/voidage_areas/owner", np.array([0, 1], dtype=np.int64), "1")
            _ds(f, "/geometry/voidage_areas/rects", np.array([[0.44, 0.56, 0.28, 0.34], [0.1, 0.3, 0.2, 0.6]]),
                "m")

        run = f.create_group("run")
        for k, v in {"particles": nbed, "steps": 12345, "settle_steps": 2345, "discharge_steps": 10000,
                     "threads": 1, "tubes": 1, "seed": 1}.items():
            run.attrs[k] = np.int64(v)
        for k, v in {"dt": 2.5e-5, "rayleigh_time": 1.25e-4, "time_scale": time_scale, "settle_time": 0.8,
                     "discharge_physical_time": 1500.0, "wall_seconds": 12.5, "particle_steps_per_second": 1e6,
                     "baffle_speed": 6e-4, "width": WIDTH, "height": HEIGHT, "depth": DEPTH}.items():
            run.attrs[k] = v
        run.attrs["engine_version"] = "hxdem-engine test"
    return path
