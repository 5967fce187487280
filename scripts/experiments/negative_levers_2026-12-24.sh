#!/usr/bin/env bash
# Three hypotheses tested as a patch, not as options of the programs (all three changed nothing
# that matters, so they were not built into the library; the closing notes of issues 3 and 4 of
# 2026-12-24, seventeenth session, quote these runs):
#   1. rock tests with Coulomb friction of broken and unbonded pairs on spheres that do not spin
#      (Config::locked_spin; the patch makes RockShearConfig that, with central bonds):
#      variants friction / friction1 / friction2 of scripts/granite_shear_bond_study.sh (mu 0.5, 1, 2)
#   2. rock tests with random bond strengths: BDEM_STRENGTH_WEIBULL=m multiplies each breakable
#      bond's tensile and compressive strength by a Weibull factor of mean 1 and modulus m
#   3. stones with that friction inside (StoneCrushConfig with locked_spin; BDEM_MU=mu), the 8
#      stones of N = 300 of docs/single-stone.md "Bond model in the stones"
# The patch applies to commit fb4511f, checked out in a git worktree, so main is not touched.
# About 4 min on 2 idle cores (200 s here, 2026-12-24, AMD EPYC; it reproduced every number of the notes).
#
# Usage: scripts/experiments/negative_levers_2026-12-24.sh [OUT_DIR]   (default build/negative-levers)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
root="$PWD"
out="$(realpath -m "${1:-build/negative-levers}")"
wt="$out/src"
mkdir -p "$out"
if [ ! -d "$wt" ]; then
  git worktree add --detach "$wt" fb4511f > /dev/null
  git -C "$wt" apply "$root/scripts/experiments/negative_levers_2026-12-24.patch"
fi
cmake -S "$wt" -B "$out/build" -DCMAKE_BUILD_TYPE=Release -DBDEM_BUILD_TESTS=OFF -DBDEM_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$out/build" -j2 --target rock_test stone_crushing > /dev/null
rt="$out/build/examples/rock_test" sc="$out/build/examples/stone_crushing"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
# 1: the study's saved prism and disc, central / friction 0.5 / 1 / 2
(cd "$wt" && RT="$rt" bash scripts/granite_shear_bond_study.sh "$out/rock" central friction friction1 friction2)
# 2: random bond strengths on the same prism and disc
P=(--dt-fraction 0.5 --strain-rate 10 --time-step-method guard --threads 1 --quiet)
key() { sed -n "s/^ *\"$2\": \([^,]*\),\?$/\1/p" "$1" | head -1; }
for m in 6 3 1.5; do
  [ -f "$out/rock/w${m}_u/summary.json" ] || BDEM_STRENGTH_WEIBULL=$m "$rt" --test uniaxial --load-packing "$out/rock/prism.txt" --out "$out/rock/w${m}_u" "${P[@]}" > /dev/null &
  [ -f "$out/rock/w${m}_b/summary.json" ] || BDEM_STRENGTH_WEIBULL=$m "$rt" --test brazilian --load-packing "$out/rock/disc.txt" --out "$out/rock/w${m}_b" "${P[@]}" > /dev/null
  wait
  echo "weibull m $m: ucs $(key "$out/rock/w${m}_u/summary.json" ucs_pa) Pa, E $(key "$out/rock/w${m}_u/summary.json" youngs_modulus_pa) Pa," \
       "brazilian $(key "$out/rock/w${m}_b/summary.json" tensile_strength_pa) Pa, broken at the peak $(key "$out/rock/w${m}_u/summary.json" broken_bonds_at_peak)"
done
# 3: 8 stones of N = 300 without and with friction inside
for mu in 0 0.5; do
  [ -f "$out/stones_mu$mu/summary.json" ] || BDEM_MU=$mu "$sc" --stones 8 --seed 1 --particles 300 --threads 1 --out "$out/stones_mu$mu" --quiet > /dev/null &
done
wait
for mu in 0 0.5; do
  echo "stones, friction $mu: sigma0 $(key "$out/stones_mu$mu/summary.json" sigma_char_sigma0_pa) Pa, m $(key "$out/stones_mu$mu/summary.json" sigma_char_weibull_modulus)" \
       "(per stone: $out/stones_mu$mu/series.csv)"
done
