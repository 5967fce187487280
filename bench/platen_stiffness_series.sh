#!/usr/bin/env bash
# Platen stiffness against the single-stone statistics (docs/single-stone.md, "Platen stiffness"):
# a series of 6 stones of N = 300 (seeds 1-6) at --platen-stiffness-factor 2 (the default), 0.5
# and 0.1; prints a markdown table of the failed stones: sigma0 and modulus of sigma_char (from the
# series summary), median failure force, mean upper and lower contact areas, median breakage strain.
# Usage: bench/platen_stiffness_series.sh [OUT_DIR]   (about 10 min on 2 cores; needs the Release build in build/)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/platen_stiffness_series}"
bin=build/examples/stone_crushing
[ -x "$bin" ] || { echo "no $bin: build the examples first" >&2; exit 2; }
source bench/lib/machine.sh  # cpu, compiler, flags of build/
mkdir -p "$out"
factors=(2 0.5 0.1)
for f in "${factors[@]}"; do
  [ -s "$out/k$f/summary.json" ] || OMP_WAIT_POLICY=PASSIVE "$bin" --stones 6 --particles 300 --platen-stiffness-factor "$f" \
    --threads 2 --quiet --out "$out/k$f"
done
/usr/bin/python3 - "$out" "${factors[@]}" <<'PY'
import csv, json, statistics as st, sys
out, factors = sys.argv[1], sys.argv[2:]
print("| platen / bond stiffness | failed stones | sigma0 (MPa) | m | median failure force (kN) | mean upper area (mm^2) | "
      "mean lower area (mm^2) | median breakage strain (%) |")
print("|---|---|---|---|---|---|---|---|")
for f in factors:
    rows = [r for r in csv.DictReader(open(f"{out}/k{f}/series.csv")) if r["failed"] == "1"]
    j = json.load(open(f"{out}/k{f}/summary.json"))
    col = lambda k: [float(r[k]) for r in rows]
    print(f"| {f} | {len(rows)} | {j['sigma_char_sigma0_pa'] / 1e6:.1f} | {j['sigma_char_weibull_modulus']:.2f} | "
          f"{st.median(col('failure_force_n')) / 1e3:.0f} | {st.mean(col('area_upper_m2')) * 1e6:.0f} | "
          f"{st.mean(col('area_lower_m2')) * 1e6:.0f} | {100 * st.median(col('breakage_strain')):.2f} |")
PY
echo
echo "machine: $cpu, $(nproc --all) cores; $compiler, Release ($flags); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
