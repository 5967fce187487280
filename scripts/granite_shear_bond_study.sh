#!/usr/bin/env bash
# Beyond the seed: does shear resistance of the bonds (bond/shear_bond_store.hpp) or friction of
# unbonded and broken pairs raise the ratio UCS / Brazilian strength of the granular solid (the
# seed's 10; the central-force model stays at 2.6-4.4, docs/granite.md)? Uniaxial compression and
# Brazilian disc of each variant on the same saved packings (prism 20 x 20 x 40 mm, disc 30 x 15 mm,
# the shipped packing parameters, seed 1), one thread each, at the time step and strain rate of
# scripts/granite_brazilian_study.sh (guard x 0.5, 10 1/s; the spectral step does not model the
# tangential springs). Writes OUT/table.tsv (one row per variant: UCS, E, Brazilian, their ratio,
# shear and compressive shares of the breaks, wall seconds) and OUT/friction.tsv (the friction
# test, uniaxial + triaxial at 1 and 10 MPa, of two variants: secant friction angles; -90 where
# the envelope does not rise) and prints them. Runs that already have
# a summary.json are not repeated. The default variants take about half an hour on 2 cores (their
# uniaxial runs 6-430 s each, column wall_s_u of docs/granite-shear-bond-study.tsv); RT=path/to/rock_test
# skips the build.
#
# Usage: scripts/granite_shear_bond_study.sh [OUT_DIR] [VARIANT...]   (default build/shear_bonds, all)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/shear_bonds}"
shift || true
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
rt="${RT:-build/examples/rock_test}"
if [ -z "${RT:-}" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build build -j2 --target rock_test > /dev/null
fi
mkdir -p "$out"
pinned=(--dt-fraction 0.5 --strain-rate 10 --time-step-method guard --threads 1 --quiet)
run() {  # run NAME TEST [FLAGS...]: one test, skipped if done
  local name="$1" test="$2"; shift 2
  [ -f "$out/$name/summary.json" ] && return 0
  nice -n 10 "$rt" --test "$test" --out "$out/$name" "${pinned[@]}" "$@" > /dev/null
}
[ -f "$out/prism.txt" ] || run pack_prism uniaxial --save-packing "$out/prism.txt"
[ -f "$out/disc.txt" ] || run pack_disc brazilian --save-packing "$out/disc.txt"

S="--bond-cohesion-ratio 1 --bond-friction 0.5 --friction 0.5"
J="--bond-cohesion-ratio 20 --bond-friction 0.176 --friction 0.176"
declare -A V=(
  [central]=""
  [friction]="--friction 0.5"
  [kt03]="--bond-shear-stiffness-ratio 0.3 $S"
  [kt03_c02]="--bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 0.2 --bond-friction 0.5 --friction 0.5"
  [kt03_noshearbreak]="--bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 100 --bond-friction 0.5 --friction 0.5"
  [kt1]="--bond-shear-stiffness-ratio 1 $S"
  [kt03_gap03]="--bond-shear-stiffness-ratio 0.3 $S --bond-gap 0.3"
  [kt03_gap05]="--bond-shear-stiffness-ratio 0.3 $S --bond-gap 0.5"
  [kt1_gap03]="--bond-shear-stiffness-ratio 1 $S --bond-gap 0.3"
  [kt03_gap03_c03_mu1]="--bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 0.3 --bond-friction 1 --friction 0.5 --bond-gap 0.3"
  [kt03_gap03_sh2_cl09]="--bond-shear-stiffness-ratio 0.3 $S --bond-gap 0.3 --cluster-shells 2 --cluster-fraction 0.9"
  [kt03_ps1]="--bond-shear-stiffness-ratio 0.3 $S --prestress-fraction 1"
  [kt03_gap03_ps1]="--bond-shear-stiffness-ratio 0.3 $S --bond-gap 0.3 --prestress-fraction 1"
  [kt03_cl09_mu1]="--bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 1 --bond-friction 0.5 --friction 1 --cluster-shells 2 --cluster-fraction 0.9"
  [central_cl09_mu1]="--friction 1 --cluster-shells 2 --cluster-fraction 0.9"
  [kt03_scaled]="--bond-shear-stiffness-ratio 0.3 $S --bond-modulus 76e9 --tensile-strength 119.5e6 --compressive-strength 1195e6"
  # the proportions of a published JCFpm parameter set for granite (YADE's example scripts of the
  # jointed cohesive frictional model): k_t / k = 1/3, cohesion 20 x the tensile strength, bond and
  # contact friction tan(10 deg) = 0.176, and bonds out to a large interaction range (about 13
  # bonds per particle there)
  [central_gap05]="--bond-gap 0.5"
  [jcf_gap03]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.3"
  [jcf_gap05]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.5"
  [jcf_gap07]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.7"
  # without progressive failure (alpha = b = 0), the bond strengths / 10 (the strain scale of the
  # network: bond tensile strength / E_b), and calibrated (E_b and strengths for E 65 GPa, UCS 200 MPa)
  [jcf_gap05_a0_s10]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.5 --alpha 0 --b 0 --tensile-strength 51e6 --compressive-strength 510e6"
  [jcf_gap05_s10]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.5 --tensile-strength 51e6 --compressive-strength 510e6"
  [central_gap05_a0_s10]="--bond-gap 0.5 --alpha 0 --b 0 --tensile-strength 51e6 --compressive-strength 510e6"
  [jcf_gap05_a0_cal]="--bond-shear-stiffness-ratio 0.333 $J --bond-gap 0.5 --alpha 0 --b 0 --bond-modulus 32.2e9 --tensile-strength 17.3e6 --compressive-strength 173e6"
)
ORDER=(central friction kt03 kt03_c02 kt03_noshearbreak kt1 kt03_gap03 kt03_gap05 kt1_gap03 kt03_gap03_c03_mu1 kt03_gap03_sh2_cl09
       kt03_ps1 kt03_gap03_ps1 kt03_cl09_mu1 central_cl09_mu1 kt03_scaled)
# the friction test (uniaxial + triaxial at 1 and 10 MPa on the prism) of these
FRICTION=(central kt03_scaled)
[ $# -gt 0 ] && ORDER=("$@") && FRICTION=()
jobs=()
for v in "${ORDER[@]}"; do
  # shellcheck disable=SC2086
  jobs+=("run ${v}_u uniaxial --load-packing $out/prism.txt ${V[$v]}" "run ${v}_b brazilian --load-packing $out/disc.txt ${V[$v]}")
done
for v in "${FRICTION[@]}"; do
  # shellcheck disable=SC2086
  jobs+=("run ${v}_f friction --load-packing $out/prism.txt ${V[$v]}")
done
# two at a time
for ((k = 0; k < ${#jobs[@]}; k += 2)); do
  eval "${jobs[k]}" &
  [ $((k + 1)) -lt ${#jobs[@]} ] && eval "${jobs[k + 1]}" &
  wait
done
key() { sed -n "s/^ *\"$2\": \([^,]*\),\?$/\1/p" "$1" | head -1; }
{
  printf 'variant\tflags\tucs_mpa\tE_gpa\tbrazilian_mpa\tucs_over_brazilian\tshare_shear_u\tshare_compressive_u\tshare_shear_b\tbreaks_at_peak_u\twall_s_u\n'
  for v in "${ORDER[@]}"; do
    u="$out/${v}_u/summary.json" b="$out/${v}_b/summary.json"
    [ -f "$u" ] && [ -f "$b" ] || continue
    awk -v v="$v" -v f="${V[$v]}" -v ucs="$(key "$u" ucs_pa)" -v e="$(key "$u" youngs_modulus_pa)" -v bt="$(key "$b" tensile_strength_pa)" \
        -v su="$(key "$u" shear_failure_fraction)" -v cu="$(key "$u" compressive_failure_fraction)" -v sb="$(key "$b" shear_failure_fraction)" \
        -v pk="$(key "$u" broken_bonds_at_peak)" -v w="$(key "$u" wall_seconds)" \
        'BEGIN { printf "%s\t%s\t%.1f\t%.1f\t%.1f\t%.2f\t%.2f\t%.2f\t%.2f\t%d\t%.0f\n", v, (f == "" ? "(shipped defaults)" : f), ucs / 1e6, e / 1e9, bt / 1e6, ucs / bt, su, cu, sb, pk, w }'
  done
} > "$out/table.tsv"
{
  printf 'variant\tucs_mpa\tsigma1_1mpa_mpa\tsigma1_10mpa_mpa\tphi_1mpa_deg\tphi_10mpa_deg\tphi_tangent_deg\n'
  for v in "${FRICTION[@]}"; do
    f="$out/${v}_f/summary.json"
    [ -f "$f" ] || continue
    printf '%s\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\n' "$v" "$(awk "BEGIN { print $(key "$f" ucs_pa) / 1e6 }")" \
      "$(awk "BEGIN { print $(key "$f" peak_axial_stress_pa_1mpa) / 1e6 }")" "$(awk "BEGIN { print $(key "$f" peak_axial_stress_pa_10mpa) / 1e6 }")" \
      "$(key "$f" friction_angle_deg_1mpa)" "$(key "$f" friction_angle_deg_10mpa)" "$(key "$f" friction_angle_deg_tangent)"
  done
} > "$out/friction.tsv"
column -t -s $'\t' "$out/table.tsv"
echo
column -t -s $'\t' "$out/friction.tsv"
