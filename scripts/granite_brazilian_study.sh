#!/usr/bin/env bash
# The Brazilian-strength investigation of docs/granite.md ("Brazilian strength: investigation"):
# uniaxial compression, Brazilian disc and direct tension of the shipped granite defaults and of
# parameter variants, each on the same saved packings (prism 20 x 20 x 40 mm, disc 30 x 15 mm;
# unbreakable clusters are drawn anew from --seed for every run), one thread each, plus the
# measurement checks (larger disc, smaller particles, softer platens). Writes OUT/table.tsv (one
# row per run) and prints it. Runs that already have a summary.json are not repeated.
#
# Usage: scripts/granite_brazilian_study.sh [OUT_DIR] [VARIANT...]   (default build/brazilian, all)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-build/brazilian}"
shift || true
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
rt="${RT:-build/examples/rock_test}"
if [ -z "${RT:-}" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build build -j2 --target rock_test > /dev/null
fi
mkdir -p "$out"
run() {  # run NAME TEST [FLAGS...]: one test, skipped if done
  local name="$1" test="$2"; shift 2
  [ -f "$out/$name/summary.json" ] && return 0
  nice -n 10 "$rt" --test "$test" --threads 1 --quiet --out "$out/$name" "$@" > /dev/null
}
# the saved packings (from the default seed 1, shipped packing parameters)
[ -f "$out/prism.txt" ] || run pack_prism uniaxial --save-packing "$out/prism.txt"
[ -f "$out/disc.txt" ] || run pack_disc brazilian --save-packing "$out/disc.txt"

# variants: NAME FLAGS (material parameters applied to all three tests)
declare -A V=(
  [default]=""
  [prestress1]="--prestress-fraction 1"
  [alpha0]="--alpha 0 --b 0"
  [t255]="--tensile-strength 255e6"
  [t150]="--tensile-strength 150e6"
  [t150_c1500]="--tensile-strength 150e6 --compressive-strength 1500e6"
  [t150_a0]="--tensile-strength 150e6 --alpha 0 --b 0"
  [c2000]="--compressive-strength 2000e6"
  [cl0]="--cluster-fraction 0"
  [cl09]="--cluster-fraction 0.9"
  [t150_cl09]="--tensile-strength 150e6 --cluster-fraction 0.9"
  [t150_gap015]="--tensile-strength 150e6 --bond-gap 0.15"
  [c1500]="--compressive-strength 1500e6"
)
ORDER=(default prestress1 alpha0 t150 t150_a0 t150_cl09 t150_gap015 c2000 c1500 measurement)
[ $# -gt 0 ] && ORDER=("$@")
for v in "${ORDER[@]}"; do
  if [ "$v" = "measurement" ]; then
    # measurement checks on the default material: disc of 60 mm (same particles), disc of 30 mm
    # with radii x 0.7, platens 10x softer, a thinner disc (7.5 mm)
    run meas_d60_brazilian brazilian --disc-diameter 0.06
    run meas_r07_brazilian brazilian --radius-min 0.525e-3 --radius-max 0.875e-3
    run meas_softplaten_brazilian brazilian --load-packing "$out/disc.txt" --platen-stiffness-factor 0.2
    run meas_t75_brazilian brazilian --disc-thickness 0.0075
    run meas_r07_tension tension --radius-min 0.525e-3 --radius-max 0.875e-3
    continue
  fi
  flags=${V[$v]}
  # shellcheck disable=SC2086
  run "${v}_uniaxial" uniaxial --load-packing "$out/prism.txt" $flags
  # shellcheck disable=SC2086
  run "${v}_brazilian" brazilian --load-packing "$out/disc.txt" $flags
  # shellcheck disable=SC2086
  run "${v}_tension" tension --load-packing "$out/prism.txt" $flags
done
/usr/bin/python3 - "$out" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
keys = ["particles", "ucs_pa", "tensile_strength_pa", "youngs_modulus_pa", "strain_at_peak", "broken_bonds_at_peak",
        "compressive_failure_fraction", "class_ii"]
rows = []
for d in sorted(out.iterdir()):
    f = d / "summary.json"
    if not f.is_file():
        continue
    s = json.loads(f.read_text())
    peak = s.get("ucs_pa", s.get("tensile_strength_pa"))
    rows.append([d.name, s["test"], s["particles"], "%.1f" % (peak / 1e6), "%.1f" % (s.get("youngs_modulus_pa", 0) / 1e9),
                 "%.3g" % s["strain_at_peak"], s["broken_bonds_at_peak"], "%.2f" % s["compressive_failure_fraction"],
                 s["class_ii"], "%.3g" % (s["param_tensile_strength_pa"] / 1e6), "%.4g" % (s["param_compressive_strength_pa"] / 1e6),
                 s["param_alpha"], s["param_b"], s["param_cluster_fraction"], s["param_prestress_fraction"]])
head = ["run", "test", "particles", "peak_mpa", "E_gpa", "strain_at_peak", "breaks_at_peak", "compressive_share",
        "class_ii", "bond_t_mpa", "bond_c_mpa", "alpha", "b", "cluster_fraction", "prestress_fraction"]
lines = ["\t".join(head)] + ["\t".join(str(x) for x in r) for r in rows]
(out / "table.tsv").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
