#!/usr/bin/env python3
"""Diagnostics behind docs/granite.md sections 1 and 4b (Brazilian disc and saved packings).

  breaks RUN_DIR [--first N]   where the first N bonds broken during loading lie in a Brazilian
                               run (breaks.csv, the disc's box from summary.json): how many within
                               0.2 D of the loaded ends (|z - z_c| > 0.3 D) and in the central 0.4 D
                               (|z - z_c| < 0.2 D); default N = 20
  overlaps PACKING             how far the particles of a saved packing (bdem packing v1) reach
                               past the planes of its box: count, largest and mean overlap / mean
                               radius, per axis (the set-up transient of --touching-planes)
  bond-radius PACKING          bdem's bond (radius r_b = (r_i + r_j) / 2: k ~ (r_i + r_j) / 2 at
                               E_b = 2E / pi, strength ~ r_b^2) against JCFpm's (k_n = 2 E r_i r_j /
                               (r_i + r_j), strength ~ min(r_i, r_j)^2) over random pairs of the
                               packing's radii (seed 1, --pairs, default 20000): mean ratios

All lengths in m; run with /usr/bin/python3 (the standard library only).
"""
import argparse
import csv
import json
import os
import random
import sys


def read_packing(path):
    if not os.path.isfile(path):
        sys.exit(f"granite_brazilian_diagnostics: no packing file {path}")
    box, rows = None, []
    with open(path) as f:
        for line in f:
            s = line.split()
            if not s or s[0].startswith("#"):
                continue
            if s[0] == "box":
                box = [float(v) for v in s[1:7]]
            else:
                rows.append([float(v) for v in s[:4]])
    if box is None or not rows:
        sys.exit(f"granite_brazilian_diagnostics: {path} is not a bdem packing v1 (box line and x y z r rows)")
    return box, rows


def breaks(a):
    summ = os.path.join(a.run, "summary.json")
    path = os.path.join(a.run, "breaks.csv")
    for p in (summ, path):
        if not os.path.isfile(p):
            sys.exit(f"granite_brazilian_diagnostics: no {p}")
    s = json.load(open(summ))
    if s.get("test") != "brazilian":
        sys.exit(f"granite_brazilian_diagnostics: {a.run} is not a Brazilian run (test = {s.get('test')!r})")
    d = s["specimen_width_m"]  # the disc diameter
    rows = [r for r in csv.DictReader(open(path)) if r["loading"] == "1"][: a.first]
    # the disc's centre height: the middle of the broken bonds' box is not it, the specimen's is
    zc = 0.5 * s["specimen_height_m"] if "specimen_height_m" in s else 0.5 * d
    ends = sum(1 for r in rows if abs(float(r["z_m"]) - zc) > 0.3 * d)
    centre = sum(1 for r in rows if abs(float(r["z_m"]) - zc) < 0.2 * d)
    print(f"{a.run}: the first {len(rows)} loading breaks: {ends} within 0.2 D of the loaded ends, "
          f"{centre} in the central 0.4 D (D = {d:g} m, centre z = {zc:g} m)")


def overlaps(a):
    box, rows = read_packing(a.packing)
    rmean = sum(r[3] for r in rows) / len(rows)
    print(f"{a.packing}: {len(rows)} particles, mean radius {rmean:g} m")
    for k, name in enumerate("xyz"):
        lo, hi = box[k], box[k + 3]
        ov = [r[3] - (r[k] - lo) for r in rows if r[k] - r[3] < lo] + [r[k] + r[3] - hi for r in rows if r[k] + r[3] > hi]
        if ov:
            print(f"  {name}: {len(ov)} particles overlap a box plane, largest {max(ov) / rmean:.4f} r, "
                  f"mean {sum(ov) / len(ov) / rmean:.4f} r")
        else:
            print(f"  {name}: no particle overlaps a box plane")


def bond_radius(a):
    _, rows = read_packing(a.packing)
    r = [row[3] for row in rows]
    rng = random.Random(1)
    area = stiff = 0.0
    for _ in range(a.pairs):
        ri, rj = rng.choice(r), rng.choice(r)
        rb = 0.5 * (ri + rj)
        area += rb * rb / min(ri, rj) ** 2
        stiff += rb / (2 * ri * rj / (ri + rj))
    print(f"{a.packing}: over {a.pairs} random pairs, bdem / JCFpm bond strength {area / a.pairs:.4f}, "
          f"bond stiffness {stiff / a.pairs:.4f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("breaks")
    b.add_argument("run")
    b.add_argument("--first", type=int, default=20)
    o = sub.add_parser("overlaps")
    o.add_argument("packing")
    br = sub.add_parser("bond-radius")
    br.add_argument("packing")
    br.add_argument("--pairs", type=int, default=20000)
    a = ap.parse_args()
    if a.cmd == "breaks" and a.first < 1:
        sys.exit("granite_brazilian_diagnostics: --first must be >= 1")
    if a.cmd == "bond-radius" and a.pairs < 1:
        sys.exit("granite_brazilian_diagnostics: --pairs must be >= 1")
    {"breaks": breaks, "overlaps": overlaps, "bond-radius": bond_radius}[a.cmd](a)


if __name__ == "__main__":
    main()
