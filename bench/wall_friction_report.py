#!/usr/bin/env python3
"""Tables of bench/wall_friction.sh (markdown on stdout): one row per run of each part found in
OUT_DIR (oed_wMU, slp_wMU, stones_pMU), against the frictionless-wall run of its part.

Oedometer: the target stress at which 2.5 % of the breakable bonds have broken (the runaway
collapse), the summary's onset with the lid's and floor's measured stresses there, the yield, the constrained modulus, the lid's strain at 2 / 4 / 6
MPa of lid stress, the floor's stress over the lid's there (side-wall friction carries the
difference), the bonds broken at the end, the CPU time.
Sleeper: the stress under the sleeper at 0.6 / 1 / 2 / 3 / 5 % strain, the floor stress over it
at 2 %, the first peak and the largest stress, the bonds broken by 5 %.
Stones: the Weibull fit of sigma_char (sigma0, m), the median failure force, the mean contact
areas, the breakage strain, the splits, and the per-stone ratio to the frictionless run.

Usage: bench/wall_friction_report.py OUT_DIR"""
import csv
import glob
import json
import os
import statistics
import sys

RUNAWAY_FRACTION = 0.025


def load_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def cpu(dirname):
    path = os.path.join(dirname, "time.txt")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        parts = f.read().split()
    return float(parts[1]) + float(parts[2]) if len(parts) >= 3 else None


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def first_at(data, key, level):
    """First row whose data[key] >= level, or None."""
    for r in data:
        if float(r[key]) >= level:
            return r
    return None


def runs(out, prefix):
    found = []
    for d in sorted(glob.glob(os.path.join(out, prefix + "*"))):
        try:
            mu = float(os.path.basename(d)[len(prefix):])
        except ValueError:
            continue  # not a run of the script
        s = load_json(os.path.join(d, "summary.json"))
        if s is not None:
            found.append((mu, d, s))
    return sorted(found)


def fmt(v, scale=1.0, digits=2):
    return "-" if v is None else f"{v / scale:.{digits}f}"


