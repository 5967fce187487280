#!/usr/bin/env bash
# Installs dependencies, builds bdem in build/ and runs the main job, one single-stone crushing
# test with the embedded defaults (a ~50 mm stone of ~700 bonded particles of the calibrated
# granite, placed on the lower platen under gravity and crushed):
#   build/examples/stone_crushing --out out/stone_crushing [extra arguments of this script]
# then draws the force-displacement curve (scripts/plot_stone_crushing.py) if matplotlib is there.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install-deps.sh

# Threads that busy-wait slow oversubscribed machines (ctest -j2 runs two multithreaded tests at
# once) many times over; sleeping threads cost next to nothing when the machine is idle.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# Only what the main job needs (scripts/test.sh builds and checks everything else).
cmake --build build -j"$(nproc)" --target stone_crushing

out=out/stone_crushing
if [[ ! -x build/examples/stone_crushing ]]; then
  echo "quickstart: build/examples/stone_crushing was not built (is examples/stone_crushing.cpp there?)" >&2
  exit 1
fi
mkdir -p "$out"
build/examples/stone_crushing --out "$out" "$@"

# The figure (Debian's python3 has matplotlib after install-deps.sh; another python3 first on
# PATH may not).
py=/usr/bin/python3
[[ -x "$py" ]] || py=python3
if "$py" -c "import matplotlib" 2>/dev/null; then
  if [[ -e "$out/weibull.csv" || -e "$out/force_displacement.csv" ]]; then
    "$py" scripts/plot_stone_crushing.py "$out"
  fi
else
  echo "quickstart: matplotlib not found, no figure drawn (python3 scripts/plot_stone_crushing.py $out)" >&2
fi

echo
echo "quickstart: output written to $(pwd)/$out"
ls -l "$out"
