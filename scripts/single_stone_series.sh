#!/usr/bin/env bash
# Regenerates docs/single-stone-results.md and docs/figures/single_stone_weibull_N*.png: series of
# M stones (default 20) for N = 300, 500, 700, 1000 particles per stone with the shipped defaults
# (seed Table 2), and a platen-speed check (STONES_SPEED stones of N = 300 at five speeds).
# About 40-60 minutes on 2 cores for the full set.
#
# Usage: scripts/single_stone_series.sh [OUT_DIR]        (default build/single_stone)
#   environment: STONES (20), SIZES ("300 500 700 1000"), SPEEDS ("0.025 0.05 0.1 0.2 0.4"; "" = none),
#                STONES_SPEED (6), THREADS (2), BUILD_DIR (build),
#                PINNED (1: the time step and platen speed of the committed table, see below;
#                0: the program's current defaults), REPORT (docs/single-stone-results.md),
#                FIGDIR (docs/figures)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/single_stone}"
stones="${STONES:-20}"
sizes="${SIZES:-300 500 700 1000}"
speeds="${SPEEDS-0.025 0.05 0.1 0.2 0.4}"
stones_speed="${STONES_SPEED:-6}"
threads="${THREADS:-2}"
bdir="${BUILD_DIR:-build}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$out"
echo "git $(git describe --always --dirty 2>/dev/null || echo unknown), Release build in $bdir, $(date -u +%Y-%m-%d)" > "$out/source.txt"
cmake -S . -B "$bdir" -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build "$bdir" -j"$(nproc)" --target stone_crushing > "$out/build.log"
sc="$bdir/examples/stone_crushing"
# the time step of the committed results (the default until 2026-12-13, then 0.9 after
# docs/speed-vs-error.md); the series ran at the old default platen speed 0.2 m/s
pinned="${PINNED:-1}"
report="${REPORT:-docs/single-stone-results.md}"
figdir="${FIGDIR:-docs/figures}"
speed_flag=()
if [[ "$pinned" == 1 ]]; then
  sc="$sc --dt-fraction 0.5 --time-step-method guard"
  speed_flag=(--platen-speed 0.2)
fi
if [[ "$pinned" == 1 ]]; then
  echo "stone_crushing flags: --dt-fraction 0.5 --time-step-method guard --platen-speed 0.2 (PINNED=1)" >> "$out/source.txt"
else
  echo "stone_crushing flags: none, the program's defaults (PINNED=0)" >> "$out/source.txt"
fi
py=/usr/bin/python3
[[ -x "$py" ]] || py=python3

for n in $sizes; do
  echo "== $stones stones of ~$n particles"
  $sc --stones "$stones" --particles "$n" "${speed_flag[@]}" --threads "$threads" --out "$out/series_$n" --quiet
  "$py" scripts/plot_stone_crushing.py "$out/series_$n" > /dev/null
done
for v in $speeds; do
  echo "== platen speed $v m/s: $stones_speed stones of ~300 particles"
  $sc --stones "$stones_speed" --particles 300 --platen-speed "$v" --threads "$threads" --out "$out/speed_$v" --quiet
done
"$py" scripts/single_stone_report.py "$out" "$report" "$figdir"
echo "wrote $report"
