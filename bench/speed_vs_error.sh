#!/usr/bin/env bash
# Speed against error for every scene that exists (issue 6): sweeps the knobs that trade
# accuracy for speed, measures the scene's headline number, its error against the most accurate
# setting and the cost, and writes docs/speed-vs-error.md with one plot per scene in
# docs/figures/. The one entry point that regenerates the whole document.
#
#   two-sphere collision (examples/collision.cpp): time step 0.02-0.9 of the pair's critical
#     step, double and float at e = 0.5, double at e = 0.2, 0.9 and 1; against the exact
#     restitution and contact duration of the law
#   settling box (examples/settle.cpp, 1000 spheres): time step, Verlet skin, float vs double,
#     and two more seeds at the default (the scatter of a chaotic packing)
#   single-stone crushing (examples/stone_sweep.cpp = stone_crushing's test on 3 stones of
#     ~300 particles, each packed once): time step and platen speed
#   uniaxial rock test (examples/rock_test.cpp, one saved packing of 2,157 particles): time
#     step, strain rate, Verlet skin
#
# Every run is single-threaded (--threads 1, OMP_NUM_THREADS=1); its wall and CPU time are
# recorded with /usr/bin/time (CPU time is the cost axis: the machine is shared).
#
# Usage: bench/speed_vs_error.sh [OUT_DIR]        (default build/speed-vs-error)
#   SVE_QUICK=1   a quick check of the whole pipeline (tiny scenes, about a minute); the
#                 document and figures go to OUT_DIR (default build/speed-vs-error-quick),
#                 docs/ is not touched
#   SVE_RESUME=1  keep the runs of OUT_DIR that finished (a time.txt exists) and run the rest
# Run it niced on a shared machine: nice -n 10 bench/speed_vs_error.sh (about 30 min on one
# core of the machine named in the document).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
quick="${SVE_QUICK:-0}"
resume="${SVE_RESUME:-0}"
if [[ "$quick" == 1 ]]; then out="${1:-build/speed-vs-error-quick}"; else out="${1:-build/speed-vs-error}"; fi
jobs="$(nproc --all)"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
[[ -x /usr/bin/time ]] || { echo "speed_vs_error.sh: /usr/bin/time is needed (Debian: apt-get install time)" >&2; exit 1; }
mkdir -p "$out"
: > "$out/manifest.txt"
echo "start $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
cmake --build build -j"$jobs" --target collision settle rock_test stone_sweep > "$out/build.log"
bin=build/examples

# run SCENE SWEEP VALUE REF NAME -- command...: runs the command with OUT=$out/NAME, records
# /usr/bin/time's "wall user sys" in $out/NAME/time.txt and a manifest line.
run() {
  local scene="$1" sweep="$2" value="$3" ref="$4" name="$5"
  shift 6
  local dir="$out/$name"
  echo "$scene $sweep $value $ref $name" >> "$out/manifest.txt"
  if [[ "$resume" == 1 && -s "$dir/time.txt" ]]; then return 0; fi
  mkdir -p "$dir"
  echo "== $scene / $sweep = $value" >&2
  local rc=0
  /usr/bin/time -f "%e %U %S" -o "$dir/time.txt.tmp" "$@" --out "$dir" --quiet > "$dir/stdout.txt" 2> "$dir/stderr.txt" || rc=$?
  # a run that fails (e.g. an unstable time step) is reported as such, not fatal to the sweep
  echo "$rc" > "$dir/rc.txt"
  [[ "$rc" == 0 ]] || { echo "   failed with exit status $rc: $(tail -1 "$dir/stderr.txt")" >&2; rm -f "$dir/summary.json"; }
  tail -1 "$dir/time.txt.tmp" > "$dir/time.txt"
  rm -f "$dir/time.txt.tmp"
}

# ---- two-sphere collision ----
if [[ "$quick" == 1 ]]; then cfr="0.05 0.5 0.9"; crep=2; else cfr="0.02 0.05 0.1 0.2 0.3 0.5 0.7 0.9"; crep=40; fi
for sc in double float; do
  for f in $cfr; do
    ref=0; [[ "$f" == "${cfr%% *}" ]] && ref=1
    run collision "dt_$sc" "$f" "$ref" "collision_${sc}_dt_$f" -- $bin/collision --scalar "$sc" --dt-fraction "$f" --repeat "$crep"
  done
done
for e in 0.2 0.9 1; do
  for f in $cfr; do
    ref=0; [[ "$f" == "${cfr%% *}" ]] && ref=1
    run collision "dt_e$e" "$f" "$ref" "collision_e${e}_dt_$f" -- $bin/collision --restitution "$e" --dt-fraction "$f" --repeat "$crep"
  done
