#!/usr/bin/env bash
# Installs dependencies, configures and builds build/ (Release, tests on) and runs ctest.
# Extra arguments go to ctest, e.g.  scripts/test.sh -L unit   or   scripts/test.sh -R test_io
# The exit code is ctest's.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install-deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBDEM_BUILD_TESTS=ON
cmake --build build -j"$(nproc)"

exec ctest --test-dir build --output-on-failure -j2 "$@"
