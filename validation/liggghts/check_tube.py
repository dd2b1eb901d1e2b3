#!/usr/bin/python3
"""Checks make_deck.py's tube line in LIGGGHTS: a sphere dropped above a tube's
axis must come to rest on its top, at z = z_tube + R + r.

    check_tube.py      (needs liggghts on PATH; a few seconds)

LIGGGHTS's `ycylinder` takes the axis position as (z, x); a deck written as
(x, z) puts the tube elsewhere and the sphere falls past it. Exit 0 when the
sphere rests where it should, 1 otherwise.
"""
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_deck  # noqa: E402

TUBE = dict(x=0.15, z=0.1, radius=0.03)
R = 0.02  # sphere radius [m]


def main():
    model = "model hertz tangential history rolling_friction cdt"
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "particles.data"), "w") as f:
            f.write("one sphere\n\n1 atoms\n2 atom types\n\n0.0 0.3 xlo xhi\n0.0 0.1 ylo yhi\n-0.1 0.4 zlo zhi\n\n"
                    f"Atoms\n\n1 1 {2 * R} 1000 {TUBE['x']} 0.05 0.3\n")
        deck = [
            "atom_style granular", "atom_modify map array", "boundary f p f", "newton off",
            "communicate single vel yes", "units si", "hard_particles yes", "read_data particles.data",
            "neighbor 0.004 bin",
            "fix m1 all property/global youngsModulus peratomtype 2.6e8 1.82e11",
            "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3",
            "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5",
            "fix m4 all property/global coefficientFriction peratomtypepair 2 0.6 0.4 0.4 0.4",
            "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.05 0.05 0.05 0.05",
            f"pair_style gran {model}", "pair_coeff * *", "timestep 4.29e-5", "fix integr all nve/sphere",
            "fix gravi all gravity 9.81 vector 0.0 0.0 -1.0",
            make_deck.tube_fix("tube", f"wall/gran {model} primitive type 2", TUBE),
            "run 30000", "variable px equal x[1]", "variable pz equal z[1]", 'print "FINAL ${px} ${pz}"',
        ]
        with open(os.path.join(d, "in.check"), "w") as f:
            f.write("\n".join(deck) + "\n")
        out = subprocess.run(["liggghts", "-in", "in.check"], cwd=d, capture_output=True, text=True)
    m = re.search(r"^FINAL (\S+) (\S+)", out.stdout, re.M)
    if not m:
        print("check_tube: LIGGGHTS did not finish:\n" + out.stdout[-2000:] + out.stderr[-2000:])
        return 1
    x, z = float(m.group(1)), float(m.group(2))
    want = TUBE["z"] + TUBE["radius"] + R
    ok = abs(x - TUBE["x"]) < 1e-4 and abs(z - want) < 1e-4
    print(f"check_tube: sphere at x = {x:.6f}, z = {z:.6f} m; on top of the tube: x = {TUBE['x']}, "
          f"z = {want:.6f} m (overlap a few um) -> {'ok' if ok else 'WRONG'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
