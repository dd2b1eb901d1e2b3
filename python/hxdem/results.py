"""Reading an hxdem result file (results.h5) into numpy arrays with units.

The layout is the one written by server/runner/results_h5.cc (documented in
results_h5.h). Every dataset there carries a "unit" attribute; load() keeps it
on the array (Array.unit). Times are physical (simulated x K) and velocities
physical (simulated / K); Results.time_scale is K.

Format version 1 files (before /geometry, /particles/bed and
/mass_balance/series existed) load too: those parts are then None, and the
tubes come from the case stored in the file.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

SUPPORTED_FORMAT_VERSIONS = (1, 2)


class Array(np.ndarray):
    """A numpy array that knows its unit ("m", "m/s", "1" for dimensionless, "n/a" for text)."""

    def __new__(cls, data, unit: str = "1"):
        obj = np.asarray(data).view(cls)
        obj.unit = unit
        return obj

    def __array_finalize__(self, obj):
        self.unit = getattr(obj, "unit", "1")

    def __reduce__(self):  # keep the unit through pickling
        state = super().__reduce__()
        return state[0], state[1], state[2] + (self.unit,)

    def __setstate__(self, state):
        self.unit = state[-1]
        super().__setstate__(state[:-1])


class Table:
    """Parallel columns of one group (e.g. /regions: name, vx, vz, ...).

    Columns are attributes (table.vz) or items (table["vz"]); len() is the row count.
    """

    def __init__(self, columns: Dict[str, Array]):
        self._columns = dict(columns)

    def __getattr__(self, name):
        try:
            return self.__dict__["_columns"][name]
        except KeyError:
            raise AttributeError(f"no column '{name}' (columns: {', '.join(self._columns)})") from None

    def __getitem__(self, name):
        return self._columns[name]

    def __contains__(self, name):
        return name in self._columns

    def __len__(self):
        return len(next(iter(self._columns.values()))) if self._columns else 0

    @property
    def columns(self) -> List[str]:
        return list(self._columns)

    @property
    def units(self) -> Dict[str, str]:
        return {k: v.unit for k, v in self._columns.items()}

    def __repr__(self):
        return f"Table({len(self)} rows: " + ", ".join(f"{k} [{v.unit}]" for k, v in self._columns.items()) + ")"


@dataclass
class Fields:
    """Coarse-grained fields on the x-z grid, [nz][nx] (row k is z[k], column i is x[i])."""
    x: Array            # cell centres [m]
    z: Array            # cell centres [m]
    dx: float
    dz: float
    x0: float
    z0: float
    samples: int
    vx: Array           # mass-weighted mean, physical [m/s]
    vz: Array           # physical [m/s], negative downward
    solid_fraction: Array
    slow_cell: Array    # 1 where |vz| < (1 - threshold) x bulk


@dataclass
class Snapshots:
    """Particle positions at the pattern times: position[frame][particle][xyz], NaN once a particle left."""
    time: Array         # physical [s]
    id: Array
    position: Array     # [m]
    velocity: Optional[Array] = None  # [frame][particle][xyz], physical [m/s] (the bed, format 2)


@dataclass
class Trajectory:
    id: int
    time: Array         # physical [s]
    position: Array     # [sample][xyz] [m]


@dataclass
class Geometry:
    """The exchanger to scale: walls at x = 0 and x = width, outlet z = 0, inlet z = height."""
    width: float
    height: float
    depth: float
    tubes: Table                    # x, z, radius [m]
    regions: Optional[Dict[str, List[tuple]]] = None        # name -> [(x0, x1, z0, z1)] [m]
    voidage_areas: Optional[Dict[str, List[tuple]]] = None  # name -> [(x0, x1, z0, z1)] [m]
    slow_cell_threshold: Optional[float] = None
    baffle_z0: float = 0.0
    area_notes: tuple = ()  # default areas left out or cut at a wall, and why (one sentence each)


@dataclass
class Results:
    path: str
    format_version: int
    engine_version: str
    case_hash: str
    case: dict                      # the case of record (protobuf JSON, camelCase keys)
    time_scale: float               # K
    run: Dict[str, object]          # run statistics (/run attributes): particles, steps, wall_seconds, ...
    mean_residence_time: float      # physical [s]
    tracers_total: int
    tracers_out: int
    residence: Table                # id, x0 [m], time [s], rt [1] per tracer
    # label, x0, x1 [m], count, mean, min, max; and, in files from engines that
    # store them, ci95_low / ci95_high (the engine's 95 % bootstrap interval of
    # the mean), censored (tracers of the bin still inside at the stop, not in
    # count or mean) and mean_censored_at_stop (a lower bound of the true mean).
    rt_profile: Table
    fields: Fields
    # name, vx, vz [m/s], area [m^2] (inside the walls, less the tubes'
    # cross-sections), solid_fraction (over that area); and, where stored,
    # vx_std_error, vz_std_error [m/s], solid_fraction_std_error, samples.
    regions: Table
    voidage: Table                  # name, voidage, std_error, samples
    mass_balance: Table             # z [m], measured, expected [m^3/s], relative_error
    mass_balance_series: Optional[Table]  # time [s], measured [window][plane], expected [m^3/s]
    tracers: Snapshots
    bed: Optional[Snapshots]        # every particle at the pattern times (format 2)
    final: Table                    # id, position, velocity, radius, tags at the end
    trajectories: List[Trajectory]
    geometry: Geometry
    units: Dict[str, str] = field(default_factory=dict)  # HDF5 path -> unit of every dataset read
    # numerics.replicas: > 1 when the tables above pool several runs (seeds seed, seed + 1, ...;
    # each run's own under /replicas/<i>) and the particle data are replica 0's.
    replicas: int = 1

    @property
    def name(self) -> str:
        return str(self.case.get("name", ""))

    @property
    def is_paper_case(self) -> bool:
        """The reference case of REPRODUCTION.md (cases/paper.json names itself "paper")."""
        return self.name == "paper"


class ResultsError(Exception):
    """The file is not an hxdem result file or lacks a part that must be there."""


def _text(values) -> List[str]:
    return [v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in values]


def _attr(obj, name, default=None):
    if name not in obj.attrs:
        return default
    v = obj.attrs[name]
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.generic):
        return v.item()
    return v


def load(path: str) -> Results:
    """Reads results.h5 (or the results.h5 inside an hxdem-run output directory)."""
    import h5py  # imported here so `import hxdem` works where only the client is wanted

    if os.path.isdir(path):
        path = os.path.join(path, "results.h5")
    if not os.path.exists(path):
        raise ResultsError(f"{path}: no such file (give results.h5 or the directory hxdem-run wrote)")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise ResultsError(f"{path}: not an HDF5 file ({e})") from None
    with f:
        if _attr(f, "format") != "hxdem-results":
            raise ResultsError(f"{path}: not an hxdem result file (root attribute format is "
                               f"{_attr(f, 'format')!r}, expected 'hxdem-results')")
        version = int(_attr(f, "format_version", 0))
        if version not in SUPPORTED_FORMAT_VERSIONS:
            raise ResultsError(f"{path}: result format version {version} is not one this hxdem reads "
                               f"({', '.join(map(str, SUPPORTED_FORMAT_VERSIONS))}); update hxdem")
        return _Reader(f, path, version).results()


# RT-bin columns a file may lack (written by engines before they were stored).
RT_BIN_STORED = ("ci95_low", "ci95_high", "censored", "mean_censored_at_stop")
# The regions' batch-means (or, pooled, between-replica) standard errors and
# sample counts, in files from engines that store them (NaN: too few batches).
REGION_STORED = ("vx_std_error", "vz_std_error", "solid_fraction_std_error", "samples")


class _Reader:
    def __init__(self, f, path, version):
        self.f, self.path, self.version = f, path, version
        self.units: Dict[str, str] = {}

    def has(self, p) -> bool:
        return p in self.f

    def array(self, p) -> Array:
        if p not in self.f:
            raise ResultsError(f"{self.path}: dataset {p} is missing (file written by another tool?)")
        ds = self.f[p]
        unit = _attr(ds, "unit", "1")
        self.units[p] = unit
        if ds.dtype.kind in ("O", "S", "U"):
            return Array(np.array(_text(ds[()]), dtype=object), unit)
        return Array(ds[()], unit)

    def table(self, group, names) -> Table:
        return Table({n: self.array(f"{group}/{n}") for n in names})

    def snapshots(self, group) -> Snapshots:
        v = f"{group}/velocity/value"
        return Snapshots(time=self.array(f"{group}/position/time"), id=self.array(f"{group}/id"),
                         position=self.array(f"{group}/position/value"),
                         velocity=self.array(v) if self.has(v) else None)

    def results(self) -> Results:
        f = self.f
        case = {}
        case_json = _attr(f, "case_json", "")
        if case_json:
            try:
                case = json.loads(case_json)
            except ValueError:
                case = {}
        run = {k: _attr(f["/run"], k) for k in f["/run"].attrs}
        g = f["/fields"]
        fields = Fields(x=self.array("/fields/x"), z=self.array("/fields/z"), dx=_attr(g, "dx"), dz=_attr(g, "dz"),
                        x0=_attr(g, "x0"), z0=_attr(g, "z0"), samples=int(_attr(g, "samples", 0)),
                        vx=self.array("/fields/vx"), vz=self.array("/fields/vz"),
                        solid_fraction=self.array("/fields/solid_fraction"),
                        slow_cell=self.array("/fields/slow_cell"))
        trajectories = []
        for key in sorted(f["/trajectories"].keys(), key=lambda k: int(k)):
            p = f"/trajectories/{key}"
            trajectories.append(Trajectory(int(key), self.array(p + "/time"), self.array(p + "/position")))
        series = None
        if self.has("/mass_balance/series/time"):
            series = self.table("/mass_balance/series", ["time", "measured", "expected"])
        obs = f["/observables"]
        return Results(
            path=self.path, format_version=self.version,
            engine_version=str(_attr(f, "engine_version", "")), case_hash=str(_attr(f, "case_hash", "")),
            case=case, time_scale=float(_attr(f, "time_scale", 1.0)), run=run,
            mean_residence_time=float(_attr(obs, "mean_residence_time", math.nan)),
            tracers_total=int(_attr(obs, "tracers_total", 0)), tracers_out=int(_attr(obs, "tracers_out", 0)),
            residence=self.table("/observables/residence", ["id", "x0", "time", "rt"]),
            rt_profile=self.table("/observables/rt_profile", ["label", "x0", "x1", "count", "mean", "min", "max"]
                                  + [c for c in RT_BIN_STORED if self.has(f"/observables/rt_profile/{c}")]),
            fields=fields,
            regions=self.table("/regions", ["name", "vx", "vz", "area", "solid_fraction"]
                               + [c for c in REGION_STORED if self.has(f"/regions/{c}")]),
            voidage=self.table("/voidage", ["name", "voidage", "std_error", "samples"]),
            mass_balance=self.table("/mass_balance", ["z", "measured", "expected", "relative_error"]),
            mass_balance_series=series,
            tracers=self.snapshots("/particles/tracers"),
            bed=self.snapshots("/particles/bed") if self.has("/particles/bed/position/value") else None,
            final=self.table("/particles/final", ["id", "position", "velocity", "radius", "tags"]),
            trajectories=trajectories, geometry=self.geometry(run, case), units=self.units,
            replicas=int(_attr(f, "replicas", 1)))

    def areas(self, group) -> Dict[str, List[tuple]]:
        names = list(self.array(f"{group}/name"))
        owner = self.array(f"{group}/owner")
        rects = self.array(f"{group}/rects").reshape(-1, 4)
        out = {n: [] for n in names}
        for o, r in zip(owner, rects):
            out[names[int(o)]].append(tuple(float(v) for v in r))
        return out

    def geometry(self, run, case) -> Geometry:
        if self.has("/geometry"):
            g = self.f["/geometry"]
            return Geometry(width=_attr(g, "width"), height=_attr(g, "height"), depth=_attr(g, "depth"),
                            tubes=self.table("/geometry/tubes", ["x", "z", "radius"]),
                            regions=self.areas("/geometry/regions"),
                            voidage_areas=self.areas("/geometry/voidage_areas"),
                            slow_cell_threshold=_attr(g, "slow_cell_threshold"),
                            baffle_z0=_attr(g, "baffle_z0", 0.0),
                            area_notes=tuple(str(n) for n in self.array("/geometry/area_notes"))
                            if self.has("/geometry/area_notes") else ())
        # Format 1: the tubes as the case gives them (explicit list or grid).
        xs, zs, rs = [], [], []
        for t in case.get("tubes", []):
            xs.append(t.get("x", 0.0)), zs.append(t.get("z", 0.0)), rs.append(t.get("diameter", 0.0) / 2)
        grid = case.get("tubeGrid")
        if grid:
            cols = grid.get("columnX", [])
            shift = grid.get("staggerOffset", (cols[1] - cols[0]) / 2 if len(cols) > 1 else 0.0)
            for row, z in enumerate(grid.get("rowZ", [])):
                for x in cols:
                    x += shift if grid.get("staggered") and row % 2 == 1 else 0.0
                    xs.append(x), zs.append(z), rs.append(grid.get("diameter", 0.0) / 2)
        tubes = Table({"x": Array(xs, "m"), "z": Array(zs, "m"), "radius": Array(rs, "m")})
        return Geometry(width=run.get("width"), height=run.get("height"), depth=run.get("depth"), tubes=tubes)
