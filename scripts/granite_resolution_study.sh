#!/usr/bin/env bash
# Resolution study of the shipped granite (issue 3): the uniaxial prism of rock_test (20 x 20 x
# 40 mm) with its particle radii scaled by 1.25 ... 0.4 (about 1,100 to 33,000 particles), the
# shipped defaults otherwise (spectral step x 0.9, strain rate 20 1/s). Two seeds at the coarser
# scales show the specimen-to-specimen scatter. Writes docs/granite-resolution.md and
# docs/figures/granite_resolution.png. About 30-60 minutes on 2 cores, the recalibrated run at the
# finest scale included (the radius expansion of the finest packings is the largest part).
#
# Usage: scripts/granite_resolution_study.sh [OUT_DIR]     (default build/granite_resolution)
#        BDEM_RESOLUTION_SCALES="1.25 1.0" to run a subset (the report takes whatever is there)
#        BDEM_RESOLUTION_ARGS="--packing-rate-radius 0" adds arguments to every run (here: the
#        packing rates as given at every size, the rule before 2026-12-13; docs/granite.md)
#        BDEM_RESOLUTION_DOC=NAME writes docs/NAME.md and docs/figures/NAME.png instead
#        BDEM_RESOLUTION_RECALIBRATE=0 skips the recalibrated run at the finest scale
#        BDEM_RESOLUTION_SEEDS="1" the seeds of every scale (default: 1 and 2 at 1.25-0.64, 1 finer)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/granite_resolution}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j"$(nproc)" --target rock_test > "$out/build.log"
source bench/lib/machine.sh
export BDEM_MACHINE="$cpu, $(nproc) cores, idle ${idle:=$(idle_percent)} % at the start" BDEM_COMPILER="$compiler" BDEM_FLAGS="$flags"
export BDEM_COMMIT="$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- include examples || echo '+local changes')"
# a copy, so that rebuilding build/ during the study does not change the program under it
cp build/examples/rock_test "$out/rock_test"
rt="$out/rock_test"
scales="${BDEM_RESOLUTION_SCALES:-1.25 1.0 0.8 0.64 0.5 0.4}"
for s in $scales; do
  rmin=$(python3 -c "print(0.75e-3*$s)"); rmax=$(python3 -c "print(1.25e-3*$s)")
  seeds="1"
  case "$s" in 1.25|1.0|0.8|0.64) seeds="1 2" ;; esac
  seeds="${BDEM_RESOLUTION_SEEDS:-$seeds}"
  for seed in $seeds; do
    dir="$out/scale_${s}_seed_${seed}"
    if [[ -f "$dir/summary.json" ]]; then echo "== radii x $s, seed $seed: kept"; continue; fi
    echo "== radii x $s, seed $seed"
    # shellcheck disable=SC2086
    $rt --test uniaxial --threads 2 --seed "$seed" --radius-min "$rmin" --radius-max "$rmax" ${BDEM_RESOLUTION_ARGS:-} --out "$dir" --quiet
  done
done
# A calibration for the finest resolution: the bond modulus scaled by 65 GPa / E and the bond
# strengths by 200 MPa / UCS of the finest run of seed 1 (quasi-statically, E is proportional
# to E_b and the UCS to the strengths), checked on the same packing (the packing does not depend
# on the bond parameters, and the clusters are drawn alike).
fine="${scales##* }"
ref="$out/scale_${fine}_seed_1/summary.json"
if [[ "${BDEM_RESOLUTION_RECALIBRATE:-1}" != 0 && -f "$ref" && ! -f "$out/recalibrated_${fine}_seed_1/summary.json" ]]; then
  read -r eb ts cs < <(python3 scripts/recalibrate_bonds.py "$ref" 65e9 200e6)
  rmin=$(python3 -c "print(0.75e-3*$fine)"); rmax=$(python3 -c "print(1.25e-3*$fine)")
  echo "== radii x $fine, seed 1, recalibrated: bond modulus $eb Pa, strengths $ts / $cs Pa"
  # shellcheck disable=SC2086
  $rt --test uniaxial --threads 2 --seed 1 --radius-min "$rmin" --radius-max "$rmax" ${BDEM_RESOLUTION_ARGS:-} --bond-modulus "$eb" \
      --tensile-strength "$ts" --compressive-strength "$cs" --out "$out/recalibrated_${fine}_seed_1" --quiet
fi
doc="${BDEM_RESOLUTION_DOC:-granite-resolution}"
export BDEM_RESOLUTION_ARGS="${BDEM_RESOLUTION_ARGS:-}"
/usr/bin/python3 scripts/granite_resolution_report.py "$out" "docs/$doc.md" "docs/figures/${doc//-/_}.png"
echo "wrote docs/$doc.md and docs/figures/${doc//-/_}.png"
