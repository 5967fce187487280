#!/usr/bin/env bash
# The lid speed limit of the oedometer's loading (--max-wall-speed, m/s; 0 = none) and a target
# that waits for the sample (--wait-lag-fraction) against the overshoot after slips and the
# collapse: the two 8-stone aggregates of bench/oedometer_speed_vs_error.sh (its
# OUT_DIR/agg{1,2}-compacted.bin; its generation step makes them) loaded to 10 MPa at 200 MPa/s
# with the default step, at limits none, 1, 0.3, 0.1, 0.03 m/s with the ramp on its clock, and at
# none, 1, 0.3, 0.1 m/s with a target that waits while the stress lags it by more than 10 %.
# Prints a markdown table for docs/oedometer.md ("Known problems").
# Usage: bench/oedometer_lid_speed_limit.sh [AGG_DIR] [OUT_DIR]   (about 4 min of CPU)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
agg="${1:-build/oedometer-speed-vs-error}"
out="${2:-build/oedometer-lid-speed-limit}"
bin=build/examples/oedometer
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
cases=(0:0 1:0 0.3:0 0.1:0 0.03:0 0:0.1 1:0.1 0.3:0.1 0.1:0.1)  # speed limit (m/s) : wait lag fraction
for seed in 1 2; do
  [ -s "$agg/agg$seed-compacted.bin" ] || { echo "no $agg/agg$seed-compacted.bin (bench/oedometer_speed_vs_error.sh makes it)" >&2; exit 2; }
  for c in "${cases[@]}"; do
    v="${c%%:*}" w="${c##*:}"
    d="$out/s${seed}_v${v}_w$w"
    # pinned: the stress rate and hold damping of the committed results (the defaults are 1e8 Pa/s and 500/s since 2026-12-22)
    [ -s "$d/summary.json" ] || "$bin" --assembly-in "$agg/agg$seed-compacted.bin" --threads 1 --max-stress 1e7 --stress-rate 2e8 --relax-damping-rate 2000 \
      --sample-every 100 --max-wall-speed "$v" --wait-lag-fraction "$w" --out "$d" --quiet
  done
done
/usr/bin/python3 - "$out" "${cases[@]}" <<'PY'
import json, sys
out, cases = sys.argv[1], sys.argv[2:]
print("| aggregate | lid speed limit (m/s) | target waits at lag | largest lid speed (m/s) | largest measured stress (MPa) | "
      "strain there | largest overshoot / target | collapse onset (target, MPa) | max lag / target before the collapse | "
      "lag at the end | target waited (ms) | broken bonds | loading steps | stopped by |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for seed in (1, 2):
    for c in cases:
        v, w = c.split(":")
        j = json.load(open(f"{out}/s{seed}_v{v}_w{w}/summary.json"))
        onset = j["collapse_target_stress_pa"] / 1e6 if j["collapse_detected"] else None
        print(f"| seed {seed} | {'none' if float(v) == 0 else v} | {'never' if float(w) == 0 else w} | "
              f"{j['max_wall_speed_m_per_s']:.3g} | {j['max_measured_stress_pa'] / 1e6:.2f} | {j['strain_at_max_stress']:.3f} | "
              f"{j['max_overshoot_fraction']:.2f} | {'none' if onset is None else f'{onset:.2f}'} | "
              f"{j['max_lag_fraction_before_collapse']:.2f} | {j['final_lag_fraction']:.2f} | {1e3 * j['target_wait_s']:.1f} | "
              f"{j['broken_bonds_total']} | {j['loading_steps']} | {j['stopped_by']} |")
PY
echo
echo "machine: $cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
