#!/usr/bin/env python3
"""Check the contact model of in.lammps / in.liggghts: the restitution
coefficient that the gamma_n conversion actually produces, for a head-on
particle-particle collision (m_eff = m/2) and a particle-wall collision
(m_eff = m), with gravity switched off (-var g 0).

Each case is a 2-particle (or 1-particle) data file with a Velocities section;
the unmodified benchmark input runs it, and the final thermo column vmax gives
the rebound speed: e = v_after / v_before.

Usage: check_restitution.py [--logdir /tmp/peers-logs/restitution]
Prints: restitution code=lammps case=particle-particle e=0.5xx expected=0.5 ...
Exit status 1 if any |e - 0.5| > 0.02.
"""

import argparse
import os
import shutil
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # keep __pycache__ out of the source tree
sys.path.insert(0, here)
from parse_log import parse  # noqa: E402

R = 1e-3
RHO = 2650.0
V0 = 0.1


def write_data(path, box, atoms):
    """atoms: list of (x, y, z, vx, vy, vz)."""
    xlo, ylo, zlo, xhi, yhi, zhi = box
    with open(path, "w") as f:
        f.write("restitution check\n\n%d atoms\n2 atom types\n\n" % len(atoms))
        f.write("%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n"
                % (xlo, xhi, ylo, yhi, zlo, zhi))
        f.write("Atoms\n\n")
        for i, a in enumerate(atoms, start=1):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (i, 2 * R, RHO, a[0], a[1], a[2]))
        f.write("\nVelocities\n\n")
        for i, a in enumerate(atoms, start=1):
            f.write("%d %.17g %.17g %.17g 0 0 0\n" % (i, a[3], a[4], a[5]))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--logdir", default=os.path.join(os.environ.get("PEERS_LOG_DIR", "/tmp/peers-logs"),
                                                      "restitution"))
    a = ap.parse_args(argv)
    os.makedirs(a.logdir, exist_ok=True)
    L = 0.01
    box = (0.0, 0.0, 0.0, L, L, L)
    gap = 2e-5   # initial surface gap: 200 steps of approach at 0.1 m/s
    cases = {
        # two spheres approaching head-on along x, each at V0: relative speed 2 V0
        "particle-particle": [(L / 2 - R - gap / 2, L / 2, L / 2, V0, 0, 0),
                              (L / 2 + R + gap / 2, L / 2, L / 2, -V0, 0, 0)],
        # one sphere moving onto the floor at V0
        "particle-wall": [(L / 2, L / 2, R + gap, 0, 0, -V0)],
    }
    codes = [("lammps", shutil.which("lmp") or shutil.which("lmp_serial") or shutil.which("lmp_mpi"),
              os.path.join(here, "in.lammps")),
             ("liggghts", shutil.which("liggghts") or shutil.which("lmp_auto"),
              os.path.join(here, "in.liggghts"))]
    bad = 0
    for case, atoms in cases.items():
        data = os.path.join(a.logdir, case + ".data")
        write_data(data, box, atoms)
        for code, binary, inp in codes:
            if not binary:
                print("restitution code=%s case=%s status=missing_binary" % (code, case))
                bad += 1
                continue
            log = os.path.join(a.logdir, "%s_%s.log" % (code, case))
            cmd = [binary, "-nocite", "-in", inp, "-log", log, "-var", "data", data,
                   "-var", "warmup", "300", "-var", "steps", "300", "-var", "thevery", "50",
                   "-var", "g", "0", "-var", "r", repr(R), "-var", "rho", repr(RHO)]
            for k, v in zip(("xlo", "ylo", "zlo", "xhi", "yhi", "zhi"), box):
                cmd += ["-var", k, repr(v)]
            env = dict(os.environ, OMP_NUM_THREADS="1")
            with open(log + ".screen", "w") as scr:
                subprocess.run(cmd, stdout=scr, stderr=subprocess.STDOUT, check=True, env=env)
            vmax = parse(log)["thermo"]["vmax"]
            e = vmax / V0          # each particle's speed relative to the centre of mass
            ok = abs(e - 0.5) <= 0.02
            bad += not ok
            print("restitution code=%s case=%s e=%.4f expected=0.5 pass=%d log=%s"
                  % (code, case, e, int(ok), log))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
