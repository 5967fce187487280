#!/usr/bin/env bash
# Beyond the seed: how strong a progressive failure law (seed Eqs. 2-3: alpha, b) does the
# shear-bond network of docs/granite.md 4b (`jcf_gap05`: k_t / k = 1/3, cohesion 20 x tensile,
# friction tan 10 deg, bonds across gaps up to 0.5) want for UCS / Brazilian? Each variant (alpha,
# b) is first recalibrated to E 65 GPa and UCS 200 MPa (scripts/granite_recalibrate.sh: E_b and
# the bond strengths rescaled on one packing, the shipped packing parameters, seed 1), so every
# row compares the ratio at granite's UCS / E; then the Brazilian disc (one packing for all, the
# shipped disc packing parameters, seed 1) and the direct tension run with the calibrated flags. All runs with touching planes
# (`--touching-planes`: no set-up transient), guard x 0.5, 10 1/s, one thread each, two variants
# side by side. Writes OUT/table.tsv (alpha, b, calibrated E_b and strengths, E, UCS, Brazilian,
# direct tension, their ratios, bonds broken at the UCS peak, class II) and prints it. A variant
# with OUT/VARIANT/table_row.tsv is not repeated. About 2 minutes per variant on one core.
#
# Usage: scripts/granite_progressive_scan.sh [OUT_DIR] [ALPHA:B ...]
#   (default OUT_DIR build/progressive_scan; default variants 0:0 0.1:0.5 0.25:1 0.5:2 1:1 1:3)
#   env: BUILD_DIR (build; its examples/rock_test is used, built if missing)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/progressive_scan}"
shift || true
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(0:0 0.1:0.5 0.25:1 0.5:2 1:1 1:3)
for v in "${variants[@]}"; do
  [[ "$v" =~ ^[0-9.]+:[0-9.]+$ ]] || { echo "granite_progressive_scan.sh: variant '$v'; valid: ALPHA:B, two numbers >= 0" >&2; exit 2; }
done
bd="${BUILD_DIR:-build}"
rt="$bd/examples/rock_test"
if [ ! -x "$rt" ]; then
  cmake -S . -B "$bd" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$bd" -j2 --target rock_test > /dev/null
fi
py=/usr/bin/python3
[ -x "$py" ] || py=python3
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
mkdir -p "$out"
net=(--bond-shear-stiffness-ratio 0.333 --bond-cohesion-ratio 20 --bond-friction 0.176 --friction 0.176 --bond-gap 0.5)
pinned=(--dt-fraction 0.5 --strain-rate 10 --time-step-method guard --touching-planes)
# the start of every calibration: the alpha = b = 0 network's calibration (docs/granite.md 4b)
start=(--bond-modulus 32.2e9 --tensile-strength 17.3e6 --compressive-strength 173e6)

one() {  # one ALPHA:B
  local a="${1%%:*}" b="${1##*:}" d="$out/a${1%%:*}_b${1##*:}"
  [ -f "$d/table_row.tsv" ] && return 0
  mkdir -p "$d"
  THREADS=1 BUILD_DIR="$bd" MAX_ITER=4 nice -n 10 scripts/granite_recalibrate.sh "$d/cal" "${net[@]}" "${pinned[@]}" \
    --alpha "$a" --b "$b" "${start[@]}" > "$d/calibration.md" 2>&1 || true
  local flags
  if [ -f "$d/cal/calibrated_flags.txt" ]; then
    flags="$(cat "$d/cal/calibrated_flags.txt")"
  else  # not within the tolerance: the last iteration's flags, marked in the table
    flags="$(sed -n 's/.*(last: \(.*\)); a rate.*/\1/p' "$d/calibration.md")"
  fi
  # shellcheck disable=SC2086
  nice -n 10 "$rt" --test brazilian --threads 1 --quiet --load-packing "$out/disc.txt" "${net[@]}" "${pinned[@]}" --alpha "$a" --b "$b" $flags --out "$d/brazilian" > /dev/null
  # shellcheck disable=SC2086
  nice -n 10 "$rt" --test tension --threads 1 --quiet --load-packing "$d/cal/packing.txt" "${net[@]}" "${pinned[@]}" \
    --alpha "$a" --b "$b" $flags --out "$d/tension" > /dev/null
  local last
  last="$(ls -d "$d"/cal/iter_* | sed 's/.*iter_//' | sort -n | tail -1)"
  "$py" - "$d" "$last" "$a" "$b" "$([ -f "$d/cal/calibrated_flags.txt" ] && echo yes || echo no)" > "$d/table_row.tsv" <<'PY'
import json, sys
d, last, a, b, ok = sys.argv[1:]
u = json.load(open(f"{d}/cal/iter_{last}/summary.json"))
br = json.load(open(f"{d}/brazilian/summary.json"))
t = json.load(open(f"{d}/tension/summary.json"))
ucs, bz, tt = u["ucs_pa"], br["tensile_strength_pa"], t["tensile_strength_pa"]
print("\t".join(str(x) for x in [
    a, b, ok, f"{u['param_bond_modulus_pa'] / 1e9:.2f}", f"{u['param_tensile_strength_pa'] / 1e6:.2f}",
    f"{u['param_compressive_strength_pa'] / 1e6:.1f}", f"{u['youngs_modulus_pa'] / 1e9:.1f}", f"{ucs / 1e6:.1f}",
    f"{bz / 1e6:.1f}", f"{tt / 1e6:.1f}", f"{ucs / bz:.2f}", f"{ucs / tt:.2f}", u["broken_bonds_at_peak"],
    u["class_ii"], br["broken_bonds_before_loading"]]))
PY
}

# the disc packing, once (every variant's Brazilian runs on it)
[ -f "$out/disc.txt" ] || nice -n 10 "$rt" --test brazilian --threads 1 --quiet "${net[@]}" "${pinned[@]}" --max-steps 1 \
  --save-packing "$out/disc.txt" --out "$out/disc_packing" > /dev/null
jobs=()
for v in "${variants[@]}"; do jobs+=("$v"); done
for ((k = 0; k < ${#jobs[@]}; k += 2)); do
  one "${jobs[k]}" &
  [ $((k + 1)) -lt ${#jobs[@]} ] && one "${jobs[k + 1]}" &
  wait
done
{
  printf 'alpha\tb\tcalibrated\tE_b_gpa\ttensile_mpa\tcompressive_mpa\tE_gpa\tucs_mpa\tbrazilian_mpa\ttension_mpa\tucs_over_brazilian\tucs_over_tension\tbreaks_at_peak_u\tclass_ii_u\tdisc_breaks_before_loading\n'
  for v in "${variants[@]}"; do
    f="$out/a${v%%:*}_b${v##*:}/table_row.tsv"
    [ -f "$f" ] && cat "$f"
  done
} > "$out/table.tsv"
column -t -s $'\t' "$out/table.tsv"
