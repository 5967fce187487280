#!/usr/bin/env python3
"""Where a sleeper run on rigid stones (sleeper --rigid-stones) leaves the range in which
unbreakable stones stand for the bonded ones: the first sample whose largest contact force on
one particle (loading.csv, max_particle_force_n) exceeds the mean tensile, and then the mean
compressive, bond strength of the stones (summary.json, mean_bond_*_strength_n). A bonded stone
whose sphere carries more than a bond's strength starts to lose bonds there (a sphere is held by
several bonds, so this is where breakage can begin, not where the stone fails). One row per run,
tab-separated, written atomically: the strain and the sleeper stress (running mean over 0.2 % of
strain, as the first-peak analysis) at both crossings, and the strain where that stress first
reaches the seed's first peak (4.7 MPa at 0.6 % in its Fig. 10), empty if never reached; and
the same stress at 0.3, 0.6, 1, 1.5, 2, 3 and 5 % strain (the first sample at or past them;
empty past the run). A run of bonded stones (no particle forces: those columns empty) has
instead the strain and smoothed stress at its first bond break of the loading (empty for rigid
runs and for bonded runs without a break).

  /usr/bin/python3 scripts/sleeper_force_limit.py OUT.tsv RUN_DIR [RUN_DIR ...]
"""
import csv
import json
import os
import sys

SEED_PEAK_PA = 4.7e6  # the seed's first peak (Fig. 10, from its text), at 0.6 % strain
AT_PCT = (0.3, 0.6, 1, 1.5, 2, 3, 5)  # strains (%) at which the smoothed stress is reported


def smoothed(strain, stress, window=0.002):
    out, lo, hi, s = [], 0, 0, 0.0
    for k in range(len(strain)):
        while hi < len(strain) and strain[hi] <= strain[k] + window / 2:
            s += stress[hi]
            hi += 1
        while lo < hi and strain[lo] < strain[k] - window / 2:
            s -= stress[lo]
            lo += 1
        out.append(s / (hi - lo))
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, dirs = sys.argv[1], sys.argv[2:]
    cols = ["run", "rigid_stones", "locked_spin", "friction", "strain_rate_per_s", "mean_bond_tensile_strength_n",
            "strain_at_tensile_force", "stress_at_tensile_force_pa", "mean_bond_compressive_strength_n",
            "strain_at_compressive_force", "stress_at_compressive_force_pa", "strain_at_first_break",
            "stress_at_first_break_pa", "strain_at_seed_peak_stress"] + [f"stress_at_{e:g}_pct_pa" for e in AT_PCT]
    with open(out + ".part", "w") as f:
        f.write("\t".join(cols) + "\n")
        for d in dirs:
            with open(os.path.join(d, "summary.json")) as js:
                s = json.load(js)
            rigid = "max_particle_force_n" in s
            with open(os.path.join(d, "loading.csv")) as c:
                rows = list(csv.DictReader(c))
            e = [float(r["strain"]) for r in rows]
            sm = smoothed(e, [float(r["stress_pa"]) for r in rows])
            row = [os.path.basename(os.path.normpath(d)), str(rigid), str(s.get("locked_spin", not rigid)), str(s.get("friction", 0.0)),
                   str(s["param_strain_rate_per_s"])]
            fm = [float(r["max_particle_force_n"]) for r in rows] if rigid else []
            for key in ("mean_bond_tensile_strength_n", "mean_bond_compressive_strength_n"):
                if not rigid:
                    row += ["", "", ""]
                    continue
                limit = s[key]
                k = next((i for i, v in enumerate(fm) if v > limit), None)
                row += [str(limit), "" if k is None else f"{e[k]:.5g}", "" if k is None else f"{sm[k]:.5g}"]
            k = None if rigid else next((i for i, r in enumerate(rows) if float(r["broken_bonds"]) > 0), None)
            row += ["" if k is None else f"{e[k]:.5g}", "" if k is None else f"{sm[k]:.5g}"]
            k = next((i for i, v in enumerate(sm) if v >= SEED_PEAK_PA), None)
            row.append("" if k is None else f"{e[k]:.5g}")
            for pct in AT_PCT:
                k = next((i for i, v in enumerate(e) if v >= pct / 100), None)
                row.append("" if k is None else f"{sm[k]:.5g}")
            f.write("\t".join(row) + "\n")
    os.replace(out + ".part", out)
    print(out)


if __name__ == "__main__":
    main()
