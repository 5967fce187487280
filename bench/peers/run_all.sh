#!/usr/bin/env bash
# One script for the whole peer comparison:
#   1. installs the Debian packages lammps, liggghts, openmpi-bin if a binary is
#      missing (root + apt-get only; otherwise it tells you what to install);
#   2. a gravity / wall sanity "drop test" on a small gapped packing (both codes):
#      the top particles must free-fall along -z (max speed = g t) while every
#      particle stays inside the box;
#   3. makes the benchmark packings (make_packing.py, FCC, touching) unless
#      PACKING files are given, and runs run_peers.sh on each.
#
# Usage: run_all.sh [PACKING_FILE:STEPS ...]
#   default: generated 20000-particle packing with 15000 steps and 100000 with
#   3000 steps (both 3e8 particle-steps, ~30-60 s per run on this machine).
# Environment: THREADS (max MPI ranks, default 2), and everything run_peers.sh
# reads (PEERS_LOG_DIR default /tmp/peers-logs, PEERS_REPEAT, PEERS_WAIT_IDLE,
# PEERS_WARMUP, PEERS_CODES).
# Result lines (code=... ) are appended to $PEERS_LOG_DIR/results.txt.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
logdir="${PEERS_LOG_DIR:-/tmp/peers-logs}"
export PEERS_LOG_DIR="$logdir"
threads="${THREADS:-2}"
mkdir -p "$logdir"

# ---- 1. packages ------------------------------------------------------------------
need=()
command -v lmp >/dev/null 2>&1 || command -v lmp_serial >/dev/null 2>&1 || command -v lmp_mpi >/dev/null 2>&1 || need+=(lammps)
command -v liggghts >/dev/null 2>&1 || command -v lmp_auto >/dev/null 2>&1 || need+=(liggghts)
command -v mpirun >/dev/null 2>&1 || need+=(openmpi-bin)
if (( ${#need[@]} )); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
    echo "# installing ${need[*]} (apt-get)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y "${need[@]}" > "$logdir/apt-install.log" 2>&1 || {
      apt-get update > "$logdir/apt-update.log" 2>&1
      DEBIAN_FRONTEND=noninteractive apt-get install -y "${need[@]}" > "$logdir/apt-install.log" 2>&1
    }
  else
    echo "error: missing ${need[*]}: sudo apt-get install ${need[*]}" >&2
    exit 2
  fi
fi

# ---- 2. drop test ---------------------------------------------------------------
drop="$logdir/drop"
mkdir -p "$drop"
python3 "$here/make_packing.py" 2000 "$drop/drop_sc_gap.txt" --lattice sc --gap 0.02 --jitter 0.005 >/dev/null
# 2000 warm-up + 6000 steps = 8 ms: the top layer (12 layers x 40 um of gaps to
# close) is still in free fall, so vmax must equal g t = 9.81 * 0.008 = 0.07848 m/s.
drop_out="$(PEERS_LOG_DIR="$drop" PEERS_WARMUP=2000 PEERS_REPEAT=1 PEERS_WAIT_IDLE=0 \
            "$here/run_peers.sh" "$drop/drop_sc_gap.txt" 6000 1 | grep '^code=' || true)"
drop_ok=1
while read -r line; do
  [[ -z "$line" ]] && continue
  code="$(sed -n 's/^code=\([^ ]*\).*/\1/p' <<<"$line")"
  vmax="$(sed -n 's/.*vmax_final=\([^ ]*\).*/\1/p' <<<"$line")"
  san="$(sed -n 's/.*\bsanity=\([^ ]*\).*/\1/p' <<<"$line")"
  ok="$(python3 -c "print(int(abs(float('${vmax:-nan}') / (9.81 * 0.008) - 1.0) < 0.005 and '$san' == 'ok'))")"
  echo "drop_test code=$code vmax_final=$vmax expected=0.07848 sanity=$san pass=$ok"
  (( ok == 1 )) || drop_ok=0
done <<<"$drop_out"
[[ -n "$drop_out" ]] || drop_ok=0
(( drop_ok == 1 )) || { echo "error: drop test failed (see $drop)" >&2; exit 1; }

# ---- 3. benchmarks ---------------------------------------------------------------
cases=("$@")
if (( ${#cases[@]} == 0 )); then
  for spec in 20000:15000 100000:3000; do
    n="${spec%%:*}"; s="${spec##*:}"
    p="$logdir/fcc_${n}.txt"
    python3 "$here/make_packing.py" "$n" "$p"
    cases+=("$p:$s")
  done
fi
status=0
for c in "${cases[@]}"; do
  p="${c%:*}"; s="${c##*:}"
  "$here/run_peers.sh" "$p" "$s" "$threads" | tee -a "$logdir/results.txt" || status=1
done
echo "# results appended to $logdir/results.txt; raw logs in $logdir"
exit $status
