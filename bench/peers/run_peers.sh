#!/usr/bin/env bash
# Throughput of the bdem "dense settled box" scene in the peer codes LAMMPS and
# LIGGGHTS, on a given packing file (bdem packing v1 format).
#
# Usage: run_peers.sh PACKING_FILE STEPS [THREADS]
#   PACKING_FILE  "# bdem packing v1" file (make_packing.py, or bdem's
#                 build/examples/settle --save-packing FILE)
#   STEPS         timed steps per run (a warm-up run of PEERS_WARMUP steps, not
#                 timed, precedes it in the same process)
#   THREADS       max parallel MPI ranks (default 2): runs with 1 rank and, if
#                 THREADS > 1 and mpirun exists, with THREADS ranks
#                 (mpirun --allow-run-as-root -np THREADS).  Both Debian builds
#                 are MPI-only (no OpenMP styles), OMP_NUM_THREADS=1 is forced.
#
# Environment:
#   PEERS_LOG_DIR   raw logs, inputs, versions  (default /tmp/peers-logs)
#   PEERS_WARMUP    untimed warm-up steps       (default 200)
#   PEERS_REPEAT    repetitions of each run     (default 1)
#   PEERS_CODES     subset of "lammps liggghts" (default both)
#   PEERS_RANKS     explicit list of rank counts, e.g. "2" (default "1 THREADS")
#   PEERS_WAIT_IDLE seconds to wait, before each run, for the machine to be
#                   >= 90 % idle (default 0 = don't wait); the idle share
#                   measured just before the run is reported either way
#   LMP_BIN, LIGGGHTS_BIN  override the binaries (default: found via PATH / dpkg -L)
#
# Output: one line per run on stdout, machine-readable key=value, starting with
#   code=lammps ranks=1 particles=N steps=S loop_seconds=T particle_steps_per_second=X
# followed by extra fields (cpu_share_percent, particle_steps_per_cpu_second,
# idle_before_percent, ke_final, sanity, log, ...).
# "loop_seconds" is the code's own "Loop time of T on P procs for S steps" of the
# timed run (setup and neighbour-list construction before step 0 excluded).
# Exit status: 0 if every run finished and passed the physics sanity checks.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ $# -lt 2 || $# -gt 3 ]]; then
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
  exit 2
fi
packing="$(realpath "$1")"
steps="$2"
threads="${3:-2}"
[[ "$steps" =~ ^[0-9]+$ && "$steps" -gt 0 ]] || { echo "error: STEPS must be a positive integer" >&2; exit 2; }
[[ "$threads" =~ ^[0-9]+$ && "$threads" -gt 0 ]] || { echo "error: THREADS must be a positive integer" >&2; exit 2; }
[[ -r "$packing" ]] || { echo "error: cannot read $packing" >&2; exit 2; }

logdir="${PEERS_LOG_DIR:-/tmp/peers-logs}"
warmup="${PEERS_WARMUP:-200}"
repeat="${PEERS_REPEAT:-1}"
codes="${PEERS_CODES:-lammps liggghts}"
wait_idle="${PEERS_WAIT_IDLE:-0}"
density=2650
mkdir -p "$logdir"
export OMP_NUM_THREADS=1

find_bin() {  # find_bin PACKAGE NAME...
  local pkg="$1"; shift
  local n
  for n in "$@"; do
    if command -v "$n" >/dev/null 2>&1; then command -v "$n"; return 0; fi
  done
  if command -v dpkg >/dev/null 2>&1; then
    for n in "$@"; do
      local p
      p="$(dpkg -L "$pkg" 2>/dev/null | grep -E "/bin/${n}\$" | head -n1 || true)"
      if [[ -n "$p" && -x "$p" ]]; then echo "$p"; return 0; fi
    done
  fi
  return 1
}

lmp_bin="${LMP_BIN:-$(find_bin lammps lmp lmp_serial lmp_mpi || true)}"
lig_bin="${LIGGGHTS_BIN:-$(find_bin liggghts liggghts lmp_auto || true)}"
mpirun_bin="$(command -v mpirun || true)"

# Machine-wide CPU ticks "busy total" (all CPUs, /proc/stat first line).
cpu_ticks() {
  local a; a=($(head -n1 /proc/stat))
  local busy=$(( a[1] + a[2] + a[3] + a[6] + a[7] + a[8] ))
  echo "$busy $(( busy + a[4] + a[5] ))"
}

# CPU idle share (percent) of the whole machine over ~1 s, from /proc/stat.
source "$here/../lib/idle.sh"  # idle_percent

wait_for_idle() {
  local deadline=$(( SECONDS + wait_idle )) idle
  idle="$(idle_percent)"
  while (( idle < 90 && SECONDS < deadline )); do
    sleep 4; idle="$(idle_percent)"
  done
  echo "$idle"
}

# ---- versions -----------------------------------------------------------------
vers="$logdir/versions.txt"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "host cpu: $(lscpu 2>/dev/null | grep 'Model name' | sed 's/Model name: *//' | head -n1)"
  echo "nproc: $(nproc --all) (online: $(getconf _NPROCESSORS_ONLN))"
  echo "kernel: $(uname -r)"
  for p in lammps liggghts openmpi-bin; do
    echo "dpkg $p: $(dpkg-query -W -f='${Version}' "$p" 2>/dev/null || echo 'not installed')"
  done
  [[ -n "$lmp_bin" ]] && echo "lammps binary: $lmp_bin" && "$lmp_bin" -h 2>/dev/null | grep -m1 'Large-scale' | sed 's/^ *//' || true
  [[ -n "$lig_bin" ]] && echo "liggghts binary: $lig_bin" && "$lig_bin" -h 2>/dev/null | grep -m1 'LIGGGHTS' | sed 's/^ *//' || true
  [[ -n "$mpirun_bin" ]] && echo "mpirun: $("$mpirun_bin" --allow-run-as-root --version 2>/dev/null | head -n1)" || echo "mpirun: none"
} > "$vers"
sed 's/^/# /' "$vers"

