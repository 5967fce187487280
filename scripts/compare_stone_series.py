#!/usr/bin/env python3
"""Compares two stone_crushing series of the same stones (same seeds, e.g. two builds):
sigma0 and Weibull modulus of sigma_char, failed stones, mean contact area, mean breakage strain,
the sum of the stones' crushing wall times, how many failure forces are bitwise equal, and the
stones whose sigma_char differs (docs/performance.md, "Breaking specimens").

  python3 scripts/compare_stone_series.py SERIES_A SERIES_B
"""
import csv
import json
import os
import sys


def load(d):
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(d, "series.csv")) as f:
        rows = list(csv.DictReader(f))
    return s, rows


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    (sa, ra), (sb, rb) = load(argv[1]), load(argv[2])
    if [r["seed"] for r in ra] != [r["seed"] for r in rb]:
        print("the two series are not of the same stones (seeds differ)", file=sys.stderr)
        return 1
    print(f"sigma0 MPa: {sa['sigma_char_sigma0_pa'] / 1e6:.2f} / {sb['sigma_char_sigma0_pa'] / 1e6:.2f}")
    print(f"m_sigma: {sa['sigma_char_weibull_modulus']:.3f} / {sb['sigma_char_weibull_modulus']:.3f}")
    print(f"failed stones: {sa['stones_failed']:g} / {sb['stones_failed']:g}")
    print(f"mean contact area mm^2: {sa['mean_contact_area_m2'] * 1e6:.1f} / {sb['mean_contact_area_m2'] * 1e6:.1f}")
    print(f"mean breakage strain %: {100 * sa['mean_breakage_strain']:.3f} / {100 * sb['mean_breakage_strain']:.3f}")
    wa = sum(float(r["wall_seconds"]) for r in ra)
    wb = sum(float(r["wall_seconds"]) for r in rb)
    print(f"sum of crushing wall s: {wa:.1f} / {wb:.1f}")
    same = sum(1 for x, y in zip(ra, rb) if x["failure_force_n"] == y["failure_force_n"])
    print(f"failure forces bitwise equal: {same} of {len(ra)}")
    for x, y in zip(ra, rb):
        if x["failure_force_n"] != y["failure_force_n"]:
            a, b = float(x["sigma_char_pa"]) / 1e6, float(y["sigma_char_pa"]) / 1e6
            print(f"  stone {x['stone']}: sigma_char {a:.2f} / {b:.2f} MPa ({100 * (b / a - 1):+.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
