#!/usr/bin/env python3
"""The sleeper's stress against the bearing capacity of a cohesionless bed (docs/sleeper.md).

A sleeper spanning the box's width on a bed of frictionless walls is a strip footing in plane
strain. Without cohesion, the ultimate stress under a strip footing of width B (the sleeper's
length along x) pressed to a depth D below a free surface is (Terzaghi's superposition)

    q_ult = 1/2 gamma B N_gamma(phi) + gamma D N_q(phi),
    N_q = exp(pi tan phi) tan^2(45 deg + phi / 2),

with gamma the bed's unit weight (solid fraction x density x g) and phi its friction angle.
N_gamma has no exact closed form; three common ones are used, to show the spread:
Vesic 2 (N_q + 1) tan phi, Meyerhof (N_q - 1) tan(1.4 phi), Brinch Hansen 1.5 (N_q - 1) tan phi.
The bed's own weight is the only confinement in this formula; the box's walls are left out
(frictionless walls are planes of symmetry: the box is a row of sleepers L apart).

For each run folder (sleeper's OUT: summary.json and loading.csv) the script prints the stress
measured at the given strains (the sample nearest each) and the friction angle phi at which
q_ult equals it (D = strain x h0), for each N_gamma; and the same for the seed's Fig. 10 (4.7 MPa
at 0.6 % strain, sleeper 0.2 m, bed 0.33 m high, the solid fraction of the first run), and
q_ult at phi = 30, 40, 50, 60 deg for the first run's bed.

  /usr/bin/python3 scripts/sleeper_bearing_capacity.py RUN [RUN ...] [--density 2650] [--strains 0.01,0.02,0.05]
      [--solid-fraction F]
"""
import argparse
import csv
import json
import math
import os
import sys

G = 9.81


def n_q(phi):
    t = math.tan(phi)
    return math.exp(math.pi * t) * math.tan(math.pi / 4 + phi / 2) ** 2


N_GAMMA = {
    "Vesic": lambda phi: 2 * (n_q(phi) + 1) * math.tan(phi),
    "Meyerhof": lambda phi: (n_q(phi) - 1) * math.tan(1.4 * phi),
    "Hansen": lambda phi: 1.5 * (n_q(phi) - 1) * math.tan(phi),
}


def q_ult(phi, gamma, b, d, rule):
    return 0.5 * gamma * b * N_GAMMA[rule](phi) + gamma * d * n_q(phi)


def phi_for(q, gamma, b, d, rule):
    """The friction angle (deg) at which q_ult = q, by bisection over (1, 62) deg (Meyerhof's
    tan(1.4 phi) has its pole at 64.3 deg); None if q lies outside."""
    lo, hi = math.radians(1), math.radians(62)
    if not (q_ult(lo, gamma, b, d, rule) <= q <= q_ult(hi, gamma, b, d, rule)):
        return None
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if q_ult(mid, gamma, b, d, rule) < q:
            lo = mid
        else:
            hi = mid
    return math.degrees(0.5 * (lo + hi))


def fmt_phi(v):
    return "-" if v is None else f"{v:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--density", type=float, default=2650.0, help="kg/m^3 of the stones' material (the granite: 2650)")
    ap.add_argument("--strains", default="0.01,0.02,0.05")
    ap.add_argument("--phis", default="30,40,50,60", help="friction angles (deg) of the q_ult table at the end")
    ap.add_argument("--solid-fraction", type=float, default=None,
                    help="the bed's solid fraction for every run (default: each summary's solid_fraction; a run from "
                         "--assembly-in has none: give the one of the run that made its bed)")
    a = ap.parse_args()
    strains = [float(x) for x in a.strains.split(",")]
    rules = list(N_GAMMA)
    print("run\tsolid fraction\tgamma N/m^3\tB m\th0 m\tstrain\tstress Pa\t" + "\t".join(f"phi {r} deg" for r in rules))
    first = None
    for run in a.runs:
        s = json.load(open(os.path.join(run, "summary.json")))
        if a.solid_fraction is not None:
            s["solid_fraction"] = a.solid_fraction
        elif "solid_fraction" not in s:
            sys.exit(f"sleeper_bearing_capacity: {run}/summary.json has no solid_fraction (a bed from --assembly-in): "
                     "give the one of the run that made the bed with --solid-fraction")
        gamma = s["solid_fraction"] * a.density * G
        b, h0 = s["sleeper_length_m"], s["bed_height_m"]
        if first is None:
            first = (s["solid_fraction"], gamma, b, h0)
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(os.path.join(run, "loading.csv")))]
        if not rows:
            sys.exit(f"sleeper_bearing_capacity: {run}/loading.csv has no rows")
        for e in strains:
            r = min(rows, key=lambda r: abs(r["strain"] - e))
            q = r["stress_pa"]
            phis = [phi_for(q, gamma, b, r["strain"] * h0, rule) for rule in rules]
            print(f"{run}\t{s['solid_fraction']:.3f}\t{gamma:.0f}\t{b:.4f}\t{h0:.4f}\t{r['strain']:.4f}\t{q:.4g}\t" +
                  "\t".join(fmt_phi(p) for p in phis))
    sf, gamma, b, h0 = first
    gamma_seed = sf * a.density * G
    phis = [phi_for(4.7e6, gamma_seed, 0.2, 0.006 * 0.33, rule) for rule in rules]
    print(f"seed Fig. 10\t{sf:.3f}\t{gamma_seed:.0f}\t0.2000\t0.3300\t0.0060\t4.7e+06\t" + "\t".join(fmt_phi(p) for p in phis))
    print()
    print(f"q_ult (Pa) of the first run's bed (gamma {gamma:.0f} N/m^3, B {b:.4f} m) at the surface (D = 0):")
    print("phi deg\t" + "\t".join(rules))
    for deg in (float(v) for v in a.phis.split(",")):
        print(f"{deg}\t" + "\t".join(f"{q_ult(math.radians(deg), gamma, b, 0.0, r):.3g}" for r in rules))


if __name__ == "__main__":
    main()