# ---- data file ------------------------------------------------------------------
tag="$(basename "$packing")"; tag="${tag%.*}"
runid="$(date -u +%Y%m%dT%H%M%SZ)"
data="$logdir/$tag.data"
summary="$(python3 "$here/packing_to_lammps.py" "$packing" "$data" --density "$density")"
echo "# packing $packing: $summary"
kv() { sed -n "s/.*\\b$1=\\([^ ]*\\).*/\\1/p" <<<"$summary"; }
npart="$(kv particles)"; rmin="$(kv radius_min)"; rmax="$(kv radius_max)"; box="$(kv box)"
if [[ "$rmin" != "$rmax" ]]; then
  echo "error: packing is not monodisperse (r in [$rmin, $rmax]); the damping setup assumes one radius" >&2
  exit 2
fi
IFS=, read -r xlo ylo zlo xhi yhi zhi <<<"$box"

ranks_list="1"
if [[ -n "${PEERS_RANKS:-}" ]]; then
  ranks_list="$PEERS_RANKS"
elif (( threads > 1 )); then
  if [[ -n "$mpirun_bin" ]]; then ranks_list="1 $threads"
  else echo "# mpirun not found: only 1-rank runs" >&2; fi
fi

status=0
for code in $codes; do
  case "$code" in
    lammps)   bin="$lmp_bin"; inp="$here/in.lammps" ;;
    liggghts) bin="$lig_bin"; inp="$here/in.liggghts" ;;
    *) echo "error: unknown code '$code'" >&2; exit 2 ;;
  esac
  if [[ -z "$bin" ]]; then
    echo "code=$code status=missing_binary (apt-get install $code)"; status=1; continue
  fi
  for ranks in $ranks_list; do
    if (( ranks > 1 )) && [[ -z "$mpirun_bin" ]]; then
      echo "code=$code ranks=$ranks status=no_mpirun"; status=1; continue
    fi
    for rep in $(seq 1 "$repeat"); do
      log="$logdir/${code}_${tag}_np${ranks}_s${steps}_${runid}_r${rep}.log"
      args=(-nocite -in "$inp" -log "$log" -var data "$data" -var steps "$steps" -var warmup "$warmup"
            -var r "$rmax" -var rho "$density"
            -var xlo "$xlo" -var ylo "$ylo" -var zlo "$zlo" -var xhi "$xhi" -var yhi "$yhi" -var zhi "$zhi")
      if (( ranks > 1 )); then cmd=("$mpirun_bin" --allow-run-as-root -np "$ranks" "$bin" "${args[@]}")
      else cmd=("$bin" "${args[@]}"); fi
      if (( wait_idle > 0 )); then idle="$(wait_for_idle)"; else idle="$(idle_percent)"; fi
      tf="$(mktemp)"
      rc=0
      TIMEFORMAT='%R %U %S'
      read -r busy0 tot0 <<<"$(cpu_ticks)"
      { time "${cmd[@]}" > "$log.screen" 2>&1 ; } 2> "$tf" || rc=$?
      read -r busy1 tot1 <<<"$(cpu_ticks)"
      read -r wall usr sys < "$tf" || true; rm -f "$tf"
      if (( rc != 0 )); then
        echo "code=$code ranks=$ranks particles=$npart steps=$steps status=run_failed rc=$rc log=$log"
        tail -n 5 "$log.screen" | sed 's/^/#   /'
        status=1; continue
      fi
      prc=0
      parsed="$(python3 "$here/parse_log.py" "$log" --box "$box" --radius "$rmax" --particles "$npart" --density "$density")" || prc=$?
      (( prc == 0 )) || status=1
      loop="$(sed -n 's/.*loop_seconds=\([^ ]*\).*/\1/p' <<<"$parsed")"
      rate="$(python3 -c "print('%.4g' % ($npart * $steps / $loop))")"
      share="$(python3 -c "print('%.1f' % (100.0 * ($usr + $sys) / ($wall * $ranks)) if $wall > 0 else 'na')")"
      # CPU used by *other* processes during the run, as a share of the whole
      # machine: > ~5 % means the run was disturbed (shared caches / SMT siblings
      # slow it down even when its own cpu_share is ~100 %).
      others="$(python3 -c "print('%.1f' % max(0.0, 100.0 * ($busy1 - $busy0) / max(1, $tot1 - $tot0) - 100.0 * ($usr + $sys) / ($wall * $(nproc --all))))")"
      # CPU-time based rate, meaningful for 1 rank only: N*S / (loop time x the
      # process's CPU share).  On a machine shared with other load this estimates
      # the uncontended rate (MPI ranks busy-poll, so their CPU share says nothing).
      if (( ranks == 1 )) && [[ "$share" != na ]]; then
        cpurate="$(python3 -c "print('%.4g' % ($npart * $steps / ($loop * $share / 100.0)))")"
      else cpurate=na; fi
      extra="$(sed -E 's/\bloop_seconds=[^ ]* //; s/\bsteps=[^ ]* //' <<<"$parsed")"
      echo "code=$code ranks=$ranks particles=$npart steps=$steps loop_seconds=$loop particle_steps_per_second=$rate" \
           "repeat=$rep warmup=$warmup process_wall_seconds=$wall cpu_share_percent=$share particle_steps_per_cpu_second=$cpurate idle_before_percent=$idle others_load_percent=$others" \
           "$extra log=$log"
    done
  done
done
exit $status
