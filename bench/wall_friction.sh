#!/usr/bin/env bash
# What friction at the walls does (beyond the seed, whose walls are frictionless;
# docs/friction.md, "Friction at the walls"): the same scene with and without it, one thread per
# run, JOBS runs at a time.
#
#   oedometer  the compacted default aggregate (90 stones, seed AGG_SEED) loaded with --friction 0.5
#              between the stones and --wall-friction 0 / 0.25 / 0.5 at the six walls
#              (about 15 min of CPU each)
#   sleeper    the compacted sleeper bed of seed BED_SEED (135 stones) with --friction 0.5, --strain-rate
#              1, --max-strain 0.05 and --wall-friction 0 / 0.5 (box walls, floor, sleeper), then
#              0.5 at the sleeper's faces alone and at the box walls and floor alone (about 12 min
#              each)
#   stones     20 stones of 700 particles (seeds 1-20) between frictionless platens and with
#              --platen-friction 0.5 / 0.2 (about 8 min each)
#
# Usage: bench/wall_friction.sh OUT_DIR [oedometer] [sleeper] [stones]   (default: all three)
#   AGG_SEED  seed of the oedometer aggregate made when AGG is not given (default 1)
#   AGG=FILE  the compacted oedometer aggregate (PREFIX-compacted.bin of `oedometer --seed S
#             --assembly-out PREFIX`); default OUT_DIR/aggS-compacted.bin, made first if missing
#   BED_SEED  seed of the sleeper bed made when BED is not given (default 2)
#   BED=FILE  the compacted sleeper bed (of `sleeper --seed S --assembly-out PREFIX`); default
#             OUT_DIR/bedS-compacted.bin, made first if missing
#   BIN_DIR   where oedometer, sleeper and stone_crushing are (default build/examples, built here)
#   JOBS=N    runs at a time (default 2)
# A run whose OUT_DIR/NAME/summary.json exists is kept. Then:
#   /usr/bin/python3 bench/wall_friction_report.py OUT_DIR   (the tables, markdown)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
[ $# -ge 1 ] || { sed -n '2,25p' "$0" >&2; exit 2; }
out="$1"
shift
parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(oedometer sleeper stones)
jobs="${JOBS:-2}"
agg_seed="${AGG_SEED:-1}"
bed_seed="${BED_SEED:-2}"
[[ "$agg_seed" =~ ^[0-9]+$ && "$bed_seed" =~ ^[0-9]+$ ]] || { echo "wall_friction.sh: AGG_SEED and BED_SEED must be non-negative integers" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "wall_friction.sh: JOBS must be a positive integer, got '$jobs'" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "wall_friction.sh: /usr/bin/time is needed (Debian: apt-get install time)" >&2; exit 1; }
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
mkdir -p "$out"
if [[ -z "${BIN_DIR:-}" ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
  cmake --build build -j2 --target oedometer sleeper stone_crushing > "$out/build.log"
  BIN_DIR=build/examples
fi
resume=0  # queue() keeps the finished runs
source bench/lib/timed_run.sh  # run NAME -- command... (adds --out OUT_DIR/NAME --quiet)
echo "start $(date -u +%FT%TZ) $(uptime) bin_dir=$BIN_DIR" >> "$out/load.txt"

queue() {  # NAME command...: in the background, at most JOBS at a time, unless done
  local name="$1"
  shift
  [ -s "$out/$name/summary.json" ] && return 0
  run "$name" -- "$@" &
  while (( $(jobs -rp | wc -l) >= jobs )); do wait -n || true; done
}

for part in "${parts[@]}"; do
  case "$part" in
    oedometer)
      agg="${AGG:-$out/agg$agg_seed-compacted.bin}"
      if [[ ! -s "$agg" ]]; then
        "$BIN_DIR/oedometer" --seed "$agg_seed" --threads "$jobs" --max-stress 1e6 --linear-to-fraction 1 --assembly-out "$out/agg$agg_seed" \
          --out "$out/make_agg$agg_seed" --quiet > "$out/make_agg$agg_seed.log" 2>&1
      fi
      for w in 0.5 0.25 0; do
        queue "oed_w$w" "$BIN_DIR/oedometer" --assembly-in "$agg" --threads 1 --friction 0.5 --wall-friction "$w" --sample-every 100
      done
      ;;
    sleeper)
      bed="${BED:-$out/bed$bed_seed-compacted.bin}"
      if [[ ! -s "$bed" ]]; then
        "$BIN_DIR/sleeper" --seed "$bed_seed" --threads "$jobs" --max-strain 0.001 --assembly-out "$out/bed$bed_seed" \
          --out "$out/make_bed$bed_seed" --quiet > "$out/make_bed$bed_seed.log" 2>&1
      fi
      for w in 0.5 0; do
        queue "slp_w$w" "$BIN_DIR/sleeper" --assembly-in "$bed" --threads 1 --strain-rate 1 --max-strain 0.05 --friction 0.5 --wall-friction "$w"
      done
      # which walls matter: the sleeper's faces alone, the box walls and floor alone
      queue slp_face0.5 "$BIN_DIR/sleeper" --assembly-in "$bed" --threads 1 --strain-rate 1 --max-strain 0.05 --friction 0.5 \
        --sleeper-friction 0.5
      queue slp_box0.5 "$BIN_DIR/sleeper" --assembly-in "$bed" --threads 1 --strain-rate 1 --max-strain 0.05 --friction 0.5 \
        --wall-friction 0.5 --sleeper-friction 0
      ;;
    stones)
      queue stones_p0 "$BIN_DIR/stone_crushing" --stones 20 --particles 700 --threads 1
      for m in 0.5 0.2; do
        queue "stones_p$m" "$BIN_DIR/stone_crushing" --stones 20 --particles 700 --threads 1 --platen-friction "$m"
      done
      ;;
    *) echo "wall_friction.sh: unknown part '$part' (oedometer, sleeper, stones)" >&2; exit 2 ;;
  esac
done
wait
echo "end $(date -u +%FT%TZ) $(uptime)" >> "$out/load.txt"
echo "done: /usr/bin/python3 bench/wall_friction_report.py $out" >&2
