# Sourced by the bench/run_*.sh scripts (after the Release build in build/): what the machine and
# the build are, for the headers of the generated results, and how idle the machine is.
#   flags     CMAKE_CXX_FLAGS_RELEASE of build/
#   compiler  first line of the compiler's --version
#   cpu       CPU model name
flags=$(grep -E '^CMAKE_CXX_FLAGS_RELEASE:' build/CMakeCache.txt | cut -d= -f2-)
compiler=$("$(grep -E '^CMAKE_CXX_COMPILER:' build/CMakeCache.txt | cut -d= -f2-)" --version | head -1)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)

# idle_percent: the idle share of the machine over one second (bench/lib/idle.sh)
source "$(dirname "${BASH_SOURCE[0]}")/idle.sh"
