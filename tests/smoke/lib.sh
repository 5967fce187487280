# Shell helpers of the smoke scripts (sourced: . "$(dirname "$0")/lib.sh"). POSIX sh.
#   fail MESSAGE...                 print "FAIL: MESSAGE" and exit 1
#   stable_summary FILE             summary.json without the keys that measure the machine rather
#                                   than the run (wall times, threads, throughput)
#   compare_summaries DIR1 DIR2     their stable summaries are equal, else fail
#   expect_refused TEXT ARGS...     "$bin" ARGS --out out --quiet exits 2 with TEXT in its message
#                                   and creates no output folder (set bin first)

fail() { echo "FAIL: $*"; exit 1; }

stable_summary() { grep -v -E '"[a-z_]*(wall_seconds|particle_steps_per_second|threads)"' "$1"; }

compare_summaries() {
  stable_summary "$1/summary.json" > full_summary.txt
  stable_summary "$2/summary.json" > resumed_summary.txt
  diff full_summary.txt resumed_summary.txt || fail "summaries differ ($1, $2)"
}

expect_refused() {
  expect="$1"
  shift
  rm -rf out err.txt
  "$bin" "$@" --out out --quiet 2> err.txt
  rc=$?
  cat err.txt
  [ "$rc" -eq 2 ] || fail "exit status $rc, expected 2"
  grep -qF -e "$expect" err.txt || fail "message does not mention '$expect'"
  [ ! -e out ] || fail "output folder was created"
}
