#!/usr/bin/env python3
"""Table of bench/oedometer_friction_full_step_rate.sh: one row per setting, with the error of
the collapse onset, of the target stress at which 2.5 % of the breakable bonds have broken (the
runaway collapse; loading.csv), of the yield and of the constrained modulus against the reference
of its kind (the step: spectral x 0.5; the rate: 50 MPa/s), the steps and the CPU time.

Usage: bench/oedometer_friction_full_report.py OUT_DIR   (markdown on stdout)"""
import json
import os
import sys

ROWS = [  # name, kind, label
    ("dt_0.5", "step", "spectral x 0.5, 100 MPa/s (reference of the step)"),
    ("dt_0.7", "step", "spectral x 0.7, 100 MPa/s"),
    ("default", "both", "spectral x 0.9, 100 MPa/s (the default)"),
    ("rate_5e7", "rate", "spectral x 0.9, 50 MPa/s (reference of the rate)"),
    ("rate_2e8", "rate", "spectral x 0.9, 200 MPa/s"),
    ("rate_4e8", "rate", "spectral x 0.9, 400 MPa/s"),
]
KEYS = [("collapse_target_stress_pa", "onset"), ("runaway_target_stress_pa", "runaway"),
        ("yield_stress_pa", "yield"), ("constrained_modulus_pa", "modulus")]
RUNAWAY_FRACTION = 0.025  # of the breakable bonds broken since the start of loading


def runaway_target(out, name, breakable):
    """Target stress (Pa) of the first sample with RUNAWAY_FRACTION of the breakable bonds broken."""
    import csv
    with open(os.path.join(out, name, "loading.csv")) as f:
        for row in csv.DictReader(f):
            if float(row["broken_bonds"]) >= RUNAWAY_FRACTION * breakable:
                return float(row["target_stress_pa"])
    return None


def load(out, name):
    path = os.path.join(out, name, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        s = json.load(f)
    with open(os.path.join(out, name, "time.txt")) as f:
        wall, user, sys_ = (float(x) for x in f.read().split())
    s["_cpu"] = user + sys_
    s["runaway_target_stress_pa"] = runaway_target(out, name, s["breakable_bonds"])
    return s


def value(s, key):
    if key == "collapse_target_stress_pa" and not s.get("collapse_detected"):
        return None
    if key == "yield_stress_pa" and not s.get("yielded"):
        return None
    return s.get(key)


def err(v, ref):
    if v is None or ref is None:
        return "-"
    return f"{100.0 * (v - ref) / ref:+.1f} %"


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    runs = {name: load(out, name) for name, _, _ in ROWS}
    refs = {"step": runs.get("dt_0.5"), "rate": runs.get("rate_5e7")}
    print("| setting | onset of collapse (target MPa) | 2.5 % of the bonds broken (target MPa) | yield (MPa) "
          "| constrained modulus (GPa) | error of onset / 2.5 % / yield / modulus against the reference "
          "| bonds broken at the end | time step (ns) | steps | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, kind, label in ROWS:
        s = runs[name]
        if s is None:
            print(f"| {label} | not run or failed | | | | | | | | |")
            continue
        onset, runaway, yld, mod = (value(s, k) for k, _ in KEYS)
        errs = []
        for k2 in (["step", "rate"] if kind == "both" else [kind]):
            ref = refs[k2]
            if ref is None or ref is s:
                continue
            e = " / ".join(err(value(s, k), value(ref, k)) for k, _ in KEYS)
            errs.append(f"{e} ({k2})")
        fmt = lambda v, scale, d: "none" if v is None else f"{v / scale:.{d}f}"
        print(f"| {label} | {fmt(onset, 1e6, 2)} | {fmt(runaway, 1e6, 2)} | {fmt(yld, 1e6, 3)} | {fmt(mod, 1e9, 3)} | "
              f"{'; '.join(errs) if errs else 'reference'} | {s['broken_bonds_total']} | "
              f"{s['time_step_s'] * 1e9:.1f} | {s['steps']} | {s['_cpu']:.0f} |")


if __name__ == "__main__":
    main()
