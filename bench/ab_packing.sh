#!/usr/bin/env bash
# A/B wall time of the radius-expansion packing (seed Eq. 1) for two builds of bdem, interleaved
# in one session: base, new, base, new, ... at 1 and 2 threads. Each run packs the rock test's
# specimen (`rock_test --test uniaxial --max-steps 1 --save-packing`, the packing every stone,
# prism and disc starts from) and reports its `packing_wall_seconds`. Prints the median of each
# build, the ratio base / new (the speed-up of new), the machine's idle share before every run,
# and whether the two builds saved byte-identical packings (cmp).
#
# Usage: bench/ab_packing.sh BASE_BUILD_DIR NEW_BUILD_DIR [REPEAT] [rock_test arguments...]
#   e.g. git worktree add /tmp/base HEAD~1 && cmake -S /tmp/base -B /tmp/base/build -DCMAKE_BUILD_TYPE=Release
#        && cmake --build /tmp/base/build --target rock_test, then
#        bench/ab_packing.sh /tmp/base/build build 5 --radius-min 0.5e-3 --radius-max 0.833e-3
#   REPEAT (default 5) runs per build and thread count; the arguments describe the specimen
#   (default: the shipped prism, about 2,200 particles)
#   env: AB_OUT (work folder, default build/ab_packing), AB_THREADS (default "1 2")
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
usage="usage: bench/ab_packing.sh BASE_BUILD_DIR NEW_BUILD_DIR [REPEAT] [rock_test arguments...]"
base="${1:?$usage}"
new="${2:?$usage}"
shift 2
repeat=5
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then repeat="$1"; shift; fi
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "ab_packing.sh: REPEAT = '$repeat'; valid: an integer >= 1" >&2; exit 2; }
out="${AB_OUT:-build/ab_packing}"
threads="${AB_THREADS:-1 2}"
for b in "$base" "$new"; do
  [ -x "$b/examples/rock_test" ] || { echo "ab_packing.sh: no $b/examples/rock_test (build the rock_test target there)" >&2; exit 2; }
done
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
source bench/lib/machine.sh  # cpu, compiler, flags, idle_percent
py=/usr/bin/python3
[ -x "$py" ] || py=python3
mkdir -p "$out"
rows="$out/rows.tsv"
: > "$rows"
for t in $threads; do
  for k in $(seq 1 "$repeat"); do
    for side in base new; do
      b="$base"
      [ "$side" = new ] && b="$new"
      idle="$(idle_percent)"
      d="$out/$side-t$t-$k"
      OMP_NUM_THREADS="$t" "$b/examples/rock_test" --test uniaxial --max-steps 1 --threads "$t" --quiet "$@" \
        --save-packing "$d.txt" --out "$d" > /dev/null
      s="$("$py" -c "import json,sys; print(json.load(open(sys.argv[1]))['packing_wall_seconds'])" "$d/summary.json")"
      printf '%s\t%s\t%s\t%s\n' "$side" "$t" "$s" "$idle" >> "$rows"
      echo "threads $t run $k $side: packing $s s (idle before: $idle %)"
    done
  done
done
same=yes
for t in $threads; do cmp -s "$out/base-t$t-1.txt" "$out/new-t$t-1.txt" || same=no; done
"$py" - "$rows" "$same" <<'PY'
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
print()
print("| threads | base: median packing s | new: median packing s | base / new | idle before runs (%) |")
print("|---|---|---|---|---|")
for t in sorted({r[1] for r in rows}, key=int):
    b = [float(r[2]) for r in rows if r[1] == t and r[0] == "base"]
    n = [float(r[2]) for r in rows if r[1] == t and r[0] == "new"]
    idle = [float(r[3]) for r in rows if r[1] == t]
    print(f"| {t} | {statistics.median(b):.3f} | {statistics.median(n):.3f} | {statistics.median(b) / statistics.median(n):.3f} | {min(idle):.0f}-{max(idle):.0f} |")
print(f"\nsaved packings byte-identical between the builds: {sys.argv[2]}")
PY
