#!/bin/sh
# Smoke test of aggregate_triaxial (scenes/aggregate_triaxial.hpp): a tiny aggregate (6 stones of
# ~30 particles, made and compacted by the oedometer with --assembly-out, ~8 s), sheared to 5 %
# at a fast rate; the summary must hold the contract keys and a positive peak friction angle, the
# CSV one row per sample. Bad input (a missing file, the sedimented aggregate instead of the
# compacted one, a negative confinement, no --assembly-in) is refused with exit 2 and a message
# naming the parameter, before anything is written.
# usage: aggregate_triaxial.sh TRIAXIAL OEDOMETER
set -u
TX=$1
OED=$2
fail() { echo "FAIL: $*"; exit 1; }
"$OED" --out oed --stones 6 --stones-per-packing 3 --particles 30 --grid-gap 0.02 --max-stress 2e6 --stress-rate 1e9 \
  --compaction-max-time 0.02 --relax-time 1e-4 --threads 1 --quiet --assembly-out oed/agg || fail "oedometer"
test -s oed/agg-compacted.bin || fail "no compacted aggregate"
"$TX" --assembly-in oed/agg-compacted.bin --out tx --confinement 1e5 --strain-rate 2 --max-strain 0.05 --threads 2 --quiet || fail "run"
for k in peak_friction_angle_deg peak_stress_ratio axial_strain_at_peak residual_friction_angle_deg consolidated inertial_number \
         solid_fraction0 max_confinement_error shear_steps version wall_seconds; do
  grep -q "\"$k\"" tx/summary.json || fail "missing $k"
done
grep -q '"consolidated": true' tx/summary.json || fail "not consolidated"
grep -q '"reached_max_strain": true' tx/summary.json || fail "max strain not reached"
python3 - tx/summary.json <<'PY' || fail "peak friction angle out of (0, 90) deg"
import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if 0 < d["peak_friction_angle_deg"] < 90 else 1)
PY
rows=$(($(wc -l < tx/triaxial.csv) - 1))
[ "$rows" -gt 10 ] || fail "only $rows CSV rows"
bad() {  # name, expected message, args...
  name=$1; expect=$2; shift 2
  "$TX" --out "bad_$name" --quiet "$@" 2> err.txt; rc=$?
  cat err.txt
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2"
  grep -qF -e "$expect" err.txt || fail "$name: message without '$expect'"
  ! test -e "bad_$name/summary.json" || fail "$name: a summary was written"
  ! test -e "bad_$name/triaxial.csv" || fail "$name: a CSV was written"
}
bad missing_file "--assembly-in" --assembly-in /nonexistent/agg.bin
bad sedimented "expected compacted" --assembly-in oed/agg-sedimented.bin
bad negative_confinement "--confinement" --assembly-in oed/agg-compacted.bin --confinement -1
bad no_assembly "--assembly-in"
echo triaxial-ok
