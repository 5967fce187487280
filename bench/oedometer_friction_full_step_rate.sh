#!/usr/bin/env bash
# Time step and stress rate of the oedometer's bonded phase on the full default aggregate (90
# stones of ~175 particles, seed 1) with friction between the stones (--friction 0.5, beyond the
# seed): what each choice costs on the collapse onset, the yield and the constrained modulus.
# Every run loads the same compacted aggregate (--assembly-in), so the setting is the only
# difference. bench/oedometer_speed_vs_error.sh does the same on 8-stone aggregates, which do
# not collapse below 10 MPa with friction; this is the case that does (docs/oedometer.md).
#
# Settings (one thread each, JOBS of them at a time): the default (spectral step x 0.9,
# 100 MPa/s); step x 0.7 and x 0.5 at 100 MPa/s (reference of the step: x 0.5); 50, 200 and
# 400 MPa/s at x 0.9 (reference of the rate: 50 MPa/s). About 90 min of CPU on the machine
# named in docs/oedometer.md; with JOBS=2 about 50 min on 2 cores.
#
# Usage: bench/oedometer_friction_full_step_rate.sh [OUT_DIR]   (default build/oedometer-friction-full)
#   AGG=FILE     the compacted aggregate to load (PREFIX-compacted.bin of `oedometer --assembly-out
#                PREFIX`); default OUT_DIR/agg1-compacted.bin, made first if missing (the default
#                generation of seed 1, about 15 min on 2 threads)
#   BIN=FILE     the oedometer program (default build/examples/oedometer, built here in Release)
#   JOBS=N       runs at a time (default 2)
#   FRICTION=MU  (default 0.5)
#   OSE_RESUME=1 keep the runs of OUT_DIR that finished
# Then: /usr/bin/python3 bench/oedometer_friction_full_report.py OUT_DIR  (the table, markdown)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/oedometer-friction-full}"
jobs="${JOBS:-2}"
friction="${FRICTION:-0.5}"
resume="${OSE_RESUME:-0}"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
[[ -x /usr/bin/time ]] || { echo "oedometer_friction_full_step_rate.sh: /usr/bin/time is needed (Debian: apt-get install time)" >&2; exit 1; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "oedometer_friction_full_step_rate.sh: JOBS must be a positive integer, got '$jobs'" >&2; exit 2; }
mkdir -p "$out"
if [[ -z "${BIN:-}" ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
  cmake --build build -j2 --target oedometer > "$out/build.log"
  BIN=build/examples/oedometer
fi
[[ -x "$BIN" ]] || { echo "oedometer_friction_full_step_rate.sh: BIN '$BIN' is not an executable" >&2; exit 2; }
agg="${AGG:-$out/agg1-compacted.bin}"
if [[ ! -s "$agg" ]]; then
  [[ -z "${AGG:-}" ]] || { echo "oedometer_friction_full_step_rate.sh: AGG '$agg' is missing or empty" >&2; exit 2; }
  echo "== generation of seed 1 (stones, sedimentation, compaction; its short loading is not used)" >&2
  OMP_NUM_THREADS="$jobs" "$BIN" --seed 1 --threads "$jobs" --max-stress 1e6 --linear-to-fraction 1 --assembly-out "$out/agg1" \
    --out "$out/make1" --quiet > "$out/make1.log" 2>&1
fi
source bench/lib/timed_run.sh  # run NAME -- command...
echo "start $(date -u +%FT%TZ) $(uptime) agg=$agg bin=$BIN friction=$friction" >> "$out/load.txt"
common=(--assembly-in "$agg" --threads 1 --friction "$friction" --sample-every 100)
# longest first, so the slots stay busy
settings=(
  "rate_5e7 --stress-rate 5e7"
  "dt_0.5 --dt-fraction 0.5"
  "dt_0.7 --dt-fraction 0.7"
  "default"
  "rate_2e8 --stress-rate 2e8"
  "rate_4e8 --stress-rate 4e8"
)
for s in "${settings[@]}"; do
  read -r name args <<< "$s"
  # shellcheck disable=SC2086
  run "$name" -- "$BIN" "${common[@]}" $args &
  while (( $(jobs -rp | wc -l) >= jobs )); do wait -n || true; done
done
wait
echo "end $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
echo "done: /usr/bin/python3 bench/oedometer_friction_full_report.py $out" >&2
