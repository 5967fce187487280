#!/usr/bin/env bash
# Speed against error of the oedometer's bonded phase (issue 6): the time step (guard and
# spectral, as fractions of their stable steps) and the loading rate, on small aggregates of
# rigidified stones that this script makes first (8 stones of ~40 particles; seeds 1 and 2),
# each loaded to 10 MPa from the same compacted aggregate (--assembly-in), so only the setting
# differs between the runs of one aggregate. Writes the section "Oedometer" of
# docs/speed-vs-error.md (between the markers oedometer:begin/end, which
# bench/speed_vs_error_report.py keeps when it rewrites the document).
#
# Headline: the collapse onset (`collapse_target_stress_pa`, the target stress at which the bonds
# start to break at more than 2 % of the breakable bonds per MPa, docs/oedometer.md); also the
# constrained modulus of the linear range and the bonds broken by the end. References: guard x
# 0.1 at the default rate (200 MPa/s) for the time step; 50 MPa/s at the default step for the
# rate. Every run single-threaded (--threads 1, OMP_NUM_THREADS=1), cost = CPU time of the
# process (/usr/bin/time: the assembly load, the reload and hold at 0.25 MPa and the loading),
# step counts exact.
#
# Usage: bench/oedometer_speed_vs_error.sh [OUT_DIR]    (default build/oedometer-speed-vs-error)
#   OSE_QUICK=1   8 stones of ~20 particles to 3 MPa, one aggregate: a check of the pipeline (a few
#                 minutes); the section goes to OUT_DIR/section.md, docs/ is not touched
#   OSE_RESUME=1  keep the runs of OUT_DIR that finished and run the rest
#   OSE_FRICTION=MU  every loading with --friction MU (friction between the stones, beyond the seed;
#                 the aggregates are the same, their rigid phases being frictionless): the time steps
#                 at today's default stress rate (100 MPa/s), its own section (markers
#                 oedometer-friction:begin/end) and figure; default OUT_DIR
#                 build/oedometer-speed-vs-error-friction
# Run it niced on a shared machine: nice -n 10 bench/oedometer_speed_vs_error.sh (about 20 min
# of CPU on the machine named in the section).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
quick="${OSE_QUICK:-0}"
resume="${OSE_RESUME:-0}"
friction="${OSE_FRICTION:-}"
suffix=""; [[ -n "$friction" ]] && suffix="-friction"
if [[ "$quick" == 1 ]]; then out="${1:-build/oedometer-speed-vs-error$suffix-quick}"; else out="${1:-build/oedometer-speed-vs-error$suffix}"; fi
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
[[ -x /usr/bin/time ]] || { echo "oedometer_speed_vs_error.sh: /usr/bin/time is needed (Debian: apt-get install time)" >&2; exit 1; }
mkdir -p "$out"
echo "start $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j1 --target oedometer > "$out/build.log"
bin=build/examples
source bench/lib/machine.sh

source bench/lib/timed_run.sh  # run NAME -- command...

if [[ "$quick" == 1 ]]; then
  gen=(--stones 8 --particles 20); seeds=(1); max=3e6; rate=1e9; rref=5e8; rates=(5e8 1e9 2e9)
else
  gen=(--stones 8 --particles 40); seeds=(1 2); max=1e7; rate=2e8; rref=5e7; rates=(5e7 1e8 2e8 4e8 1e9)
fi
common=(--threads 1 --max-stress "$max" --sample-every 100)
if [[ -n "$friction" ]]; then
  common+=(--friction "$friction")
  # today's default stress rate for the time steps (the frictionless section kept the 200 MPa/s of its day)
  [[ "$quick" == 1 ]] || rate=1e8
fi

for seed in "${seeds[@]}"; do
  agg="$out/agg$seed"
  if [[ ! -s "$agg-compacted.bin" ]]; then
    # the generation (stones, sedimentation, compaction); its short loading is not used
    # (the compaction as it was when the committed results were taken, before the per-body step
    # and the implicit lid became the default)
    "$bin/oedometer" "${gen[@]}" --seed "$seed" --threads 1 --max-stress 2e6 --stress-rate 1e9 --assembly-out "$agg" \
      --compaction-max-time 0.05 --rattler-load-fraction 0 --rigid-body-bound-compaction=false --compaction-piston-implicit=false \
      --out "$out/make$seed" --quiet > "$out/make$seed.log" 2>&1
  fi
  # time step at the default rate; reference guard x 0.1
  for s in guard:0.1 guard:0.25 guard:0.5 guard:0.9 spectral:0.5 spectral:0.7 spectral:0.9; do
    m="${s%%:*}" f="${s##*:}"
    run "s${seed}_dt_${m}_$f" -- "$bin/oedometer" --assembly-in "$agg-compacted.bin" "${common[@]}" --stress-rate "$rate" \
      --dt-fraction "$f" --time-step-method "$m"
  done
done
# loading rate at the default step (guard x 0.5 when the frictionless section ran; spectral x 0.9 since
# 2026-12-13), seed 1; reference the slowest rate
for r in "${rates[@]}"; do
  run "s1_rate_$r" -- "$bin/oedometer" --assembly-in "$out/agg1-compacted.bin" "${common[@]}" --stress-rate "$r"
done

echo "end $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
machine="$cpu ($(nproc --all) cores), $compiler, Release ($flags), commit $(git rev-parse --short HEAD)$(git status --porcelain -- include examples bench | grep -q . && echo ' (with local changes)' || true)"
if [[ "$quick" == 1 ]]; then md="$out/section.md"; : > "$md"; else md=docs/speed-vs-error.md; fi
/usr/bin/python3 bench/oedometer_speed_vs_error_report.py "$out" "$md" "$machine" "$quick" "$rate" "$rref" "${seeds[*]}" "${rates[*]}" "$friction"
echo "wrote $md"
