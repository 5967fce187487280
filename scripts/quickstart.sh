#!/usr/bin/env bash
# Installs dependencies, builds bdem in build/ and runs the main job:
#   build/examples/settle --out out/settle [extra arguments of this script]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install-deps.sh

# Threads that busy-wait slow oversubscribed machines (ctest -j2 runs two multithreaded tests at
# once) many times over; sleeping threads cost next to nothing when the machine is idle.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# Only what the main job needs (scripts/test.sh builds and checks everything else).
cmake --build build -j"$(nproc)" --target settle

out=out/settle
if [[ ! -x build/examples/settle ]]; then
  echo "quickstart: build/examples/settle was not built (is examples/settle.cpp there?)" >&2
  exit 1
fi
mkdir -p "$out"
build/examples/settle --out "$out" "$@"

echo
echo "quickstart: output written to $(pwd)/$out"
ls -l "$out"
