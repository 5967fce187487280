#!/usr/bin/env bash
# Speed against error for the uniaxial rock test: sweeps the time step (fraction of the critical
# step) and the loading rate (strain rate) on one saved packing, and reports UCS and E, their
# error against the most accurate setting of each sweep, and the wall time. Writes
# docs/speed-vs-error.md and docs/figures/speed_vs_error_uniaxial.png.
#
# Usage: bench/speed_vs_error.sh [OUT_DIR]     (default build/speed-vs-error; ~5 minutes, 2 cores)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/speed-vs-error}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j"$(nproc)" --target rock_test > "$out/build.log"
rt=build/examples/rock_test
pk="$out/prism.txt"
[[ -s "$pk" ]] || $rt --test uniaxial --threads 2 --out "$out/make_packing" --save-packing "$pk" --quiet
for f in 0.1 0.25 0.5 0.75 0.95; do
  echo "== dt fraction $f"
  $rt --test uniaxial --threads 2 --load-packing "$pk" --dt-fraction "$f" --out "$out/dt_$f" --quiet
done
for r in 2.5 5 10 20 40; do
  echo "== strain rate $r 1/s"
  $rt --test uniaxial --threads 2 --load-packing "$pk" --strain-rate "$r" --out "$out/rate_$r" --quiet
done
/usr/bin/python3 bench/speed_vs_error_report.py "$out" docs/speed-vs-error.md docs/figures/speed_vs_error_uniaxial.png
echo "wrote docs/speed-vs-error.md"
