#!/usr/bin/env bash
# The damping of the bonded reload and hold (--relax-damping-rate, 1/s) against the number of
# hold steps to rest: one compacted aggregate held at sigma_c (0.25 MPa) at each damping of ETAS,
# then a short ramp to 0.6 MPa (--max-stress 6e5 --hold-time-ratio 0; the ramp only ends the run).
# The table of docs/oedometer.md "Damping of the hold" (full 90-stone aggregate of seed 3).
#
# Usage: bench/oedometer_hold_damping.sh AGG_FILE [OUT_DIR]
#   AGG_FILE  a compacted aggregate, `oedometer --assembly-out PREFIX` writes PREFIX-compacted.bin
#             (the full default case: ~6 min per damping on one core; the 8-stone aggregates of
#             bench/oedometer_speed_vs_error.sh, OUT_DIR/agg1-compacted.bin: seconds)
#   env: ETAS ("2000 1000 500 250 100"), JOBS (1: runs one after the other, so the wall times are
#        comparable; 2: two at a time on two cores, faster, wall times not comparable)
# Prints a markdown table (steps, state at the end of the hold, wall time of the hold).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
agg="${1:?usage: bench/oedometer_hold_damping.sh AGG_FILE [OUT_DIR]}"
out="${2:-build/oedometer-hold-damping}"
bin=build/examples/oedometer
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
[ -s "$agg" ] || { echo "no aggregate file $agg (oedometer --assembly-out PREFIX writes PREFIX-compacted.bin)" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
etas=(${ETAS:-2000 1000 500 250 100})
jobs="${JOBS:-1}"
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "JOBS = '$jobs': valid: a positive integer (runs at a time)" >&2; exit 2; }
[ "${#etas[@]}" -gt 0 ] || { echo "ETAS is empty: valid: one or more damping rates in 1/s" >&2; exit 2; }
idle=$(idle_percent)
running=0
for eta in "${etas[@]}"; do
  d="$out/eta_$eta"
  [ -s "$d/summary.json" ] && continue
  "$bin" --assembly-in "$agg" --relax-damping-rate "$eta" --max-stress 6e5 --linear-to-fraction 1 \
    --hold-time-ratio 0 --threads 1 --out "$d" --quiet > "$out/eta_$eta.log" 2>&1 &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait
/usr/bin/python3 - "$out" "${etas[@]}" <<'PY'
import json, sys
out, etas = sys.argv[1], sys.argv[2:]
rows = [(e, json.load(open(f"{out}/eta_{e}/summary.json"))) for e in etas]
def row(name, f):
    print(f"| {name} | " + " | ".join(f(j) for _, j in rows) + " |")
print("| `relax_damping_rate` (1/s) | " + " | ".join(e for e, _ in rows) + " |")
print("|---|" + "---|" * len(rows))
row("hold steps (at rest?)", lambda j: f"{j['relax_steps']:,} ({'at rest' if j['relax_at_rest'] else 'NOT at rest'})")
row("lid stress at the end of the hold", lambda j: f"{j['stress_after_relaxation_pa'] / 1e3:.2f} kPa")
row("lid speed at the end", lambda j: f"{abs(j['lid_velocity_after_relaxation_m_per_s']) * 1e3:.2f} mm/s")
row("bonds broken in the hold", lambda j: str(j["broken_bonds_relaxation"]))
row("wall of conversion, reload and hold (`relax_wall_seconds`)",
    lambda j: f"{j['relax_wall_seconds']:.0f} s" if "relax_wall_seconds" in j else "n/a")
PY
echo
echo "machine: $cpu, $(nproc --all) cores, ${idle} % idle at the start; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); $jobs run(s) at a time, 1 thread each; aggregate $agg"
