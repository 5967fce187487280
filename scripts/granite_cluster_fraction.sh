#!/usr/bin/env bash
# The shipped granite with fewer unbreakable clusters (docs/single-stone.md, "Bond model in the
# stones"): rock_test's uniaxial prism and Brazilian disc (seed 1) with the defaults, with
# --cluster-fraction F (default 0: none), and with F and the bond modulus and strengths
# recalibrated to the defaults' UCS and E (scripts/recalibrate_bonds.py, the rule of docs/granite.md
# "Resolution": E_b x E_ref / E, strengths x UCS_ref / UCS, rounded to 4 digits as bench/stone_shape_sensitivity.sh's
# clusters_F_recal uses them). With MAX_SIZE > 0 the clusters also hold at most MAX_SIZE particles
# each (--max-cluster-size; variant names clusters_F_sizeS). Prints a markdown table. About 3
# minutes on one core.
#
# Usage: scripts/granite_cluster_fraction.sh [OUT_DIR] [F] [MAX_SIZE]   (default build/granite_clusters, 0, 0)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/granite_clusters}"
f="${2:-0}"
size="${3:-0}"
name="clusters_$f"
flags=(--cluster-fraction "$f")
if [ "$size" != 0 ]; then name="clusters_${f}_size$size"; flags+=(--max-cluster-size "$size"); fi
rt=build/examples/rock_test
[ -x "$rt" ] || { echo "no $rt: build the examples first" >&2; exit 2; }
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
run() {  # name test flags...
  local name="$1" test="$2"; shift 2
  [ -s "$out/${name}_$test/summary.json" ] || "$rt" --test "$test" --threads 1 --seed 1 "$@" --out "$out/${name}_$test" --quiet
}
for t in uniaxial brazilian; do
  run default "$t"
  run "$name" "$t" "${flags[@]}"
done
ref="$out/default_uniaxial/summary.json"
read -r eb ts cs < <(python3 scripts/recalibrate_bonds.py "$out/${name}_uniaxial/summary.json" "$ref" "$ref" 4)
for t in uniaxial brazilian; do
  run "${name}_recal" "$t" "${flags[@]}" --bond-modulus "$eb" --tensile-strength "$ts" --compressive-strength "$cs"
done
source bench/lib/machine.sh
python3 - "$out" "$name" <<PY
import json, sys
out, name = sys.argv[1], sys.argv[2]
print("| variant | clusters | bond modulus (GPa) | tensile / compressive strength (MPa) | UCS (MPa) | E (GPa) | class II | compressive share, uniaxial | Brazilian (MPa) | UCS / Brazilian |")
print("|---|---|---|---|---|---|---|---|---|---|")
for n in ("default", name, f"{name}_recal"):
    u = json.load(open(f"{out}/{n}_uniaxial/summary.json")); b = json.load(open(f"{out}/{n}_brazilian/summary.json"))
    print(f"| {n} | {u['clusters']} | {u['param_bond_modulus_pa']/1e9:.1f} | {u['param_tensile_strength_pa']/1e6:.1f} / {u['param_compressive_strength_pa']/1e6:.0f} | "
          f"{u['ucs_pa']/1e6:.1f} | {u['youngs_modulus_pa']/1e9:.1f} | {u['class_ii']} | {100*u['compressive_failure_fraction']:.0f} % | "
          f"{b['tensile_strength_pa']/1e6:.1f} | {u['ucs_pa']/b['tensile_strength_pa']:.2f} |")
print()
print("Machine: $cpu, $(nproc) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD); $(date -u +%Y-%m-%d)")
PY
