#!/usr/bin/env python3
"""Turns an hxdem case into a LIGGGHTS 3.8.0 run of the same study.

    make_deck.py CASE.json OUT_DIR [--hxdem-run PATH] [--seed N]

Reads the configuration the case resolves to from `hxdem-run CASE.json
--resolved-config` (defaults applied, tubes placed, regions and voidage areas
derived, the engine's time step), so nothing here re-derives hxdem's rules.
Writes to OUT_DIR:
  in.study      the LIGGGHTS input deck
  particles.data  the initial jittered lattice (read_data)
  baffle.stl    the baffle, a mesh plane moved by fix move/mesh
  study.json    the resolved configuration plus what the analysis needs
Run it with `cd OUT_DIR && liggghts -in in.study`; analyse.py reads the dumps.

The same physics as hxdem (engine/src/contact_hertz_mindlin.h,
rolling_friction.h):
  - Hertz with tangential history ("model hertz tangential history"): the
    same S_n, S_t, damping 2 sqrt(5/6) beta sqrt(S m*) and Coulomb cap; the
    attractive tail kept (LIGGGHTS's default, limitForce off), as hxdem's
    default restitution mode. A case with clipped restitution gets
    "limitForce on".
  - rolling friction cdt (hxdem's ROLLING_MODEL_CDT is the same law); a case
    with another rolling model still gets cdt, and study.json says so.
  - E = 2 G (1 + nu) from the case's shear moduli; E* and G* follow the same
    forms in both codes.
  - planes x = 0 and x = width, a lid, y-axis tubes as primitive cylinders,
    periodic depth (or y walls), the baffle moving down at K x its speed.
  - the same dt (from hxdem), the same fill rule (a jittered lattice at 1.05
    d pitch holding 0.6 x the bed volume, jitter 0.02 d, clear of the tubes:
    the same algorithm, other random numbers), and the same settle test
    (kinetic energy per particle and largest speed, every check interval).
Outputs: tracers.dump (tracer positions every few steps, for exit times) and
all.dump (every particle's x, z, v every sample interval, for the region,
voidage and flux averages). Time 0 of both is the start of the discharge.
"""
import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
TRACER_EVERY = 50  # steps between tracer dumps (0.2 s physical at K = 100, dt 4.3e-5 s)


