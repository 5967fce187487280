#!/usr/bin/env bash
# Regenerates docs/granite-results.md and docs/figures/granite_stress_strain.png: the rock tests
# of the shipped granite defaults (uniaxial, Brazilian, triaxial at 1 and 10 MPa, friction
# angles), the loading-rate check (strain rate halved) and a resolution study (three particle
# sizes at the same specimen size). About 5-10 minutes on 2 cores.
#
# Usage: scripts/granite_calibration.sh [OUT_DIR]     (default build/granite)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/granite}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j"$(nproc)" --target rock_test > "$out/build.log"
rt=build/examples/rock_test
# the time step and strain rate of the calibration (the defaults until 2026-12-13, when the defaults
# became 0.9 and 20 1/s after docs/speed-vs-error.md); pinned so that this script reproduces
# docs/granite-results.md
rt="$rt --dt-fraction 0.5 --time-step-method guard"

echo "== friction (uniaxial + triaxial 1 MPa + 10 MPa on one specimen)"
$rt --test friction --threads 2 --strain-rate 10 --out "$out/friction" --save-packing "$out/prism.txt" --quiet
echo "== uniaxial on the saved packing (the reference of the rate check: clusters are drawn anew)"
$rt --test uniaxial --threads 2 --strain-rate 10 --out "$out/uniaxial_reloaded" --load-packing "$out/prism.txt" --quiet
echo "== uniaxial at half the strain rate, same packing"
$rt --test uniaxial --threads 2 --out "$out/uniaxial_half_rate" --load-packing "$out/prism.txt" --strain-rate 5 --quiet
echo "== Brazilian"
$rt --test brazilian --threads 2 --strain-rate 10 --out "$out/brazilian" --quiet
for s in 1.25 0.8; do
  rmin=$(python3 -c "print(0.75e-3*$s)"); rmax=$(python3 -c "print(1.25e-3*$s)")
  echo "== resolution: radii x $s"
  $rt --test uniaxial --threads 2 --strain-rate 10 --out "$out/resolution_$s" --radius-min "$rmin" --radius-max "$rmax" --packing-rate-radius 0 --quiet
done
/usr/bin/python3 scripts/granite_report.py "$out" docs/granite-results.md docs/figures/granite_stress_strain.png
echo "wrote docs/granite-results.md and docs/figures/granite_stress_strain.png"
