# Sourced by the benchmark scripts (bench/lib/machine.sh, bench/peers/run_*.sh): idle_percent
# prints the idle share of the machine (%) over one second, idle plus I/O wait time over all CPU
# time of /proc/stat, to flag runs that competed with other work.
idle_percent() {
  local a b
  read -r -a a < <(grep '^cpu ' /proc/stat)
  sleep 1
  read -r -a b < <(grep '^cpu ' /proc/stat)
  local total=0 i
  for i in 1 2 3 4 5 6 7 8; do total=$((total + b[i] - a[i])); done
  local idle=$((b[4] - a[4] + b[5] - a[5]))
  echo $(( total > 0 ? 100 * idle / total : 0 ))
}
