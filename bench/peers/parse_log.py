#!/usr/bin/env python3
"""Parse a LAMMPS or LIGGGHTS log of in.lammps / in.liggghts and print key=value
fields for the *last* run (the timed one):

  loop_seconds procs steps atoms         from "Loop time of T on P procs for S steps with N atoms"
  pair_seconds neigh_seconds             from the timing breakdown (average over ranks)
  neigh_builds dangerous_builds cpu_use
  ke_final erot_final vmax_final         last thermo row of the timed run
  sanity=ok|FAIL  sanity_reason=...      physics checks, see below

Physics checks (with --box and --radius):
  * atom count unchanged (no lost particles) and equal to --particles;
  * every particle centre inside [lo + r - tol, hi - r + tol] on all axes,
    tol = 0.05 r (so no particle passed through a wall);
  * gravity points to -z: particles press into the bottom wall
    (min z < zlo + r) while the top wall is not pushed harder than the bottom
    one (zhi - max z >= (min z - zlo) - tol);
  * finite KE.  A "settled" flag is printed separately: KE per particle below
    1e-3 m g d (m g d = potential-energy change of one particle moved by one
    diameter), informative only - a jittered/gapped packing is not settled.

Usage: parse_log.py LOG [--box xlo,ylo,zlo,xhi,yhi,zhi --radius R --particles N
                          --density RHO]
"""

import argparse
import math
import re
import sys

LOOP_RE = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def parse(path):
    with open(path, errors="replace") as f:
        lines = [l.rstrip("\n") for l in f]
    loops = [i for i, l in enumerate(lines) if LOOP_RE.match(l)]
    if not loops:
        raise SystemExit("error: no 'Loop time' line in %s (run failed?)" % path)
    li = loops[-1]
    m = LOOP_RE.match(lines[li])
    out = {"loop_seconds": float(m.group(1)), "procs": int(m.group(2)),
           "steps": int(m.group(3)), "atoms": int(m.group(4))}
    # last thermo header before the loop line, and the last numeric row before it
    hdr = None
    row = None
    for i in range(li - 1, -1, -1):
        toks = lines[i].split()
        if not toks:
            continue
        if toks[0] == "Step":
            hdr = toks
            break
        if row is None and toks[0].isdigit():
            row = toks
    if hdr and row and len(hdr) == len(row):
        th = dict(zip(hdr, row))
        # LAMMPS prints "c_vmax"/"v_bxlo" in the header, LIGGGHTS "vmax"/"bxlo"
        out["thermo"] = {re.sub(r"^[cv]_", "", k): float(v) for k, v in th.items()}
    # timing breakdown and stats after the loop line (until the next run / end)
    tail = lines[li:li + 60]
    for l in tail:
        s = l.strip()
        mm = re.match(r"^([\d.]+)% CPU use", s)
        if mm:
            out["cpu_use_percent"] = float(mm.group(1))
        # LAMMPS: "Pair    | min | avg | max | %varavg | %total"
        mm = re.match(r"^(Pair|Neigh|Comm|Modify)\s*\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)", s)
        if mm:
            out[mm.group(1).lower() + "_seconds"] = float(mm.group(3))
        # LIGGGHTS: "Pair  time (%) = 0.39 (86.0)"
        mm = re.match(r"^(Pair|Neigh|Comm|Modify)\s+time \(%\) = ([0-9.eE+-]+)", s)
        if mm:
            out[mm.group(1).lower() + "_seconds"] = float(mm.group(2))
        mm = re.match(r"^Neighbor list builds = (\d+)", s)
        if mm:
            out["neigh_builds"] = int(mm.group(1))
        mm = re.match(r"^Dangerous builds = (\d+)", s)
        if mm:
            out["dangerous_builds"] = int(mm.group(1))
    return out


def sanity(res, box, radius, particles, density, g=9.81):
    reasons = []
    th = res.get("thermo")
    if th is None:
        return "FAIL", "no_thermo_row", None
    ke = th.get("KinEng")
    if ke is None or not math.isfinite(ke):
        reasons.append("ke_not_finite")
    if particles is not None:
        if res["atoms"] != particles or int(th.get("Atoms", -1)) != particles:
            reasons.append("atom_count_%d_vs_%d" % (res["atoms"], particles))
    settled = None
    if box is not None and radius is not None:
        xlo, ylo, zlo, xhi, yhi, zhi = box
        tol = 0.05 * radius
        b = {k: th.get(k) for k in ("bxlo", "bxhi", "bylo", "byhi", "bzlo", "bzhi")}
        if any(v is None for v in b.values()):
            reasons.append("no_bounds_in_thermo")
        else:
            for name, lo, hi, vlo, vhi in (("x", xlo, xhi, b["bxlo"], b["bxhi"]),
                                           ("y", ylo, yhi, b["bylo"], b["byhi"]),
                                           ("z", zlo, zhi, b["bzlo"], b["bzhi"])):
                if vlo < lo + radius - tol or vhi > hi - radius + tol:
                    reasons.append("outside_box_%s" % name)
            bottom_pen = (zlo + radius) - b["bzlo"]     # > 0: pressed into the floor
            top_pen = b["bzhi"] - (zhi - radius)        # > 0: pressed into the lid
            if not (bottom_pen > 0.0):
                reasons.append("not_resting_on_floor")
            if top_pen > bottom_pen + 1e-3 * radius:
                reasons.append("lid_loaded_more_than_floor")
        if density is not None and particles and ke is not None:
            m = 4.0 / 3.0 * math.pi * radius ** 3 * density
            settled = ke / particles < 1e-3 * m * g * 2.0 * radius
    return ("ok" if not reasons else "FAIL"), (",".join(reasons) or "none"), settled


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--box")
    ap.add_argument("--radius", type=float)
    ap.add_argument("--particles", type=int)
    ap.add_argument("--density", type=float, default=2650.0)
    a = ap.parse_args(argv)
    res = parse(a.log)
    box = tuple(float(v) for v in a.box.split(",")) if a.box else None
    st, why, settled = sanity(res, box, a.radius, a.particles, a.density)
    th = res.get("thermo", {})
    fields = [
        ("loop_seconds", "%.6g" % res["loop_seconds"]),
        ("procs", res["procs"]),
        ("steps", res["steps"]),
        ("atoms", res["atoms"]),
        ("pair_seconds", "%.6g" % res["pair_seconds"] if "pair_seconds" in res else "na"),
        ("neigh_seconds", "%.6g" % res["neigh_seconds"] if "neigh_seconds" in res else "na"),
        ("neigh_builds", res.get("neigh_builds", "na")),
        ("dangerous_builds", res.get("dangerous_builds", "na")),
        ("cpu_use_percent", res.get("cpu_use_percent", "na")),
        ("ke_final", "%.6g" % th["KinEng"] if "KinEng" in th else "na"),
        ("vmax_final", "%.6g" % th["vmax"] if "vmax" in th else "na"),
        ("settled", {None: "na", True: "yes", False: "no"}[settled]),
        ("sanity", st),
        ("sanity_reason", why),
    ]
    print(" ".join("%s=%s" % kv for kv in fields))
    return 0 if st == "ok" else 3


if __name__ == "__main__":
    sys.exit(main())