done

# ---- settling box ----
if [[ "$quick" == 1 ]]; then
  sargs=(--particles 200); sdt="0.25 0.5 0.9"; sskin="0.05 0.1 0.4"; sseeds="2"
else
  sargs=(--particles 1000); sdt="0.1 0.25 0.5 0.75 0.9"; sskin="0.02 0.05 0.1 0.2 0.4"; sseeds="2 3"
fi
for f in $sdt; do
  ref=0; [[ "$f" == "${sdt%% *}" ]] && ref=1
  run settle dt "$f" "$ref" "settle_dt_$f" -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction "$f"
done
for s in $sskin; do
  ref=0; [[ "$s" == 0.1 ]] && ref=1
  run settle skin "$s" "$ref" "settle_skin_$s" -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction 0.5 --skin "$s"
done
run settle scalar double 1 settle_scalar_double -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction 0.5 --scalar double
run settle scalar float 0 settle_scalar_float -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction 0.5 --scalar float
run settle seed 1 1 settle_seed_1 -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction 0.5 --seed 1
for sd in $sseeds; do
  run settle seed "$sd" 0 "settle_seed_$sd" -- $bin/settle "${sargs[@]}" --threads 1 --dt-fraction 0.5 --seed "$sd"
done

# ---- single-stone crushing ----
if [[ "$quick" == 1 ]]; then
  run stone sweep all 1 stone -- $bin/stone_sweep --particles 60 --stones 1 --relax-steps 300 \
    --settings 0.25:0.5,0.5:0.5,0.9:0.5,0.5:0.25,0.5:1.0
else
  run stone sweep all 1 stone -- $bin/stone_sweep --particles 300 --stones 3 \
    --settings 0.1:0.2,0.25:0.2,0.5:0.2,0.75:0.2,0.9:0.2,0.5:0.05,0.5:0.1,0.5:0.4
fi

# ---- uniaxial rock test ----
if [[ "$quick" == 1 ]]; then
  rargs=(--width 0.008 --radius-min 0.6e-3 --radius-max 1.0e-3 --packing-rate-radius 0 --relax-steps 1000)
  rdt="0.25 0.5 0.9"; rrate="20 40 80"; rskin="0.2 0.4 0.8"; rdef_rate=40
else
  rargs=(); rdt="0.1 0.25 0.5 0.75 0.9"; rrate="2.5 5 10 20 40"; rskin="0.1 0.2 0.4 0.8 1.6"; rdef_rate=10
fi
pk="$out/prism.txt"
if [[ ! -s "$pk" ]]; then
  $bin/rock_test --test uniaxial --threads 1 --time-step-method guard "${rargs[@]}" --dt-fraction 0.5 --strain-rate "$rdef_rate" --out "$out/make_packing" \
    --save-packing "$pk.tmp" --quiet > /dev/null
  mv "$pk.tmp" "$pk"
fi
for f in $rdt; do
  ref=0; [[ "$f" == "${rdt%% *}" ]] && ref=1
  run rock dt "$f" "$ref" "rock_dt_$f" -- $bin/rock_test --test uniaxial --threads 1 --time-step-method guard "${rargs[@]}" --load-packing "$pk" \
    --strain-rate "$rdef_rate" --dt-fraction "$f"
done
for r in $rrate; do
  ref=0; [[ "$r" == "${rrate%% *}" ]] && ref=1
  run rock rate "$r" "$ref" "rock_rate_$r" -- $bin/rock_test --test uniaxial --threads 1 --time-step-method guard "${rargs[@]}" --load-packing "$pk" \
    --dt-fraction 0.5 --strain-rate "$r"
done
for s in $rskin; do
  ref=0; [[ "$s" == 0.4 ]] && ref=1
  run rock skin "$s" "$ref" "rock_skin_$s" -- $bin/rock_test --test uniaxial --threads 1 --time-step-method guard "${rargs[@]}" --load-packing "$pk" \
    --dt-fraction 0.5 --strain-rate "$rdef_rate" --skin "$s"
done

echo "end $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
if [[ "$quick" == 1 ]]; then md="$out/speed-vs-error.md"; figs="$out/figures"; else md=docs/speed-vs-error.md; figs=docs/figures; fi
mkdir -p "$figs"
/usr/bin/python3 bench/speed_vs_error_report.py "$out" "$md" "$figs" "$quick"
echo "wrote $md and $figs/speed_vs_error_*.png"
