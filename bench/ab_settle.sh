#!/usr/bin/env bash
# A/B throughput of the dense-box scene of docs/performance.md (settle --packing, no damping) for
# two builds of bdem, interleaved on the same packing in one session: base, new, base, new, ...
# at 1 and 2 threads. Prints the median particle-steps/s of each build, the ratio new / base, the
# machine's idle share before every run, and whether the two builds end in byte-identical
# particle states (their saved packings compared with cmp).
#
# Usage: bench/ab_settle.sh BASE_BUILD_DIR NEW_BUILD_DIR PACKING [STEPS] [REPEAT]
#   e.g. git worktree add /tmp/base HEAD~1 && cmake -S /tmp/base -B /tmp/base/build -DCMAKE_BUILD_TYPE=Release
#        && cmake --build /tmp/base/build --target settle, then
#        bench/ab_settle.sh /tmp/base/build build build/perf/packing-10000.txt 5000 5
#   PACKING: a packing file of bdem's settle scene (bench/run_performance.sh makes
#   build/perf/packing-10000.txt; or build/examples/settle ... --save-packing FILE)
#   STEPS (default 5000) timed steps per run, REPEAT (default 5) runs per build and thread count
#   env: AB_OUT (work folder, default build/ab_settle), AB_THREADS (default "1 2")
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
usage="usage: bench/ab_settle.sh BASE_BUILD_DIR NEW_BUILD_DIR PACKING [STEPS] [REPEAT]"
base="${1:?$usage}"
new="${2:?$usage}"
packing="${3:?$usage}"
steps="${4:-5000}"
repeat="${5:-5}"
out="${AB_OUT:-build/ab_settle}"
threads="${AB_THREADS:-1 2}"
for b in "$base" "$new"; do
  [ -x "$b/examples/settle" ] || { echo "ab_settle.sh: no $b/examples/settle (build the settle target there)" >&2; exit 2; }
done
[ -s "$packing" ] || { echo "ab_settle.sh: PACKING '$packing' is missing or empty" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "ab_settle.sh: STEPS = '$steps'; valid: an integer >= 1" >&2; exit 2; }
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "ab_settle.sh: REPEAT = '$repeat'; valid: an integer >= 1" >&2; exit 2; }
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
source bench/lib/machine.sh  # cpu, compiler, flags, idle_percent
mkdir -p "$out"
args=(--radius-min 1e-3 --radius-max 1e-3 --density 2650 --stiffness 1e5 --restitution 0.5 --time-step 1e-6 --skin 0.1
      --damping 0 --packing "$packing" --steps "$steps" --quiet)
rows="$out/rows.tsv"
: > "$rows"
for t in $threads; do
  for k in $(seq 1 "$repeat"); do
    for side in base new; do
      dir="$base"; [ "$side" = new ] && dir="$new"
      idle=$(idle_percent)
      run="$out/$side-t$t-$k"
      "$dir/examples/settle" "${args[@]}" --threads "$t" --out "$run" --save-packing "$run/end.txt" > /dev/null
      python3 - "$run/summary.json" "$side" "$t" "$idle" >> "$rows" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(sys.argv[2], sys.argv[3], s["particle_steps_per_second"], sys.argv[4], sep="\t")
PY
    done
  done
  cmp -s "$out/base-t$t-1/end.txt" "$out/new-t$t-1/end.txt" && same="byte-identical" || same="DIFFERENT"
  echo "$t threads: end states of base and new $same" >> "$out/identity.txt"
done
python3 - "$rows" "$steps" "$repeat" "$packing" <<PY
import statistics, sys
rows = [l.split("\t") for l in open(sys.argv[1]).read().splitlines()]
print(f"| threads | base, median particle-steps/s | new, median | new / base | runs | machine idle before the runs |")
print("|---|---|---|---|---|---|")
for t in sorted({r[1] for r in rows}, key=int):
    b = [float(r[2]) for r in rows if r[0] == "base" and r[1] == t]
    n = [float(r[2]) for r in rows if r[0] == "new" and r[1] == t]
    idle = [int(r[3]) for r in rows if r[1] == t]
    print(f"| {t} | {statistics.median(b):.3g} | {statistics.median(n):.3g} | {statistics.median(n) / statistics.median(b):.3f} | "
          f"{len(b)} + {len(n)}, interleaved | {min(idle)}-{max(idle)} % |")
print()
print(f"{sys.argv[2]} steps per run on {sys.argv[4]}; machine: $cpu, $(nproc) cores; $compiler, flags of build/: $flags; $(date -u '+%Y-%m-%d %H:%M UTC')")
PY
cat "$out/identity.txt"
