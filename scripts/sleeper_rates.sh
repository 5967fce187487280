#!/usr/bin/env bash
# The sleeper indentation of one compacted bed at several strain rates (speed against error of
# the loading rate; docs/sleeper.md). Every run starts from the same bed (--assembly-in), so only
# the rate differs; writes OUT/rates.tsv (one row per rate: first peak, largest and final stress,
# broken bonds, share of the breaks under the sleeper, kinetic / work, loading steps, wall time)
# and OUT/sleeper_rates.png (the curves overlaid, scripts/plot_sleeper.py).
#
#   scripts/sleeper_rates.sh BED OUT [RATES] [THREADS]
#     BED      a compacted bed: sleeper --assembly-out PREFIX writes PREFIX-compacted.bin
#     RATES    strain rates in 1/s, space-separated (default "1 0.5 0.25")
#     THREADS  per run (default 2); the runs go one after the other
#   SR_EXTRA="--max-strain 0.05"   more flags for every run
#   SR_BIN=PATH                    the sleeper program (default build/examples/sleeper; a copy
#                                  keeps a long study safe from rebuilds)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bed="${1:?usage: scripts/sleeper_rates.sh BED OUT [RATES] [THREADS]}"
out="${2:?usage: scripts/sleeper_rates.sh BED OUT [RATES] [THREADS]}"
rates="${3:-1 0.5 0.25}"
threads="${4:-2}"
[[ -f "$bed" ]] || { echo "sleeper_rates.sh: no bed file '$bed'" >&2; exit 2; }
bin="${SR_BIN:-build/examples/sleeper}"
[[ -x "$bin" ]] || { echo "sleeper_rates.sh: build $bin first (cmake --build build --target sleeper)" >&2; exit 2; }
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE
dirs=()
labels=()
for r in $rates; do
  d="$out/rate_$r"
  if [[ ! -f "$d/summary.json" ]]; then
    # shellcheck disable=SC2086
    "$bin" --assembly-in "$bed" --strain-rate "$r" --threads "$threads" --out "$d" --quiet ${SR_EXTRA:-} > "$d.log" 2>&1 ||
      { echo "sleeper_rates.sh: the run at $r 1/s failed (log: $d.log)" >&2; exit 1; }
  fi
  dirs+=("$d")
  labels+=(--label "$r 1/s")
done
keys="param_strain_rate_per_s,sleeper_speed_m_per_s,first_peak_stress_pa,first_peak_strain,max_stress_pa,strain_at_max_stress"
keys+=",final_stress_pa,broken_bonds_loading,breaks_under_sleeper_fraction,compressive_failure_fraction,stones_intact_fraction"
keys+=",kinetic_to_work_max,max_sleeper_overlap_over_radius,loading_steps,bonded_wall_seconds,threads,version"
/usr/bin/python3 scripts/sleeper_summary_table.py "$out/rates.tsv" "$keys" "${dirs[@]}"
/usr/bin/python3 scripts/plot_sleeper.py "${dirs[@]}" "${labels[@]}" --out "$out/sleeper_rates.png" \
  --title "sleeper: one bed at strain rates $rates 1/s" --note "$(lscpu | sed -n 's/^Model name: *//p' | head -1), $threads threads, $(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' build/CMakeCache.txt) build"
