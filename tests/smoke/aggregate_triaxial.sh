#!/bin/sh
# Smoke test of aggregate_triaxial (scenes/aggregate_triaxial.hpp): a tiny aggregate (6 stones of
# ~30 particles, made and compacted by the oedometer with --assembly-out, ~8 s), sheared to 5 %
# at a fast rate; the summary must hold the contract keys and a positive peak friction angle, the
# CSV one row per sample; the same with --friction 0.5. Bad input (a missing file, the sedimented aggregate instead of the
# compacted one, a negative confinement or friction, no --assembly-in) is refused with exit 2 and a message
# naming the parameter, before anything is written (no output folder).
# usage: aggregate_triaxial.sh TRIAXIAL OEDOMETER
set -u
TX=$1
OED=$2
bin="$TX"  # for expect_refused
. "$(dirname "$0")/lib.sh"  # fail, expect_refused
"$OED" --out oed --stones 6 --stones-per-packing 3 --particles 30 --grid-gap 0.02 --max-stress 2e6 --stress-rate 1e9 \
  --compaction-max-time 0.02 --relax-time 1e-4 --threads 1 --quiet --assembly-out oed/agg || fail "oedometer"
test -s oed/agg-compacted.bin || fail "no compacted aggregate"
"$TX" --assembly-in oed/agg-compacted.bin --out tx --confinement 1e5 --strain-rate 2 --max-strain 0.05 --threads 2 --quiet || fail "run"
for k in peak_friction_angle_deg peak_stress_ratio axial_strain_at_peak residual_friction_angle_deg band_friction_angle_deg consolidated inertial_number \
         solid_fraction0 max_confinement_error shear_steps version wall_seconds; do
  grep -q "\"$k\"" tx/summary.json || fail "missing $k"
done
grep -q '"consolidated": true' tx/summary.json || fail "not consolidated"
grep -q '"reached_max_strain": true' tx/summary.json || fail "max strain not reached"
phi=$(sed -n 's/^ *"peak_friction_angle_deg": *\([-+0-9.eE]*\),*$/\1/p' tx/summary.json)
awk -v p="$phi" 'BEGIN { exit !(p > 0 && p < 90) }' || fail "peak friction angle '$phi' deg out of (0, 90)"
rows=$(($(wc -l < tx/triaxial.csv) - 1))
[ "$rows" -gt 10 ] || fail "only $rows CSV rows"
# with friction between the stones (--friction 0.5): the frictional configuration runs through
# and reports its parameter (6 stones are too few for a strength comparison: this aggregate
# consolidates looser with friction, 0.49 against 0.54, and then compacts while sheared)
"$TX" --assembly-in oed/agg-compacted.bin --out tx_mu --confinement 1e5 --strain-rate 2 --max-strain 0.05 --friction 0.5 --threads 2 \
  --quiet || fail "run with friction"
grep -q '"param_friction": 0.5' tx_mu/summary.json || fail "param_friction not in the summary"
grep -q '"reached_max_strain": true' tx_mu/summary.json || fail "max strain not reached with friction"
band_mu=$(sed -n 's/^ *"band_friction_angle_deg": *\([-+0-9.eE]*\),*$/\1/p' tx_mu/summary.json)
awk -v b="$band_mu" 'BEGIN { exit !(b > 0 && b < 90) }' || fail "band angle with friction '$band_mu' deg out of (0, 90)"
expect_refused "--friction" --assembly-in oed/agg-compacted.bin --friction -1
expect_refused "--assembly-in" --assembly-in /nonexistent/agg.bin
expect_refused "expected compacted" --assembly-in oed/agg-sedimented.bin
expect_refused "--confinement" --assembly-in oed/agg-compacted.bin --confinement -1
expect_refused "--assembly-in"
echo triaxial-ok
