#!/usr/bin/env bash
# The bond strength of the oedometer's stones (--strength-scale, a factor on the bond tensile and
# compressive strengths of the calibrated granite) against the collapse: the two 8-stone
# aggregates of bench/oedometer_speed_vs_error.sh (its OUT_DIR/agg{1,2}-compacted.bin; its
# generation step makes them; ~40 particles per stone), loaded to 10 MPa at 200 MPa/s with the
# defaults, at strength scales 0.5, 1 and 2 (--assembly-in rescales the saved strengths).
# Optionally the full 90-stone aggregate too: FULL_AGG=path/to/PREFIX-compacted.bin (made by
# `oedometer --assembly-out PREFIX`; about an hour per scale on one core), at FULL_SCALES
# (default "2"), stopping at 10 % strain.
# Prints a markdown table for docs/oedometer.md.
# Usage: bench/oedometer_strength_scale.sh [AGG_DIR] [OUT_DIR]   (about 2 min of CPU without FULL_AGG)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
agg="${1:-build/oedometer-speed-vs-error}"
out="${2:-build/oedometer-strength-scale}"
bin=build/examples/oedometer
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
scales=(0.5 1 2)
runs=()
for seed in 1 2; do
  [ -s "$agg/agg$seed-compacted.bin" ] || { echo "no $agg/agg$seed-compacted.bin (bench/oedometer_speed_vs_error.sh makes it)" >&2; exit 2; }
  for s in "${scales[@]}"; do
    d="$out/s${seed}_x$s"
    # pinned: the stress rate and hold damping of the committed results (the defaults are 1e8 Pa/s and 500/s since 2026-12-22)
    [ -s "$d/summary.json" ] || "$bin" --assembly-in "$agg/agg$seed-compacted.bin" --threads 1 --max-stress 1e7 --stress-rate 2e8 --relax-damping-rate 2000 \
      --sample-every 20 --strength-scale "$s" --out "$d" --quiet
    runs+=("8 stones, seed $seed:$d")
  done
done
if [ -n "${FULL_AGG:-}" ]; then
  for s in ${FULL_SCALES:-2}; do
    d="$out/full_x$s"
    [ -s "$d/summary.json" ] || "$bin" --assembly-in "$FULL_AGG" --threads 1 --sample-every 500 --strength-scale "$s" \
      --max-strain 0.1 --out "$d" --quiet
    runs+=("90 stones:$d")
  done
fi
/usr/bin/python3 - "${runs[@]}" <<'PY'
import json, sys
print("| aggregate | strength scale | collapse onset: target (MPa) | measured stress there (MPa) | strain there | "
      "yield_stress_pa (MPa) | broken bonds | largest measured stress (MPa) | stopped by |")
print("|---|---|---|---|---|---|---|---|---|")
for r in sys.argv[1:]:
    name, d = r.split(":", 1)
    j = json.load(open(f"{d}/summary.json"))
    c = j["collapse_detected"]
    f = lambda k: f"{j[k] / 1e6:.2f}" if c else "none"
    strain = f"{j['collapse_strain']:.4f}" if c else "none"
    y = f"{j['yield_stress_pa'] / 1e6:.2f}" if j["yielded"] else "none"
    print(f"| {name} | {j['param_strength_scale']:g} | {f('collapse_target_stress_pa')} | {f('collapse_stress_pa')} | "
          f"{strain} | {y} | {j['broken_bonds_total']} | {j['max_measured_stress_pa'] / 1e6:.2f} | {j['stopped_by']} |")
PY
echo
echo "machine: $cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
