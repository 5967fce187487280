#!/usr/bin/env bash
# Speed against error of the spectral time step in the scenes (issue 6): the uniaxial rock test
# on one saved packing and the single-stone crushing test on 3 stones of ~300 particles, at the
# guard's step x 0.9 (the default) and at the spectral step (RockParams::time_step_method =
# spectral, --time-step-method spectral) x 0.5 / 0.7 / 0.9, against the reference runs of
# docs/speed-vs-error.md: 0.1 of the guard's step at the same loading rate (strain rate
# 10 1/s, platen speed 0.2 m/s, the settings of those references); and guard x 0.9 against
# spectral x 0.7 / 0.9 at the default loading rates (20 1/s, 0.1 m/s) against guard x 0.1 at
# those rates. Writes the section
# "Spectral time step" of docs/speed-vs-error.md (between the markers spectral-step:begin/end,
# which bench/speed_vs_error_report.py keeps when it rewrites the document).
#
# The same pinned settings and conventions as bench/speed_vs_error.sh: every run
# single-threaded (--threads 1, OMP_NUM_THREADS=1), cost = CPU time of the process from
# /usr/bin/time (the rock test, packing load included) or of the crushing alone (stone_sweep's
# crushing_cpu_s, the packing excluded); step counts are exact.
#
# Usage: bench/spectral_speed_vs_error.sh [OUT_DIR]     (default build/spectral-speed-vs-error)
#   SSE_QUICK=1   tiny scenes, a check of the pipeline (about a minute); the section goes to
#                 OUT_DIR/section.md, docs/ is not touched
#   SSE_RESUME=1  keep the runs of OUT_DIR that finished and run the rest
# Run it niced on a shared machine: nice -n 10 bench/spectral_speed_vs_error.sh (about 10 min
# of CPU on the machine named in the section).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
quick="${SSE_QUICK:-0}"
resume="${SSE_RESUME:-0}"
if [[ "$quick" == 1 ]]; then out="${1:-build/spectral-speed-vs-error-quick}"; else out="${1:-build/spectral-speed-vs-error}"; fi
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
[[ -x /usr/bin/time ]] || { echo "spectral_speed_vs_error.sh: /usr/bin/time is needed (Debian: apt-get install time)" >&2; exit 1; }
mkdir -p "$out"
echo "start $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j1 --target rock_test stone_sweep > "$out/build.log"
bin=build/examples
source bench/lib/machine.sh

source bench/lib/timed_run.sh  # run NAME -- command...

# ---- uniaxial rock test: the packing of bench/speed_vs_error.sh, strain rate 10 1/s ----
if [[ "$quick" == 1 ]]; then
  rargs=(--width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --packing-rate-radius 0 --relax-steps 1000); rate=40
else
  rargs=(); rate=10
fi
pk="$out/prism.txt"
if [[ ! -s "$pk" ]]; then
  $bin/rock_test --test uniaxial --threads 1 --time-step-method guard "${rargs[@]}" --dt-fraction 0.5 --strain-rate "$rate" --out "$out/make_packing" \
    --save-packing "$pk.tmp" --quiet > /dev/null
  mv "$pk.tmp" "$pk"
fi
for s in guard:0.1 guard:0.9 spectral:0.5 spectral:0.7 spectral:0.9; do
  m="${s%%:*}" f="${s##*:}"
  run "rock_${m}_$f" -- $bin/rock_test --test uniaxial --threads 1 "${rargs[@]}" --load-packing "$pk" --strain-rate "$rate" \
    --dt-fraction "$f" --time-step-method "$m"
done
# the same at the default strain rate (20 1/s; quick: 80), against guard x 0.1 at that rate
for s in guard:0.1 guard:0.9 spectral:0.7 spectral:0.9; do
  m="${s%%:*}" f="${s##*:}"
  run "rockdef_${m}_$f" -- $bin/rock_test --test uniaxial --threads 1 "${rargs[@]}" --load-packing "$pk" \
    --strain-rate "$((2 * rate))" --dt-fraction "$f" --time-step-method "$m"
done

# ---- single-stone crushing: 3 stones of ~300 particles, platen speed 0.2 m/s ----
if [[ "$quick" == 1 ]]; then
  sargs=(--particles 60 --stones 1 --relax-steps 300); speed=0.5
else
  sargs=(--particles 300 --stones 3); speed=0.2
fi
run stone -- $bin/stone_sweep "${sargs[@]}" \
  --settings 0.1:$speed:guard,0.9:$speed:guard,0.5:$speed:spectral,0.7:$speed:spectral,0.9:$speed:spectral
# the same stones at the default platen speed (0.1 m/s; quick: 0.25), against guard x 0.1 at that speed
dspeed=$([[ "$quick" == 1 ]] && echo 0.25 || echo 0.1)
run stone_defaults -- $bin/stone_sweep "${sargs[@]}" \
  --settings 0.1:$dspeed:guard,0.9:$dspeed:guard,0.7:$dspeed:spectral,0.9:$dspeed:spectral

echo "end $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
machine="$cpu ($(nproc --all) cores), $compiler, Release ($flags), commit $(git rev-parse --short HEAD)$(git status --porcelain -- include examples bench | grep -q . && echo ' (with local changes)' || true)"
if [[ "$quick" == 1 ]]; then md="$out/section.md"; : > "$md"; else md=docs/speed-vs-error.md; fi
/usr/bin/python3 bench/spectral_speed_vs_error_report.py "$out" "$md" "$machine" "$quick"
echo "wrote $md"