def oedometer(out):
    found = runs(out, "oed_w")
    if not found:
        return
    print("| wall friction | 2.5 % of the bonds broken (target MPa) "
          "| onset of collapse (target MPa) | lid / floor stress at the onset (MPa) | yield (MPa) "
          "| constrained modulus (GPa) | lid strain at 2 / 4 / 6 MPa (%) | floor / lid stress at 2 / 4 / 6 MPa "
          "| bonds broken at the end | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for mu, d, s in found:
        data = rows(os.path.join(d, "loading.csv"))
        r = first_at(data, "broken_bonds", RUNAWAY_FRACTION * s["breakable_bonds"])
        runaway = float(r["target_stress_pa"]) if r else None
        onset = s.get("collapse_target_stress_pa") if s.get("collapse_detected") else None
        q = first_at(data, "target_stress_pa", onset) if onset is not None else None
        there = f"{fmt(float(q['stress_pa']), 1e6)} / {fmt(float(q['stress_bottom_pa']), 1e6)}" if q else "-"
        yld = s.get("yield_stress_pa") if s.get("yielded") else None
        strains, ratios = [], []
        for level in (2e6, 4e6, 6e6):
            q = first_at(data, "stress_pa", level)
            strains.append(fmt(float(q["strain"]) if q else None, 0.01, 3))
            ratios.append(fmt(float(q["stress_bottom_pa"]) / float(q["stress_pa"]) if q else None, 1.0, 3))
        print(f"| {mu:g} | {fmt(runaway, 1e6)} | {fmt(onset, 1e6)} | {there} | {fmt(yld, 1e6, 3)} | "
              f"{fmt(s.get('constrained_modulus_pa'), 1e9, 3)} | {' / '.join(strains)} | {' / '.join(ratios)} | "
              f"{s['broken_bonds_total']} | {fmt(cpu(d), 1.0, 0)} |")
    print()


def sleeper(out):
    found = [(f"{mu:g}", d, s) for mu, d, s in runs(out, "slp_w")]
    found += [(f"{mu:g} at the sleeper's faces alone", d, s) for mu, d, s in runs(out, "slp_face")]
    found += [(f"{mu:g} at the box walls and floor alone", d, s) for mu, d, s in runs(out, "slp_box")]
    if not found:
        return
    print("| wall friction | stress at 0.6 / 1 / 2 / 3 / 5 % strain (MPa) | floor / sleeper stress at 2 % "
          "| first peak (MPa at strain) | largest (MPa at strain) | bonds broken by 5 % | CPU (s) |")
    print("|---|---|---|---|---|---|---|")
    for mu, d, s in found:
        data = rows(os.path.join(d, "loading.csv"))
        at = []
        ratio = None
        for level in (0.006, 0.01, 0.02, 0.03, 0.05):
            q = first_at(data, "strain", level)
            at.append(fmt(float(q["stress_pa"]) if q else None, 1e6))
            if level == 0.02 and q and float(q["stress_pa"]) > 0:
                ratio = float(q["floor_stress_pa"]) / float(q["stress_pa"])
        peak = "none"
        if s.get("first_peak_found"):
            peak = f"{s['first_peak_stress_pa'] / 1e6:.2f} at {100 * s['first_peak_strain']:.2f} %"
        print(f"| {mu} | {' / '.join(at)} | {fmt(ratio, 1.0, 3)} | {peak} | "
              f"{s['max_stress_pa'] / 1e6:.2f} at {100 * s['strain_at_max_stress']:.2f} % | {s['broken_bonds_total']} | "
              f"{fmt(cpu(d), 1.0, 0)} |")
    print()


def stones(out):
    found = runs(out, "stones_p")
    if not found:
        return
    per_stone = {}
    for mu, d, s in found:
        per_stone[mu] = {int(r["seed"]): r for r in rows(os.path.join(d, "series.csv"))}
    ref = per_stone.get(0.0)
    print("| platen friction | sigma0 of sigma_char (MPa) | Weibull modulus | failed | median failure force (kN) "
          "| mean upper / lower contact area (mm^2) | mean breakage strain (%) | splits (largest fragment < 85 %) "
          "| sigma_char / frictionless of the same stone: median (higher) | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for mu, d, s in found:
        st = per_stone[mu]
        failed = [r for r in st.values() if r["failed"] == "1"]
        forces = [float(r["failure_force_n"]) for r in failed]
        up = statistics.mean(float(r["area_upper_m2"]) for r in failed) if failed else None
        lo = statistics.mean(float(r["area_lower_m2"]) for r in failed) if failed else None
        splits = 0
        for r in st.values():
            stone = load_json(os.path.join(d, f"stone_{int(r['stone']):02d}", "summary.json")) or {}
            frac = stone.get("largest_fragment_fraction")
            if stone.get("failed") and frac is not None and frac < 0.85:
                splits += 1
        cmp_txt = "reference"
        if ref is not None and mu != 0.0:
            ratios = [float(st[k]["sigma_char_pa"]) / float(ref[k]["sigma_char_pa"])
                      for k in st if k in ref and st[k]["failed"] == "1" and ref[k]["failed"] == "1"]
            if ratios:
                cmp_txt = f"{statistics.median(ratios):.2f} ({sum(x > 1 for x in ratios)} of {len(ratios)})"
        print(f"| {mu:g} | {s['sigma_char_sigma0_pa'] / 1e6:.1f} | {s['sigma_char_weibull_modulus']:.2f} | "
              f"{len(failed)} of {len(st)} | {fmt(statistics.median(forces) if forces else None, 1e3, 1)} | "
              f"{fmt(up, 1e-6, 0)} / {fmt(lo, 1e-6, 0)} | {100 * s['mean_breakage_strain']:.2f} | {splits} | {cmp_txt} | "
              f"{fmt(cpu(d), 1.0, 0)} |")
    print()


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    oedometer(out)
    sleeper(out)
    stones(out)


if __name__ == "__main__":
    main()
