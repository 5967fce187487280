# Sourced by the bench/run_*.sh scripts (after the Release build in build/): what the machine and
# the build are, for the headers of the generated results, and how idle the machine is.
#   flags     CMAKE_CXX_FLAGS_RELEASE of build/
#   compiler  first line of the compiler's --version
#   cpu       CPU model name
flags=$(grep -E '^CMAKE_CXX_FLAGS_RELEASE:' build/CMakeCache.txt | cut -d= -f2-)
compiler=$("$(grep -E '^CMAKE_CXX_COMPILER:' build/CMakeCache.txt | cut -d= -f2-)" --version | head -1)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)

# Idle share of the machine (%) over one second, to flag runs that competed with other work.
idle_percent() {
  local a b
  read -r -a a < <(grep '^cpu ' /proc/stat)
  sleep 1
  read -r -a b < <(grep '^cpu ' /proc/stat)
  local total=0 i
  for i in 1 2 3 4 5 6 7 8; do total=$((total + b[i] - a[i])); done
  echo $(( total > 0 ? 100 * (b[4] - a[4]) / total : 0 ))
}
