#!/usr/bin/env bash
# YADE (Debian package yade, JCFpm model) on bdem's bonded uniaxial specimen: one yade process, one
# OpenMP thread (yade -j1), batch mode without GUI.
#
# Usage: bench/peers/run_yade.sh SPECIMEN STEPS
#   SPECIMEN  bonded specimen file written by bench_kernels (BDEM_BENCH_SPECIMEN_OUT; format in
#             specimen_io.py), the state of bdem's test at the start of loading
#   STEPS     timed steps (after YADE_WARMUP untimed ones, default 100)
# Environment: PEERS_LOG_DIR (default /tmp/peers-logs), YADE_WARMUP, YADE_VERLET_DIST (default: half
#              bdem's skin, the same pair reach, see yade_jcfpm_ucs.py), YADE_TARGET_INTERV,
#              YADE_KS_RATIO, YADE_BOND_REST, YADE_DAMPING, YADE_ENGINE_TIMING (yade_jcfpm_ucs.py),
#              YADE_BIN (default yade).
#
# Prints one line, key=value, starting with
#   code=yade model=JCFpm particles=N ... loop_seconds=T particle_steps_per_second=X median_step_seconds=S
# where loop_seconds is the wall time of the timed steps measured inside the yade script (setup,
# interaction creation, the initialisation step and the warm-up excluded) and median_step_seconds
# the median of the per-step wall times, plus the CPU time of the yade process over the same steps,
# the idle share of the machine before the run, and the platen forces (N, force of each platen on
# the specimen, z component) and intact bond counts at the last step.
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
yade_bin="${YADE_BIN:-yade}"
command -v "$yade_bin" > /dev/null || { echo "code=yade status=missing_binary (apt-get install yade)"; exit 1; }
logdir="${PEERS_LOG_DIR:-/tmp/peers-logs}"
runid="$(date -u +%Y%m%dT%H%M%SZ)"
run="$logdir/yade_${runid}_$$"
mkdir -p "$run"
export OMP_NUM_THREADS=1

source "$here/../lib/idle.sh"  # idle_percent

idle="$(idle_percent)"
rc=0
# -n: no GUI, -x: exit when the script ends, -j1: one OpenMP thread
(cd "$run" && exec env YADE_SPECIMEN="$specimen" YADE_STEPS="$steps" YADE_WARMUP="${YADE_WARMUP:-100}" \
   YADE_OUT="$run/result.txt" YADE_PEERS_DIR="$here" \
   "$yade_bin" -n -x -j1 "$here/yade_jcfpm_ucs.py" > "$run/screen.log" 2>&1) || rc=$?
if [[ ! -s "$run/result.txt" ]]; then
  echo "code=yade status=run_failed rc=$rc log=$run/screen.log"
  tail -n 5 "$run/screen.log" | sed 's/^/#   /'
  exit 1
fi
version="$(dpkg-query -W -f='${Version}' yade 2>/dev/null || echo unknown)"
echo "$(cat "$run/result.txt") idle_before_percent=$idle version=$version log=$run"
