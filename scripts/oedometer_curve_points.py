#!/usr/bin/env python3
"""Points of oedometer loading curves for comparing runs (docs/oedometer.md, "Seed 3 on 2 idle
cores"): per run folder, the strain at the first sample whose measured lid stress reaches 1 and
2 MPa, and the first sample with a broken bond (its measured stress, target and strain).

  python3 scripts/oedometer_curve_points.py OUT_DIR [OUT_DIR ...]
"""
import csv
import os
import sys


def first(rows, pred):
    return next((r for r in rows if pred(r)), None)


def main(dirs):
    if not dirs:
        sys.exit(__doc__)
    for d in dirs:
        path = os.path.join(d, "loading.csv")
        if not os.path.isfile(path):
            sys.exit(f"oedometer_curve_points: no loading.csv in {d}")
        rows = list(csv.DictReader(open(path)))
        parts = [d]
        for lev in (1.0, 2.0):
            r = first(rows, lambda r: float(r["stress_pa"]) >= lev * 1e6)
            parts.append(f"strain at {lev:g} MPa: " + (f"{100 * float(r['strain']):.3f} %" if r else "never"))
        b = first(rows, lambda r: float(r["broken_bonds"]) > 0)
        if b:
            parts.append(f"first break: measured {float(b['stress_pa']) / 1e6:.3f} MPa, target "
                         f"{float(b['target_stress_pa']) / 1e6:.3f} MPa, strain {100 * float(b['strain']):.3f} %")
        else:
            parts.append("no break")
        print("; ".join(parts))


if __name__ == "__main__":
    main(sys.argv[1:])
