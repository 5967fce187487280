#!/usr/bin/env python3
"""Stress under the sleeper at given strains, from the loading.csv of `build/examples/sleeper` runs
(docs/sleeper.md, the tables of "The seed's procedure").

    scripts/sleeper_stress_at.py [--strains 0.006,0.01,...] [--upto 0.05] OUT ...

For each run folder OUT: the stress (MPa) of the sample nearest each strain, the largest stress
up to --upto and its strain, and the largest kinetic energy / sleeper work between 1 % strain
and --upto (the summary's kinetic_to_work_max over that range).
"""
import argparse
import csv
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="sleeper --out folders")
    ap.add_argument("--strains", default="0.006,0.01,0.02,0.03,0.04,0.05", help="comma-separated strains")
    ap.add_argument("--upto", type=float, default=0.05, help="largest stress and kinetic / work up to this strain")
    a = ap.parse_args()
    strains = [float(x) for x in a.strains.split(",")]
    print("| run | " + " | ".join(f"{100 * e:g} %" for e in strains) + f" | largest to {100 * a.upto:g} % | kinetic / work, largest (1-{100 * a.upto:g} %) |")
    print("|---" * (len(strains) + 3) + "|")
    for d in a.runs:
        with open(os.path.join(d, "loading.csv")) as f:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
        at = [min(rows, key=lambda r: abs(r["strain"] - e))["stress_pa"] / 1e6 for e in strains]
        upto = [r for r in rows if r["strain"] <= a.upto + 1e-4]
        top = max(upto, key=lambda r: r["stress_pa"])
        kw = [r["kinetic_energy_j"] / r["sleeper_work_j"] for r in upto if r["strain"] > 0.01 and r["sleeper_work_j"] > 0]
        print(f"| {d} | " + " | ".join(f"{x:.3f}" for x in at) +
              f" | {top['stress_pa'] / 1e6:.3f} at {100 * top['strain']:.1f} % | {max(kw) if kw else 0:.2f} |")


if __name__ == "__main__":
    main()
