#!/usr/bin/env python3
"""Convert a bdem packing v1 file into a LAMMPS data file for atom_style sphere.

The same data file is read by LAMMPS (29 Sep 2021) and LIGGGHTS-PUBLIC 3.8.0:
both document the atom_style sphere line of the Atoms section as

    atom-ID atom-type diameter density x y z

(LIGGGHTS: /usr/share/doc/liggghts/doc/read_data.txt.gz, "sphere: atom-ID
atom-type diameter density x y z"), where density is mass/volume for 3d
spheres, i.e. mass = 4/3 pi r^3 density.

The box of the data file is exactly the packing's box; the benchmark inputs put
the six walls on its faces.  All particles are type 1.  By default the file
declares 2 atom types: type 2 has no atoms and is the wall material that
LIGGGHTS's `fix wall/gran ... primitive type 2` looks up in its per-type-pair
property tables (so the wall damping can differ from the particle-particle
damping, see in.liggghts).  LAMMPS ignores the unused type.

Usage:
  packing_to_lammps.py PACKING.txt OUT.data [--density 2650] [--types 2]

Prints one machine-readable summary line to stdout:
  particles=N radius_min=.. radius_max=.. box=xlo,ylo,zlo,xhi,yhi,zhi packing_fraction=..
"""

import argparse
import os
import sys

sys.dont_write_bytecode = True  # keep __pycache__ out of the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from packing_io import read_packing, packing_stats  # noqa: E402


def write_lammps_data(path, box, particles, density, ntypes, source=""):
    xlo, ylo, zlo, xhi, yhi, zhi = box
    with open(path, "w") as f:
        # The first line of a LAMMPS data file is a free comment.
        f.write("LAMMPS data file (atom_style sphere) from bdem packing %s\n\n" % source)
        f.write("%d atoms\n" % len(particles))
        f.write("%d atom types\n\n" % ntypes)
        f.write("%.17g %.17g xlo xhi\n" % (xlo, xhi))
        f.write("%.17g %.17g ylo yhi\n" % (ylo, yhi))
        f.write("%.17g %.17g zlo zhi\n\n" % (zlo, zhi))
        # No "# sphere" style hint after the section name: LIGGGHTS 3.8's parser
        # does not need it and plain "Atoms" is valid for both codes.
        f.write("Atoms\n\n")
        for idx, (x, y, z, r) in enumerate(particles, start=1):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (idx, 2.0 * r, density, x, y, z))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("packing")
    ap.add_argument("out")
    ap.add_argument("--density", type=float, default=2650.0, help="particle density [kg/m^3] (default 2650)")
    ap.add_argument("--types", type=int, default=2, help="number of atom types declared (default 2)")
    a = ap.parse_args(argv)
    box, parts = read_packing(a.packing)
    st = packing_stats(box, parts)
    if st["centres_outside_box"]:
        sys.exit("error: %d particle centres lie outside the box; LAMMPS would lose them"
                 % st["centres_outside_box"])
    if a.types < 1:
        sys.exit("error: --types must be >= 1")
    write_lammps_data(a.out, box, parts, a.density, a.types, source=os.path.basename(a.packing))
    print("particles=%d radius_min=%.17g radius_max=%.17g box=%s packing_fraction=%.6f max_wall_overlap=%.6g"
          % (st["particles"], st["r_min"], st["r_max"], ",".join("%.17g" % v for v in box),
             st["packing_fraction"], st["max_wall_overlap"]))


if __name__ == "__main__":
    main()
