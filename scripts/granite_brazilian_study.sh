#!/usr/bin/env bash
# The Brazilian-strength investigation of docs/granite.md ("Brazilian strength: investigation"):
# uniaxial compression, Brazilian disc and direct tension of the shipped granite defaults and of
# parameter variants, each on the same saved packings (prism 20 x 20 x 40 mm, disc 30 x 15 mm;
# unbreakable clusters are drawn anew from --seed for every run), one thread each, plus the
# measurement checks (larger disc, smaller particles, softer platens, thinner disc), fresh
# specimens of seeds 2-4 (scatter) and the seed's prestress rule on fresh packings. Writes
# OUT/table.tsv (one row per run: peak, E, breaks at the peak, compressive share, the stress of
# the first break, the mean |cos| between the loading axis and the bonds broken up to the peak)
# and prints it. Runs that already have a summary.json are not repeated. About an hour of CPU
# time in all (one thread per run); RT=path/to/rock_test skips the build.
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
# the time step and strain rate the study was run at (defaults until 2026-12-13; later flags override)
pinned=(--dt-fraction 0.5 --strain-rate 10 --time-step-method guard)
run() {  # run NAME TEST [FLAGS...]: one test, skipped if done
  local name="$1" test="$2"; shift 2
  [ -f "$out/$name/summary.json" ] && return 0
  nice -n 10 "$rt" --test "$test" --threads 1 --quiet --out "$out/$name" "${pinned[@]}" "$@" > /dev/null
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
  [t150_gap03]="--tensile-strength 150e6 --bond-gap 0.3"
  [c1500]="--compressive-strength 1500e6"
  [zeta09]="--damping-ratio 0.9"
  [t150_sh2]="--tensile-strength 150e6 --cluster-shells 2"
  [t150_sh2_cl09]="--tensile-strength 150e6 --cluster-shells 2 --cluster-fraction 0.9"
  [t150_sh3_cl09]="--tensile-strength 150e6 --cluster-shells 3 --cluster-fraction 0.9"
  [ps1_sh2]="--prestress-fraction 1 --cluster-shells 2"
)
ORDER=(default prestress1 alpha0 t150 t150_a0 t150_cl09 t150_gap015 t150_gap03 c2000 c1500 zeta09 t150_sh2 t150_sh2_cl09 t150_sh3_cl09
       ps1_sh2 measurement scatter prestress_high)
[ $# -gt 0 ] && ORDER=("$@")
for v in "${ORDER[@]}"; do
  if [ "$v" = "measurement" ]; then
    # measurement checks on the default material: disc of 60 mm (same particles), disc of 30 mm
    # with radii x 0.7, platens 10x softer, a thinner disc (7.5 mm); direct tension with radii
    # x 0.7 and at half the strain rate
    run meas_d60_brazilian brazilian --disc-diameter 0.06
    run meas_r07_brazilian brazilian --radius-min 0.525e-3 --radius-max 0.875e-3 --packing-rate-radius 0
    run meas_softplaten_brazilian brazilian --load-packing "$out/disc.txt" --platen-stiffness-factor 0.2
    run meas_t75_brazilian brazilian --disc-thickness 0.0075
    run meas_r07_tension tension --radius-min 0.525e-3 --radius-max 0.875e-3 --packing-rate-radius 0
    run meas_tension_rate5 tension --load-packing "$out/prism.txt" --strain-rate 5
    continue
  fi
  if [ "$v" = "prestress_high" ]; then
    # the seed's prestress rule (every overlap kept) on new packings with the expansion stopped
    # at mean overlap / radius 0.006 (the default: the relaxed overlap, 0.002, is below the
    # deflation trigger, so this is the default packing with new clusters) and 0.012
    for t in uniaxial brazilian; do
      run "ps1_ov0.006_$t" "$t" --packing-overlap 0.006 --expansion-overlap 0.006 --prestress-fraction 1
    done
    run ps1_ov0.012_uniaxial uniaxial --packing-overlap 0.012 --expansion-overlap 0.012 --prestress-fraction 1
    continue
  fi
  if [ "$v" = "scatter" ]; then
    # specimen-to-specimen scatter of the default material: new packings and clusters (seeds 2-4)
    for sd in 2 3 4; do
      run "scatter_s${sd}_brazilian" brazilian --seed "$sd"
      run "scatter_s${sd}_uniaxial" uniaxial --seed "$sd"
    done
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
import csv, json, math, pathlib, sys
out = pathlib.Path(sys.argv[1])
prism = [list(map(float, l.split()[:3])) for l in (out / "prism.txt").read_text().splitlines()
         if l.strip() and not l.startswith(("#", "box"))]

def first_break_and_orientation(d, s):
    """Stress at the first sample with a broken bond (MPa), and for specimens of the saved prism the
    mean |cos| between z and the bonds broken up to the peak (isotropic: 0.5)."""
    rows = list(csv.DictReader(open(d / "stress_strain.csv")))
    first = next((r for r in rows if int(r["broken_bonds"]) > 0), None)
    fb = "%.1f" % (float(first["stress_pa"]) / 1e6) if first else "-"
    cz = "-"
    if s.get("packing_loaded_from", "").endswith("prism.txt"):
        br = [r for r in csv.DictReader(open(d / "breaks.csv")) if r["loading"] == "1"][: s["broken_bonds_at_peak"]]
        cs = []
        for r in br:
            a, b = prism[int(float(r["i"]))], prism[int(float(r["j"]))]
            v = [b[k] - a[k] for k in range(3)]
            cs.append(abs(v[2]) / math.sqrt(sum(c * c for c in v)))
        if cs:
            cz = "%.2f" % (sum(cs) / len(cs))
    return fb, cz

keys = ["particles", "ucs_pa", "tensile_strength_pa", "youngs_modulus_pa", "strain_at_peak", "broken_bonds_at_peak",
        "compressive_failure_fraction", "class_ii"]
rows = []
for d in sorted(out.iterdir()):
    f = d / "summary.json"
    if not f.is_file():
        continue
    s = json.loads(f.read_text())
    peak = s.get("ucs_pa", s.get("tensile_strength_pa"))
    fb, cz = first_break_and_orientation(d, s)
    rows.append([d.name, s["test"], s["particles"], "%.1f" % (peak / 1e6), "%.1f" % (s.get("youngs_modulus_pa", 0) / 1e9),
                 "%.3g" % s["strain_at_peak"], s["broken_bonds_at_peak"], "%.2f" % s["compressive_failure_fraction"],
                 s["class_ii"], "%.3g" % (s["param_tensile_strength_pa"] / 1e6), "%.4g" % (s["param_compressive_strength_pa"] / 1e6),
                 s["param_alpha"], s["param_b"], s["param_cluster_fraction"], s.get("param_cluster_shells", 1),
                 s["param_prestress_fraction"], s["param_bond_gap"], s["param_damping_ratio"], s["clusters"],
                 s["broken_bonds_before_loading"], "%.1f" % (s["initial_stress_pa"] / 1e6), fb, cz])
head = ["run", "test", "particles", "peak_mpa", "E_gpa", "strain_at_peak", "breaks_at_peak", "compressive_share",
        "class_ii", "bond_t_mpa", "bond_c_mpa", "alpha", "b", "cluster_fraction", "cluster_shells", "prestress_fraction",
        "bond_gap", "damping_ratio", "clusters", "breaks_relaxing", "stress_at_strain0_mpa",
        "first_break_mpa", "cos_z_breaks_to_peak"]
lines = ["\t".join(head)] + ["\t".join(str(x) for x in r) for r in rows]
(out / "table.tsv").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
