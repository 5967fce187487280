#!/usr/bin/python3
"""Bond parameters that bring a uniaxial rock_test run to a target E and UCS (docs/granite.md,
"Resolution"): quasi-statically, on a fixed packing, E is proportional to the bond modulus and
the UCS to the bond strengths, so E_b x E_target / E and both strengths x UCS_target / UCS.

Usage: scripts/recalibrate_bonds.py SUMMARY_JSON E_TARGET_PA UCS_TARGET_PA [DIGITS]
Prints "bond_modulus_pa tensile_strength_pa compressive_strength_pa" (rounded to DIGITS
significant digits if given). A target may also be a summary.json, whose E or UCS is taken.
"""
import json
import sys


def target(arg, key):
    if arg.endswith(".json"):
        with open(arg) as f:
            return json.load(f)[key]
    return float(arg)


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        s = json.load(f)
    fe = target(sys.argv[2], "youngs_modulus_pa") / s["youngs_modulus_pa"]
    fs = target(sys.argv[3], "ucs_pa") / s["ucs_pa"]
    v = [s["param_bond_modulus_pa"] * fe, s["param_tensile_strength_pa"] * fs, s["param_compressive_strength_pa"] * fs]
    if len(sys.argv) == 5:
        v = [float(f"%.{int(sys.argv[4])}g" % x) for x in v]
    print(*v)


if __name__ == "__main__":
    main()
