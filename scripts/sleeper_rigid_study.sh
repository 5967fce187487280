#!/usr/bin/env bash
# The sleeper indentation of one compacted bed with its stones rigid, with and without friction
# between them (beyond the seed; docs/sleeper.md, "Rigid stones, with and without friction").
# Every run starts from the same bed (--assembly-in); writes OUT/table.tsv (one row per variant:
# first peak, largest and final stress, largest particle force, kinetic / work, time steps, wall
# time), OUT/force_limit.tsv (where the largest particle force passes the mean bond strengths,
# scripts/sleeper_force_limit.py) and OUT/sleeper_rigid.png (the curves overlaid,
# scripts/plot_sleeper.py).
#
#   scripts/sleeper_rigid_study.sh BED OUT [VARIANTS] [THREADS]
#     BED       a compacted bed: sleeper --assembly-out PREFIX writes PREFIX-compacted.bin
#     VARIANTS  space-separated NAME=MU@RATE@MAX_STRAIN[@MODE] (friction, strain rate in 1/s, the
#               strain the run stops at; MODE rigid, the default: --rigid-stones; rigid_locked:
#               rigid stones whose frictional contacts act on the sphere centres without torque,
#               --locked-spin; bonded: the bonded, breakable stones, with friction on spheres
#               without spin; bonded_unbreakable: the same with --strength-scale 1e6);
#               default "mu0=0@1@0.15 mu0.2=0.2@1@0.15 mu0.5=0.5@1@0.05 mu1=1@1@0.05
#               mu0.5_slow=0.5@0.25@0.015" (the frictional beds jam: past a few per cent their
#               particle forces exceed the bond strengths, force_limit.tsv); docs/sleeper.md,
#               "Bonded stones with friction", used "rigid_mu0.5=0.5@1@0.05
#               rigid_locked_mu0.5=0.5@1@0.05@rigid_locked bonded_mu0.5=0.5@1@0.05@bonded
#               bonded_unbreakable_mu0.5=0.5@1@0.05@bonded_unbreakable"
#     THREADS   per run (default 2); the runs go one after the other
#   RS_EXTRA="--max-strain 0.05"   more flags for every run
#   RS_TITLE="..."                 the figure's title
#   RS_PLOT="--max-stress 40"      more flags for scripts/plot_sleeper.py (axes in % and MPa)
#   RS_BIN=PATH                    the sleeper program (default build/examples/sleeper; a copy
#                                  keeps a long study safe from rebuilds)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
usage="usage: scripts/sleeper_rigid_study.sh BED OUT [VARIANTS] [THREADS]"
bed="${1:?$usage}"
out="${2:?$usage}"
variants="${3:-mu0=0@1@0.15 mu0.2=0.2@1@0.15 mu0.5=0.5@1@0.05 mu1=1@1@0.05 mu0.5_slow=0.5@0.25@0.015}"
threads="${4:-2}"
[[ -f "$bed" ]] || { echo "sleeper_rigid_study.sh: no bed file '$bed'" >&2; exit 2; }
bin="${RS_BIN:-build/examples/sleeper}"
[[ -x "$bin" ]] || { echo "sleeper_rigid_study.sh: build $bin first (cmake --build build --target sleeper)" >&2; exit 2; }
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE
dirs=()
labels=()
for v in $variants; do
  name="${v%%=*}"
  spec="${v#*=}"
  IFS=@ read -r mu rate max_strain mode extra <<< "$spec"
  mode="${mode:-rigid}"
  [[ -n "$name" && -n "$mu" && -n "$rate" && -n "$max_strain" && -z "$extra" ]] ||
    { echo "sleeper_rigid_study.sh: variant '$v' is not NAME=MU@RATE@MAX_STRAIN[@MODE]" >&2; exit 2; }
  case "$mode" in
    rigid) flags="--rigid-stones" label="rigid" ;;
    rigid_locked) flags="--rigid-stones --locked-spin" label="rigid, no sphere spin" ;;
    bonded) flags="" label="bonded" ;;
    bonded_unbreakable) flags="--strength-scale 1e6" label="bonded, unbreakable" ;;
    *) echo "sleeper_rigid_study.sh: variant '$v': MODE '$mode' is not rigid, rigid_locked, bonded or bonded_unbreakable" >&2; exit 2 ;;
  esac
  d="$out/$name"
  if [[ ! -f "$d/summary.json" ]]; then
    # shellcheck disable=SC2086
    "$bin" --assembly-in "$bed" $flags --friction "$mu" --strain-rate "$rate" --max-strain "$max_strain" --threads "$threads" --out "$d" --quiet \
      ${RS_EXTRA:-} > "$d.log" 2>&1 || { echo "sleeper_rigid_study.sh: the run $name failed (log: $d.log)" >&2; exit 1; }
  fi
  dirs+=("$d")
  labels+=(--label "$label, mu $mu, $rate 1/s")
done
keys="friction,param_strain_rate_per_s,param_max_strain,first_peak_stress_pa,first_peak_strain,max_stress_pa,strain_at_max_stress,final_stress_pa"
keys+=",max_particle_force_n,strain_at_max_particle_force,mean_bond_tensile_strength_n,mean_bond_compressive_strength_n"
keys+=",kinetic_to_work_max,max_sleeper_overlap_over_radius,settled_at_rest,settle_steps,settle_wall_seconds,loading_steps,time_step_min_s,time_step_max_s"
keys+=",rigid_wall_seconds,rigid_stones,locked_spin,broken_bonds_total,stones_intact_fraction,largest_fragment_fraction,time_step_s"
keys+=",bonded_wall_seconds,threads,version"
/usr/bin/python3 scripts/sleeper_summary_table.py "$out/table.tsv" "$keys" "${dirs[@]}"
/usr/bin/python3 scripts/sleeper_force_limit.py "$out/force_limit.tsv" "${dirs[@]}"
# shellcheck disable=SC2086
/usr/bin/python3 scripts/plot_sleeper.py "${dirs[@]}" "${labels[@]}" --out "$out/sleeper_rigid.png" ${RS_PLOT:-} \
  --title "${RS_TITLE:-sleeper on rigid stones: one bed, friction between the stones}" \
  --note "$(lscpu | sed -n 's/^Model name: *//p' | head -1), threads per run in table.tsv, $(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' build/CMakeCache.txt 2>/dev/null || echo '?') build"
