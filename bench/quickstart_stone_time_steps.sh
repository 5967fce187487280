#!/usr/bin/env bash
# The README's main job (stone_crushing with its embedded defaults: seed 1, ~700 particles) at six
# time steps: guard x 0.1 / 0.5 / 0.9 and spectral x 0.5 / 0.7 / 0.9 (the default since
# 2026-12-13). Prints a markdown table of failure force, sigma_char, breakage strain, failure
# mode and loading steps, for docs/single-stone.md ("The quick-start stone and the time step").
# Each run is deterministic and independent of the thread count.
# Usage: bench/quickstart_stone_time_steps.sh [OUT_DIR]   (about 10 min on 2 cores; needs the Release build in build/)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/quickstart_stone_time_steps}"
bin=build/examples/stone_crushing
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
key() { sed -n "s/^ *\"$1\": \"*\([^\",]*\)\"*,*$/\1/p" "$2"; }
settings=("guard 0.1" "guard 0.5" "guard 0.9" "spectral 0.5" "spectral 0.7" "spectral 0.9")
for s in "${settings[@]}"; do
  set -- $s
  d="$out/$1_$2"
  [ -s "$d/summary.json" ] || OMP_WAIT_POLICY=PASSIVE "$bin" --time-step-method "$1" --dt-fraction "$2" --threads 1 --quiet --out "$d"
done
echo "| method | dt_fraction | time step (s) | failure force (kN) | sigma_char (MPa) | breakage strain (%) | failure mode | loading steps |"
echo "|---|---|---|---|---|---|---|---|"
for s in "${settings[@]}"; do
  set -- $s
  j="$out/$1_$2/summary.json"
  awk -v m="$1" -v f="$2" -v dt="$(key time_step_s "$j")" -v F="$(key failure_force_n "$j")" -v sc="$(key sigma_char_pa "$j")" \
      -v e="$(key breakage_strain "$j")" -v mode="$(key failure_mode "$j")" -v n="$(key loading_steps "$j")" \
      'BEGIN { printf "| %s | %s | %.3g | %.1f | %.2f | %.2f | %s | %d |\n", m, f, dt, F / 1e3, sc / 1e6, 100 * e, mode, n }'
done
echo
echo "machine: $cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
