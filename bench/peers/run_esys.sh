#!/usr/bin/env bash
# ESyS-Particle (Debian package esys-particle) on bdem's bonded uniaxial specimen: one MPI worker
# (the computing process) plus the ESyS master process that drives it.
#
# Usage: bench/peers/run_esys.sh SPECIMEN STEPS
#   SPECIMEN  bonded specimen file written by bench_kernels (BDEM_BENCH_SPECIMEN_OUT; format in
#             specimen_io.py), the state of bdem's test at the start of loading
#   STEPS     timed steps (after ESYS_WARMUP untimed ones, default 100)
# Environment: PEERS_LOG_DIR (default /tmp/peers-logs), ESYS_WARMUP, ESYS_VERLET_DIST (default:
#              bdem's skin, from the specimen file).
#
# Prints one line, key=value, starting with
#   code=esys-particle model=NRotShortBond particles=N ... loop_seconds=T particle_steps_per_second=X
# where loop_seconds is the wall time of the timed steps measured inside the ESyS script
# (setup, particle creation and the warm-up excluded), plus worker_cpu_seconds (CPU time of the
# worker process over the same steps, from /proc), the CPU time of the master, the idle share
# of the machine before the run, and the platen forces and intact bond count at the last step.
# OpenMPI's default progress mode lets the master busy-wait while the worker computes, so the
# run occupies two cores; only the worker computes (see docs/performance.md).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ $# -ne 2 ]]; then
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
  exit 2
fi
specimen="$(realpath "$1")"
steps="$2"
[[ "$steps" =~ ^[0-9]+$ && "$steps" -gt 0 ]] || { echo "error: STEPS must be a positive integer" >&2; exit 2; }
[[ -r "$specimen" ]] || { echo "error: cannot read $specimen" >&2; exit 2; }
command -v esysparticle > /dev/null || { echo "code=esys-particle status=missing_binary (apt-get install esys-particle)"; exit 1; }
logdir="${PEERS_LOG_DIR:-/tmp/peers-logs}"
runid="$(date -u +%Y%m%dT%H%M%SZ)"
run="$logdir/esys_${runid}_$$"
mkdir -p "$run"
export OMP_NUM_THREADS=1

source "$here/../lib/idle.sh"  # idle_percent

idle="$(idle_percent)"
rc=0
# ESyS-Particle 2.3.5 sometimes never returns from sim.exit() after a completed run (master and
# worker keep polling): the result is written before exit, so once it is there the processes get
# ESYS_EXIT_GRACE seconds (default 60) to end and are then stopped (mpirun by its pid).
(cd "$run" && exec env ESYS_SPECIMEN="$specimen" ESYS_STEPS="$steps" ESYS_WARMUP="${ESYS_WARMUP:-100}" \
   ESYS_OUT="$run/result.txt" ESYS_PEERS_DIR="$here" \
   mpirun --allow-run-as-root -np 2 esysparticle "$here/esys_ucs.py" > "$run/screen.log" 2>&1) &
mpi_pid=$!
grace=0
while kill -0 "$mpi_pid" 2> /dev/null; do
  sleep 2
  if [[ -s "$run/result.txt" ]]; then
    grace=$((grace + 2))
    if (( grace > ${ESYS_EXIT_GRACE:-60} )); then
      echo "# esys-particle did not exit after writing its result: stopping mpirun $mpi_pid" >&2
      kill "$mpi_pid" 2> /dev/null || true
      sleep 5
      kill -9 "$mpi_pid" 2> /dev/null || true
      break
    fi
  fi
done
wait "$mpi_pid" 2> /dev/null || rc=$?
[[ -s "$run/result.txt" ]] && rc=0
if (( rc != 0 )) || [[ ! -s "$run/result.txt" ]]; then
  echo "code=esys-particle status=run_failed rc=$rc log=$run/screen.log"
  tail -n 5 "$run/screen.log" | sed 's/^/#   /'
  exit 1
fi
# last-step physics: platen forces (N, z components) and intact breakable bonds
wall="$(tail -n 1 "$run/esys_wall_force.dat" 2>/dev/null || true)"
bonds="$(tail -n 1 "$run/esys_bond_count.dat" 2>/dev/null | awk '{print $NF}' || true)"
read -r -a w <<< "${wall:-na na na na na na}"
# median step time from ESyS's own timing file of the master (rows = steps; the warm-up skipped)
median="$(python3 - "$run/esys_timing_worker0.csv" "$run/esys_timing_worker1.csv" "${ESYS_WARMUP:-100}" "$steps" <<'PY' || echo "median_step_seconds=na"
import csv, statistics, sys
def cols(path, lo, hi):
    rows = list(csv.reader(open(path)))
    head = [h.strip() for h in rows[0]]
    data = []
    for r in rows[1:]:  # the last row may be cut short when ESyS had to be stopped after its run
        try:
            v = [float(x) for x in r]
        except ValueError:
            continue
        if len(v) == len(head):
            data.append(v)
    data = data[lo:hi]
    return {h: [r[k] for r in data] for k, h in enumerate(head)}
lo, n = int(sys.argv[3]), int(sys.argv[4])
m = cols(sys.argv[1], lo, lo + n)
w = cols(sys.argv[2], lo, lo + n)
work = [sum(v) for v in zip(*(w[k] for k in ("ForceCalculation", "UpdateInteractions", "CheckNeighbours", "BoundaryDataExchange") if k in w))]
print("median_step_seconds=%.6g timing_rows=%d worker_median_compute_seconds=%.6g"
      % (statistics.median(m["RunOneStep"]), len(m["RunOneStep"]), statistics.median(work)))
PY
)"
version="$(dpkg-query -W -f='${Version}' esys-particle 2>/dev/null || echo unknown)"
echo "$(cat "$run/result.txt") $median top_force_z=${w[2]:-na} bottom_force_z=${w[5]:-na} intact_breakable_bonds_at_end=${bonds:-na}" \
     "idle_before_percent=$idle version=$version log=$run"
