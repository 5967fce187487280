#!/usr/bin/env bash
# Installs dependencies, configures and builds build/ (Release, tests on) and runs ctest.
# Extra arguments go to ctest, e.g.  scripts/test.sh -L unit   or   scripts/test.sh -R test_io
# The exit code is ctest's.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install-deps.sh

# Threads that busy-wait slow oversubscribed machines (ctest -j2 runs two multithreaded tests at
# once) many times over; sleeping threads cost next to nothing when the machine is idle.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBDEM_BUILD_TESTS=ON
cmake --build build -j"$(nproc)"

exec ctest --test-dir build --output-on-failure -j2 "$@"