def resolved_config(case_path, hxdem_run):
    out = subprocess.run([hxdem_run, case_path, "--resolved-config"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"make_deck: {hxdem_run} --resolved-config failed:\n{out.stderr}")
    return json.loads(out.stdout)


def fill(cfg, seed):
    """hxdem's Fill (engine/src/study.cc) with numpy's random numbers."""
    g = cfg["geometry"]
    sizes = cfg["sizes"]
    dmax = max(s["diameter"] for s in sizes)
    s = 1.05 * dmax
    nx, ny = int(math.floor(g["width"] / s)), int(math.floor(g["depth"] / s))
    if nx < 1 or ny < 1:
        sys.exit("make_deck: the bed is too small for one particle")
    sx, sy = g["width"] / nx, g["depth"] / ny
    tube_area = sum(math.pi * t["radius"] ** 2 for t in g["tubes"] if t["z"] < g["fill_height"])
    volume = (g["width"] * (g["fill_height"] - g["baffle_z0"]) - tube_area) * g["depth"]
    wsum = sum(c["number_fraction"] for c in sizes)
    mean_v = sum(c["number_fraction"] * math.pi / 6 * c["diameter"] ** 3 for c in sizes) / wsum
    target = int(0.6 * volume / mean_v)
    cdf = np.cumsum([c["number_fraction"] for c in sizes])
    rng = np.random.default_rng(seed)
    jitter = 0.02 * dmax
    out = []
    z = g["baffle_z0"] + 0.5 * s
    while len(out) < target:
        for j in range(ny):
            for i in range(nx):
                if len(out) >= target:
                    break
                k = min(int(np.searchsorted(cdf, rng.uniform() * cdf[-1], side="right")), len(sizes) - 1)
                r = 0.5 * sizes[k]["diameter"]
                x = (i + 0.5) * sx + jitter * (2 * rng.uniform() - 1)
                y = (j + 0.5) * sy + jitter * (2 * rng.uniform() - 1)
                if all(math.hypot(x - t["x"], z - t["z"]) > t["radius"] + r + jitter for t in g["tubes"]):
                    out.append((x, y, z, r))
        z += s
    return out, z + s


def write_data(path, particles, box, density):
    with open(path, "w") as f:
        f.write("hxdem fill for LIGGGHTS (validation/liggghts/make_deck.py)\n\n")
        f.write(f"{len(particles)} atoms\n2 atom types\n\n")
        f.write(f"{box[0][0]!r} {box[0][1]!r} xlo xhi\n{box[1][0]!r} {box[1][1]!r} ylo yhi\n")
        f.write(f"{box[2][0]!r} {box[2][1]!r} zlo zhi\n\nAtoms\n\n")
        for n, (x, y, z, r) in enumerate(particles, start=1):
            # atom_style granular: id type diameter density x y z
            f.write(f"{n} 1 {2 * r!r} {density!r} {x!r} {y!r} {z!r}\n")


def write_baffle_stl(path, width, depth, z, dmax):
    """The baffle [0, width] x [0, depth] at height z, normal +z, as strips along x
    no wider than min(0.2 m, 5 dmax), two triangles each. One pair of triangles
    across a wide bed (3 m x 0.2 m on the paper case) makes LIGGGHTS 3.8.0 abort
    at the first run with "assertion failed (./src/region_neighbor_list_I.h:165)"
    (printed only with a tty); 15 strips of 0.2 m run. A facet much larger than the
    particles spans more neighbour-list bins than that code expects."""
    strip = min(0.2, 5.0 * dmax)
    n = max(1, math.ceil(width / strip - 1e-9))
    xs = [width * k / n for k in range(n + 1)]
    tris = []
    for x0, x1 in zip(xs[:-1], xs[1:]):
        tris.append(((x0, 0, z), (x1, 0, z), (x1, depth, z)))
        tris.append(((x0, 0, z), (x1, depth, z), (x0, depth, z)))
    with open(path, "w") as f:
        f.write("solid baffle\n")
        for t in tris:
            f.write("  facet normal 0 0 1\n    outer loop\n")
            for v in t:
                f.write(f"      vertex {v[0]!r} {v[1]!r} {v[2]!r}\n")
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid baffle\n")


def tube_fix(name, wall, t):
    """A y-axis tube as a LIGGGHTS primitive. ycylinder takes the axis position in
    the cyclic order after y, i.e. (z, x), not (x, z): primitive_wall_definitions.h,
    Cylinder<1> measures pos[2] - param[1] and pos[0] - param[2].
    check_tube.py verifies it by dropping a sphere on a tube."""
    return f"fix {name} all {wall} ycylinder {t['radius']!r} {t['z']!r} {t['x']!r}"


def deck(cfg, n_particles, wall_top, z_lo):
    m = cfg["materials"]
    g = cfg["geometry"]
    num = cfg["numerics"]
    an = cfg["analysis"]
    pp, pw = m["particle_particle"], m["particle_wall"]
    dt = num["dt"]
    K = g["time_scale"]
    rmin = 0.5 * min(s["diameter"] for s in cfg["sizes"])
    check_steps = max(1, round(num["settle_check_interval"] / dt))
    settle_checks = int(math.ceil(num["settle_max_time"] / (check_steps * dt)))
    sample_steps = max(1, round(an["sample_interval"] / K / dt))
    max_steps = int(math.ceil(num["max_physical_time"] / K / dt))
    chunk = sample_steps * max(1, round(1.0 * K / 100))  # ~2 s physical at K = 100 between exit checks
    chunks = int(math.ceil(max_steps / chunk))
    limit = " limitForce on" if num["restitution_mode"] == "clipped" else ""
    model = f"model hertz tangential history rolling_friction cdt{limit}"
    periodic = g["periodic_depth"]
    L = []
    a = L.append
    a("# LIGGGHTS 3.8.0 deck generated by hxdem validation/liggghts/make_deck.py; do not edit.")
    a(f"# case: {cfg.get('case_path', '')}")
    a("atom_style granular\natom_modify map array")
    a(f"boundary f {'p' if periodic else 'f'} f")
    a("newton off\ncommunicate single vel yes\nunits si")
    a("hard_particles yes  # the steel walls: E = 1.8e11 Pa is above LIGGGHTS's default check")
    a("read_data particles.data")
    a(f"neighbor {0.2 * rmin!r} bin\nneigh_modify delay 0")
    # Material 1: particles, 2: walls.
    a(f"fix m1 all property/global youngsModulus peratomtype {m['particle']['youngs_modulus']!r} "
      f"{m['wall']['youngs_modulus']!r}")
    a(f"fix m2 all property/global poissonsRatio peratomtype {m['particle']['poisson']!r} {m['wall']['poisson']!r}")
    for name, key in (("coefficientRestitution", "restitution"), ("coefficientFriction", "friction"),
                      ("coefficientRollingFriction", "rolling_friction")):
        a(f"fix m_{key} all property/global {name} peratomtypepair 2 {pp[key]!r} {pw[key]!r} {pw[key]!r} {pw[key]!r}")
    a(f"pair_style gran {model}\npair_coeff * *")
    a(f"timestep {dt!r}")
    a("fix integr all nve/sphere")
    a("fix gravi all gravity 9.81 vector 0.0 0.0 -1.0")
    wall = f"wall/gran {model} primitive type 2"
    a(f"fix w_left all {wall} xplane 0.0")
    a(f"fix w_right all {wall} xplane {g['width']!r}")
    a(f"fix w_lid all {wall} zplane {wall_top!r}")
    if not periodic:
        a(f"fix w_front all {wall} yplane 0.0")
        a(f"fix w_back all {wall} yplane {g['depth']!r}")
    for k, t in enumerate(g["tubes"]):
        a(tube_fix(f"w_tube{k}", wall, t))
    a("fix baffle_mesh all mesh/surface file baffle.stl type 2")
    a(f"fix w_baffle all wall/gran {model} mesh n_meshes 1 meshes baffle_mesh")
    # Settling: hxdem's test every check interval.
    a("compute c_rot all erotate/sphere\ncompute c_ke all ke")
    a("variable ke_pp equal (c_c_ke+c_c_rot)/atoms")
    a("variable v_mag atom sqrt(vx*vx+vy*vy+vz*vz)\ncompute c_vmax all reduce max v_v_mag")
    a("variable vmax equal c_c_vmax")
    a(f"thermo_style custom step atoms v_ke_pp v_vmax\nthermo {check_steps}\nthermo_modify lost error")
    a(f"variable settle loop {settle_checks}")
    a("label settle_loop")
    a(f"run {check_steps} post no")
    a(f'if "${{ke_pp}} < {num["settle_ke_per_particle"]!r} && ${{vmax}} < {num["settle_speed_limit"]!r}" '
      'then "jump SELF settled"')
    a("next settle\njump SELF settle_loop")
    a('print "HXDEM_SETTLE_FAILED: the bed did not come to rest within settle_max_time"')
    a("quit")
    a("label settled")
    a("variable settle_step equal step")
    a('print "HXDEM_SETTLED step ${settle_step}"')
    # Tracers and discharge; time 0 = start of the discharge.
    a(f"region band block INF INF INF INF {g['tracer_z0']!r} {g['tracer_z1']!r} units box")
    a("group tracers region band")
    a("region above block INF INF INF INF 0.0 INF units box")
    a("variable n_in equal count(tracers,above)")
    a("reset_timestep 0")
    a(f"fix baffle_move all move/mesh mesh baffle_mesh linear 0.0 0.0 {-g['baffle_speed'] * K!r}")
    a(f"dump d_tr tracers custom {TRACER_EVERY} tracers.dump id x y z")
    a("dump_modify d_tr sort id")
    a(f"dump d_all all custom {sample_steps} all.dump id x z vx vz radius")
    a("dump_modify d_all sort id")
    a(f"thermo_style custom step atoms v_n_in v_vmax\nthermo {chunk}\nthermo_modify lost error")
    a(f"variable dis loop {chunks}")
    a("label dis_loop")
    a(f"run {chunk} post no")
    a('if "${n_in} == 0" then "jump SELF discharged"')
    a("next dis\njump SELF dis_loop")
    a("label discharged")
    a("variable end_step equal step")
    a('print "HXDEM_DISCHARGE_END step ${end_step} tracers_in ${n_in}"')
    return "\n".join(L) + "\n", dict(check_steps=check_steps, sample_steps=sample_steps,
                                     tracer_every=TRACER_EVERY, chunk_steps=chunk, max_steps=max_steps)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("out_dir")
    ap.add_argument("--hxdem-run", default=os.path.join(REPO, "build/server/runner/hxdem-run"))
    ap.add_argument("--seed", type=int, default=None, help="fill seed (default: the case's)")
    args = ap.parse_args()
    cfg = resolved_config(args.case, args.hxdem_run)
    cfg["case_path"] = os.path.abspath(args.case)
    g = cfg["geometry"]
    seed = args.seed if args.seed is not None else cfg["numerics"]["seed"]
    particles, top = fill(cfg, seed)
    dmax = max(s["diameter"] for s in cfg["sizes"])
    wall_top = max(g["wall_top"], top + 2 * dmax)  # as RunStudy
    # The baffle travels K v_b t_max (simulated) down; the box must hold it.
    travel = g["baffle_speed"] * cfg["numerics"]["max_physical_time"]
    z_lo = g["baffle_z0"] - travel - 4 * dmax
    box = ((0.0, g["width"]), (0.0, g["depth"]), (z_lo, wall_top + 2 * dmax))
    os.makedirs(args.out_dir, exist_ok=True)
    write_data(os.path.join(args.out_dir, "particles.data"), particles, box, cfg["materials"]["particle"]["density"])
    write_baffle_stl(os.path.join(args.out_dir, "baffle.stl"), g["width"], g["depth"], g["baffle_z0"], dmax)
    text, steps = deck(cfg, len(particles), wall_top, z_lo)
    with open(os.path.join(args.out_dir, "in.study"), "w") as f:
        f.write(text)
    cfg["liggghts"] = dict(steps, particles=len(particles), wall_top=wall_top, fill_seed=seed,
                           rolling_model="cdt", hxdem_rolling_model=cfg["numerics"]["rolling_model"])
    with open(os.path.join(args.out_dir, "study.json"), "w") as f:
        json.dump(cfg, f, indent=2)
    print(f"make_deck: {len(particles)} particles, dt {cfg['numerics']['dt']:.4g} s -> {args.out_dir}/in.study")
    if cfg["numerics"]["rolling_model"] != "cdt":
        print(f"make_deck: note: the case's rolling model is {cfg['numerics']['rolling_model']}; LIGGGHTS runs cdt "
              "(set numerics.rollingModel to ROLLING_MODEL_CDT for a like-for-like comparison)")


if __name__ == "__main__":
    main()
