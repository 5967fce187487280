#!/usr/bin/env bash
# Regenerates docs/performance-bonded-results.md: the bonded uniaxial test (issue 3) in bdem, in
# ESyS-Particle (NRotShortBond) and in YADE (JCFpm) on the same specimen, one computing core each, in one
# session:
#   1. builds bdem (Release) with rock_test and the benchmarks;
#   2. makes the packing of the specimen once (rock_test --shape cylinder --particles 5730:
#      radius expansion in a 20 x 20 x 40 mm box, about 4,500 spheres inside the cylinder);
#   3. runs the bond benchmarks of bench_kernels (BM_BondKernel, BM_BondedUniaxialStep, 1 and 2
#      threads), which also write the specimen at the start of loading for the peer;
#   4. PERF_REPEAT times, interleaved: bdem's timed loop (BM_BondedUniaxialStep/1, STEPS loading
#      steps), the same with the bond kernel capped at SSE2 (BDEM_SIMD=sse2: the baseline of the
#      AVX2 kernel, same build), ESyS-Particle's (bench/peers/run_esys.sh, STEPS steps after 100 untimed ones)
#      and YADE JCFpm's (bench/peers/run_yade.sh, STEPS steps after 100 untimed ones, one thread);
#   5. writes docs/performance-bonded-results.md (bench/bonded_report.py).
#
# Usage: bench/run_bonded_performance.sh [STEPS]      (default 2000)
# Environment: PERF_DIR (work folder, default build/perf-bonded), PERF_REPEAT (default 3),
#              PERF_SKIP_PEERS=1 to leave the peers (ESyS-Particle and YADE) out, PERF_SKIP_YADE=1 to leave
#              YADE out.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
steps="${1:-2000}"
work="$(realpath -m "${PERF_DIR:-build/perf-bonded}")"
repeat="${PERF_REPEAT:-3}"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
mkdir -p "$work"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBDEM_BUILD_BENCHMARKS=ON > "$work/cmake.log"
cmake --build build -j"$(nproc)" --target rock_test bench_kernels > "$work/build.log"
source bench/lib/machine.sh  # flags, compiler, cpu, idle_percent

packing="$work/rock-cylinder-packing.txt"
if [[ ! -s "$packing" ]]; then
  echo "== packing (once; cached in $packing)"
  build/examples/rock_test --test uniaxial --shape cylinder --particles 5730 --relax-steps 0 --max-steps 1 \
    --save-packing "$packing" --out "$work/packing-run" --quiet
fi

echo "== Google Benchmark: bond kernel and bonded uniaxial step"
BDEM_BENCH_PACKING_DIR="$work" BDEM_BENCH_SPECIMEN_OUT="$work/specimen.txt" BDEM_BENCH_UCS_STEPS="$steps" \
  build/bench/bench_kernels --benchmark_filter='Bond' --benchmark_out="$work/bonded_kernels.json" \
  --benchmark_out_format=json | tee "$work/bonded_kernels.txt"

results="$work/results.txt"
: > "$results"
for r in $(seq 1 "$repeat"); do
  echo "== repetition $r: bdem"
  idle=$(idle_percent)
  BDEM_BENCH_PACKING_DIR="$work" BDEM_BENCH_UCS_STEPS="$steps" build/bench/bench_kernels \
    --benchmark_filter='BondedUniaxialStep/1/' --benchmark_out="$work/bdem-r$r.json" --benchmark_out_format=json > /dev/null
  python3 bench/bonded_report.py --bench-line "$work/bdem-r$r.json" "$idle" | tee -a "$results"
  echo "== repetition $r: bdem with the bond kernel capped at SSE2 (the AVX2 kernel's baseline)"
  idle=$(idle_percent)
  BDEM_SIMD=sse2 BDEM_BENCH_PACKING_DIR="$work" BDEM_BENCH_UCS_STEPS="$steps" build/bench/bench_kernels \
    --benchmark_filter='BondedUniaxialStep/1/' --benchmark_out="$work/bdem-sse2-r$r.json" --benchmark_out_format=json > /dev/null
  python3 bench/bonded_report.py --bench-line "$work/bdem-sse2-r$r.json" "$idle" bdem-sse2 | tee -a "$results"
  if [[ "${PERF_SKIP_PEERS:-0}" != 1 ]]; then
    echo "== repetition $r: ESyS-Particle"
    PEERS_LOG_DIR="$work/peers" bash bench/peers/run_esys.sh "$work/specimen.txt" "$steps" | tee -a "$results" || true
    if [[ "${PERF_SKIP_YADE:-0}" != 1 ]]; then
      echo "== repetition $r: YADE JCFpm"
      PEERS_LOG_DIR="$work/peers" bash bench/peers/run_yade.sh "$work/specimen.txt" "$steps" | tee -a "$results" || true
    fi
  fi
done

python3 bench/bonded_report.py "$results" "$work/bonded_kernels.json" "$cpu" "$compiler" "$flags" > docs/performance-bonded-results.md
echo "wrote docs/performance-bonded-results.md"
