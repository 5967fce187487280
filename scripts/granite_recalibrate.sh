#!/usr/bin/env bash
# Recalibrates the granite's bond parameters for a specimen other than the shipped calibration
# prism (finer or coarser particles, another size): the bond modulus E_b to a target Young's
# modulus and the tensile and compressive bond strengths to a target UCS, on one packing of that
# specimen (docs/granite.md, "Resolution": quasi-statically E is proportional to E_b and the UCS
# to the bond strengths at a fixed packing; scripts/recalibrate_bonds.py does one such step).
#
# Runs rock_test --test uniaxial with the given arguments (iteration 0: a new packing, saved),
# then rescales the three bond parameters by the targets over the measured values and reruns on
# the saved packing, until E and UCS are both within TOL of their targets or MAX_ITER rescalings
# have run. Prints a markdown table of the iterations and the flags to use, and writes them to
# OUT_DIR/calibrated_flags.txt. Exit status 1 if the tolerance was not reached.
#
# Usage: scripts/granite_recalibrate.sh OUT_DIR [rock_test arguments...]
#   e.g.  scripts/granite_recalibrate.sh out/cal_fine --radius-min 3e-4 --radius-max 5e-4
#   env:  TARGET_E (Pa, default 65e9), TARGET_UCS (Pa, default 200e6), TOL (relative, 0.02),
#         MAX_ITER (3), THREADS (2), BUILD_DIR (build)
# The arguments must describe the specimen only (size, radii, seed, rates); the script gives
# --test, --load-packing / --save-packing, --out and the three bond parameters itself (given
# last, they win over the same flags in the arguments).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
usage="usage: scripts/granite_recalibrate.sh OUT_DIR [rock_test arguments...]"
out="${1:?$usage}"
shift
te="${TARGET_E:-65e9}"
tu="${TARGET_UCS:-200e6}"
tol="${TOL:-0.02}"
max_iter="${MAX_ITER:-3}"
threads="${THREADS:-2}"
rt="${BUILD_DIR:-build}/examples/rock_test"
[ -x "$rt" ] || { echo "no $rt: build the examples first (cmake --build build --target rock_test)" >&2; exit 2; }
py=/usr/bin/python3
[ -x "$py" ] || py=python3
# the targets and the tolerance are checked before anything runs
"$py" - "$te" "$tu" "$tol" "$max_iter" <<'PY' || exit 2
import sys
te, tu, tol, it = sys.argv[1:]
def bad(name, value, rng):
    sys.exit(f"granite_recalibrate.sh: {name} = {value!r}; valid: {rng}")
try:
    te_, tu_, tol_ = float(te), float(tu), float(tol)
except ValueError:
    bad("TARGET_E / TARGET_UCS / TOL", (te, tu, tol), "numbers")
if not te_ > 0: bad("TARGET_E", te, "> 0 Pa")
if not tu_ > 0: bad("TARGET_UCS", tu, "> 0 Pa")
if not 0 < tol_ < 1: bad("TOL", tol, "0 < TOL < 1 (relative)")
if not it.isdigit() or not 1 <= int(it) <= 20: bad("MAX_ITER", it, "an integer in [1, 20]")
PY
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
echo "== iteration 0: the given parameters, a new packing (saved to $out/packing.txt)"
"$rt" --test uniaxial --threads "$threads" "$@" --save-packing "$out/packing.txt" --out "$out/iter_0" --quiet
# E and UCS of a run within the tolerance? (exit status 0 if so)
within() {
  "$py" - "$1" "$te" "$tu" "$tol" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
te, tu, tol = map(float, sys.argv[2:])
sys.exit(0 if abs(s["youngs_modulus_pa"] / te - 1) <= tol and abs(s["ucs_pa"] / tu - 1) <= tol else 1)
PY
}
last=0
ok=0
within "$out/iter_0/summary.json" && ok=1
k=0
while [[ "$ok" == 0 && "$k" -lt "$max_iter" ]]; do
  k=$((k + 1))
  read -r eb ts cs < <("$py" scripts/recalibrate_bonds.py "$out/iter_$((k - 1))/summary.json" "$te" "$tu" 6)
  echo "== iteration $k: bond modulus $eb Pa, strengths $ts / $cs Pa, on the saved packing"
  "$rt" --test uniaxial --threads "$threads" "$@" --load-packing "$out/packing.txt" --bond-modulus "$eb" \
    --tensile-strength "$ts" --compressive-strength "$cs" --out "$out/iter_$k" --quiet
  last=$k
  within "$out/iter_$k/summary.json" && ok=1
done
"$py" - "$out" "$last" "$te" "$tu" "$tol" "$ok" <<'PY'
import json, sys
out, last, te, tu, tol, ok = sys.argv[1], int(sys.argv[2]), *map(float, sys.argv[3:6]), sys.argv[6] == "1"
print()
print(f"| iteration | packing | bond modulus (GPa) | tensile / compressive strength (MPa) | E (GPa; target {te / 1e9:g}) | "
      f"UCS (MPa; target {tu / 1e6:g}) | strain at peak (%) | class II | particles |")
print("|---|---|---|---|---|---|---|---|---|")
for k in range(last + 1):
    s = json.load(open(f"{out}/iter_{k}/summary.json"))
    print(f"| {k} | {'new, saved' if k == 0 else 'saved'} | {s['param_bond_modulus_pa'] / 1e9:.2f} | "
          f"{s['param_tensile_strength_pa'] / 1e6:.1f} / {s['param_compressive_strength_pa'] / 1e6:.0f} | "
          f"{s['youngs_modulus_pa'] / 1e9:.2f} | {s['ucs_pa'] / 1e6:.1f} | {100 * s['strain_at_peak']:.3f} | "
          f"{s['class_ii']} | {s['particles']} |")
s = json.load(open(f"{out}/iter_{last}/summary.json"))
flags = (f"--bond-modulus {s['param_bond_modulus_pa']:.6g} --tensile-strength {s['param_tensile_strength_pa']:.6g} "
         f"--compressive-strength {s['param_compressive_strength_pa']:.6g}")
print()
if ok:
    print(f"within {100 * tol:g} % of both targets after {last} rescaling(s); the flags: {flags}")
    with open(f"{out}/calibrated_flags.txt", "w") as f:
        f.write(flags + "\n")
else:
    print(f"NOT within {100 * tol:g} % of both targets after {last} rescaling(s) (last: {flags}); "
          "a rate-dependent or strongly non-linear specimen? check strain_at_peak and the stress-strain CSVs")
PY
[[ "$ok" == 1 ]] || exit 1
