#!/usr/bin/env bash
# Stone shape and failure criterion against the single-stone statistics (docs/single-stone.md,
# "Stone shape and failure criterion"): the same stones (N = 300, seeds 1-8) with the defaults
# and with one parameter changed at a time (the shape: angle and normal perturbation, the cut,
# the aspect ratios; the failure criterion: split_1e-6 counts only a drop without recovery,
# split_only (--min-failure-breaks 1) only a split, recovery_0.1 waits for a recovery over 10 %
# of the initial platen distance instead of 1 %; placement_flat lays each stone on its flattest
# side before the fall; and the bond model, docs/single-stone.md "Bond model in the stones":
# compressive bond strength halved (compressive_2550) and at 1.5 GPa, which leave the rock tests'
# UCS within 2.5 % (docs/granite.md, Brazilian study section 3), no progressive failure
# (alpha_0), no unbreakable clusters (clusters_0), and none with the bond modulus and strengths
# recalibrated to the shipped UCS and E, clusters_0_recal: rock_test --cluster-fraction 0 gives
# UCS 187.4 MPa, E 53.7 GPa; x 66.88 / 53.71 and x 203.4 / 187.4 give 205.8 MPa, 66.7 GPa; the same
# with a fifth of the particles in clusters, clusters_0.2_recal: scripts/granite_cluster_fraction.sh
# OUT 0.2); the same half of the particles in clusters of at most 2 or 4 particles instead of a seed
# and all its free bonded neighbours (about 7), recalibrated, clusters_size2_recal and
# clusters_size4_recal: scripts/granite_cluster_fraction.sh OUT 0.5 2 and OUT 0.5 4); and the
# seed's overlap prestress in the stones' bonds (prestress_1, --prestress-fraction 1: docs/granite.md
# "Internal prestress" gives UCS 190.1 MPa, Brazilian 45.3 MPa for that material); then
# bench/stone_shape_sensitivity_report.py writes
# OUT_DIR/report.md (the markdown table of the variants, the per-stone failure forces against the
# reference, the machine and build).
#
# Usage: bench/stone_shape_sensitivity.sh [OUT_DIR] [VARIANT ...]
#   OUT_DIR  default build/stone_shape; a variant whose OUT_DIR/VARIANT/summary.json (or, if the
#            series itself failed, all its stone_KK/summary.json) exists is not run again
#   VARIANT  any of the names below (default: all, in that order)
#   environment: THREADS stones run in parallel (default 1; the machine is shared);
#   STONES (default 8) and SEED (default 1): the stones are seeds SEED ... SEED + STONES - 1
# An N = 300 stone takes about 5-30 s on one core (the packing it is cut from most of it): a
# variant of 8 stones about 1-3 min of CPU, the 16 variants about 35 min.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/stone_shape}"
shift $(( $# > 0 ? 1 : 0 ))
bin=build/examples/stone_crushing
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
threads="${THREADS:-1}"
stones="${STONES:-8}"
seed="${SEED:-1}"
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"

# name -> the flags that differ from the defaults
declare -A variant_flags=(
  [reference]=""
  [angle_0.15]="--angle-perturbation 0.15"
  [angle_0]="--angle-perturbation 0"
  [normal_0]="--normal-perturbation 0"
  [cut_sphere]="--cut sphere"
  [split_1e-6]="--split-fraction 1e-6"
  [split_only]="--min-failure-breaks 1"
  [recovery_0.1]="--recovery-min-strain 0.1"
  [aspect_0.9]="--aspect-ba 0.9 --aspect-cb 0.9"
  [placement_flat]="--placement flat"
  [compressive_2550]="--compressive-strength 2.55e9"
  [compressive_1500]="--compressive-strength 1.5e9"
  [alpha_0]="--alpha 0 --b 0"
  [clusters_0]="--cluster-fraction 0"
  [clusters_0_recal]="--cluster-fraction 0 --bond-modulus 2.366e11 --tensile-strength 5.535e8 --compressive-strength 5.535e9"
  [clusters_0.2_recal]="--cluster-fraction 0.2 --bond-modulus 2.143e11 --tensile-strength 5.252e8 --compressive-strength 5.252e9"
  [clusters_size2_recal]="--max-cluster-size 2 --bond-modulus 2.224e11 --tensile-strength 5.385e8 --compressive-strength 5.385e9"
  [clusters_size4_recal]="--max-cluster-size 4 --bond-modulus 2.117e11 --tensile-strength 5.497e8 --compressive-strength 5.497e9"
  [prestress_1]="--prestress-fraction 1"
  [dense_bonds_recal]="--bond-gap 0.3 --tensile-strength 1.5e8 --bond-modulus 6.75e10"
)
order=(reference angle_0.15 angle_0 normal_0 cut_sphere split_1e-6 split_only recovery_0.1 aspect_0.9 placement_flat
       compressive_2550 compressive_1500 alpha_0 clusters_0 clusters_0_recal clusters_0.2_recal clusters_size2_recal
       clusters_size4_recal prestress_1 dense_bonds_recal)
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=("${order[@]}")
for v in "${variants[@]}"; do
  [ -n "${variant_flags[$v]+x}" ] || { echo "unknown variant '$v' (one of: ${order[*]})" >&2; exit 2; }
done

common=(--stones "$stones" --seed "$seed" --particles 300 --threads "$threads" --quiet)
last=$(printf 'stone_%02d' $((stones - 1)))
for v in "${variants[@]}"; do
  dir="$out/$v"
  if [ -s "$dir/summary.json" ] || [ -s "$dir/$last/summary.json" ]; then continue; fi
  # shellcheck disable=SC2086  # the flags are words
  cmd=("$bin" "${common[@]}" ${variant_flags[$v]} --out "$dir")
  echo "== $v: ${cmd[*]}" >&2
  mkdir -p "$dir"
  echo "${cmd[*]}" > "$dir/command.txt"
  rc=0
  OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE /usr/bin/time -f "%e %U %S" -o "$dir/time.txt" nice -n 10 "${cmd[@]}" \
    > "$dir/stdout.txt" 2> "$dir/stderr.txt" || rc=$?
  echo "$rc" > "$dir/rc.txt"
  # a series with fewer than 2 failed stones exits with an error but keeps every stone's summary
  [ "$rc" = 0 ] || echo "   exit status $rc: $(tail -1 "$dir/stderr.txt")" >&2
done

export BDEM_MACHINE="$cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); $(date -u +%Y-%m-%d)"
/usr/bin/python3 bench/stone_shape_sensitivity_report.py "$out" "${order[@]}" > "$out/report.md"
cat "$out/report.md"
