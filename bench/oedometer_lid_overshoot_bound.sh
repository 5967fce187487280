#!/usr/bin/env bash
# The lid's overshoot bound of the oedometer's loading (--lid-overshoot-fraction f: the lid speed
# is limited to f sigma* A / sqrt(K_ref M), StressPiston "Overshoot bound") on the two 8-stone
# aggregates of bench/oedometer_speed_vs_error.sh (its OUT_DIR/agg{1,2}-compacted.bin; its
# generation step makes them), loaded to 10 MPa at 200 MPa/s with the default step, for f = none,
# 1, 0.3, 0.1, 0.03, the ramp on its clock. Reports the overshoot of the instantaneous lid stress
# and of the filtered one (--stress-filter-time, default 0.1 ms: a load cell's low-pass), the
# collapse onset and the lag. Prints a markdown table for docs/oedometer.md ("Known problems").
# Usage: bench/oedometer_lid_overshoot_bound.sh [AGG_DIR] [OUT_DIR]   (about 2 min of CPU)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
agg="${1:-build/oedometer-speed-vs-error}"
out="${2:-build/oedometer-lid-overshoot-bound}"
bin=build/examples/oedometer
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
fractions=(0 1 0.3 0.1 0.03)
for seed in 1 2; do
  [ -s "$agg/agg$seed-compacted.bin" ] || { echo "no $agg/agg$seed-compacted.bin (bench/oedometer_speed_vs_error.sh makes it)" >&2; exit 2; }
  for f in "${fractions[@]}"; do
    d="$out/s${seed}_f$f"
    # pinned: the stress rate and hold damping of the committed results (the defaults are 1e8 Pa/s and 500/s since 2026-12-22)
    [ -s "$d/summary.json" ] || "$bin" --assembly-in "$agg/agg$seed-compacted.bin" --threads 1 --max-stress 1e7 --stress-rate 2e8 --relax-damping-rate 2000 \
      --sample-every 20 --lid-overshoot-fraction "$f" --out "$d" --quiet
  done
done
/usr/bin/python3 - "$out" "${fractions[@]}" <<'PY'
import json, sys
out, fractions = sys.argv[1], sys.argv[2:]
print("| aggregate | lid overshoot bound f | largest lid speed (m/s) | largest overshoot / target, instantaneous | "
      "the same, filtered 0.1 ms | collapse onset (target, MPa) | max lag / target before the collapse | lag at the end | "
      "broken bonds | loading steps | stopped by |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for seed in (1, 2):
    for f in fractions:
        j = json.load(open(f"{out}/s{seed}_f{f}/summary.json"))
        onset = j["collapse_target_stress_pa"] / 1e6 if j["collapse_detected"] else None
        print(f"| seed {seed} | {'none' if float(f) == 0 else f} | {j['max_wall_speed_m_per_s']:.3g} | "
              f"{j['max_overshoot_fraction']:.2f} | {j['max_overshoot_fraction_filtered']:.3f} | "
              f"{'none' if onset is None else f'{onset:.2f}'} | {j['max_lag_fraction_before_collapse']:.2f} | "
              f"{j['final_lag_fraction']:.2f} | {j['broken_bonds_total']} | {j['loading_steps']} | {j['stopped_by']} |")
PY
echo
echo "machine: $cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
