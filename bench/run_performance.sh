#!/usr/bin/env bash
# Regenerates the measurements behind docs/performance.md, all in one session on this machine:
#   1. builds bdem (Release) with the benchmarks;
#   2. makes the dense-box packings: a settled random packing from bdem's own settle scene
#      (monodisperse r = 1 mm, poured and settled under gravity) and, for comparison, the
#      touching FCC crystal of bench/peers/make_packing.py;
#   3. runs the same scene on the same packing in bdem (settle --packing, 1 and 2 threads),
#      LAMMPS and LIGGGHTS (bench/peers/run_peers.sh, 1 and 2 MPI ranks);
#   4. runs the Google Benchmark kernels (bench_kernels) on the settled packings;
#   5. writes docs/performance-results.md (tables with the machine, compiler and flags).
#
# Usage: bench/run_performance.sh [STEPS]        (default 15000 timed steps per scene run)
# Environment: PERF_DIR (work folder, default build/perf), PERF_SIZES (default "10000 100000"),
#              PERF_SKIP_PEERS=1 to leave the peer codes out, PERF_SETTLE_TIME (s simulated to
#              settle each packing, default 0.12).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
steps="${1:-15000}"
work="${PERF_DIR:-build/perf}"
sizes="${PERF_SIZES:-10000 100000}"
settle_time="${PERF_SETTLE_TIME:-0.12}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
mkdir -p "$work"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBDEM_BUILD_BENCHMARKS=ON > "$work/cmake.log"
cmake --build build -j"$(nproc)" --target settle bench_kernels > "$work/build.log"
source bench/lib/machine.sh  # flags, compiler, cpu, idle_percent

results="$work/results.txt"
: > "$results"
scene_args=(--radius-min 1e-3 --radius-max 1e-3 --density 2650 --stiffness 1e5 --restitution 0.5 --time-step 1e-6 --skin 0.1)

for n in $sizes; do
  settled="$work/packing-$n.txt"
  if [[ ! -s "$settled" ]]; then
    echo "== settling $n particles (once; cached in $settled)"
    build/examples/settle "${scene_args[@]}" --particles "$n" --lattice-spacing 1.02 --max-time "$settle_time" \
      --out "$work/settle-$n" --save-packing "$settled" --quiet
  fi
  fcc="$work/fcc-$n.txt"
  [[ -s "$fcc" ]] || python3 bench/peers/make_packing.py "$n" "$fcc" > /dev/null
  for kind in settled fcc; do
    pk="$work/packing-$n.txt"; [[ $kind == fcc ]] && pk="$fcc"
    for t in 1 2; do
      out="$work/run-$kind-$n-t$t"
      idle=$(idle_percent)
      build/examples/settle "${scene_args[@]}" --damping 0 --packing "$pk" --steps "$steps" --threads "$t" --out "$out" --quiet
      python3 - "$out/summary.json" "$kind" "$n" "$t" "$idle" >> "$results" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"code=bdem packing={sys.argv[2]} particles={sys.argv[3]} ranks={sys.argv[4]} steps={s['steps']} "
      f"loop_seconds={s['wall_seconds']:.3f} particle_steps_per_second={s['particle_steps_per_second']:.4g} "
      f"mean_coordination={s['mean_coordination']:.3f} idle_before_percent={sys.argv[5]}")
PY
    done
    if [[ "${PERF_SKIP_PEERS:-0}" != 1 ]]; then
      PEERS_LOG_DIR="$work/peers" bash bench/peers/run_peers.sh "$pk" "$steps" 2 | sed "s/^code=/packing=$kind code=/" >> "$results" || true
    fi
  done
done

echo "== Google Benchmark kernels"
BDEM_BENCH_PACKING_DIR="$work" build/bench/bench_kernels --benchmark_format=console \
  --benchmark_out="$work/bench_kernels.json" --benchmark_out_format=json | tee "$work/bench_kernels.txt"

python3 bench/perf_report.py "$results" "$work/bench_kernels.json" "$cpu" "$compiler" "$flags" > docs/performance-results.md
echo "wrote docs/performance-results.md"
