#!/bin/sh
# Smoke tests of settle's checkpoints (docs/checkpoint.md). Usage: settle_checkpoint.sh SETTLE MODE
# Runs in the test's working directory; prints "checkpoint-ok" on success.
#   restart     fixed step count, checkpoints every 1000 steps at 2 threads; restart from the middle
#               one at 1 thread: packing, CSV, VTK collection and summary (timings aside) must equal
#   until_rest  the same with --steps 0: the run stops when at rest, which the restarted run must find
#               at the same step
#   sigterm     SIGTERM during the run (after its first periodic checkpoint, about 1-2 s): non-zero
#               exit, a final checkpoint named in the message, and a restart from it finishes
#   bad_missing, bad_garbage, bad_truncated, bad_combined
#               refused restarts: exit 2, a message naming the flag, no output folder
set -u
settle="$1"
mode="$2"
export OMP_WAIT_POLICY=PASSIVE

bin="$settle"  # for expect_refused
. "$(dirname "$0")/lib.sh"  # fail, stable_summary, compare_summaries, expect_refused

compare_runs() {  # folder of the uninterrupted run, folder of the restarted run
  cmp "$1/packing.txt" "$2/packing.txt" || fail "final packings differ"
  cmp "$1/settle.csv" "$2/settle.csv" || fail "settle.csv differ"
  compare_summaries "$1" "$2"
}

case "$mode" in
  restart)
    rm -rf full resumed
    "$settle" --out full --particles 300 --steps 3000 --checkpoint-every 1000 --vtk-every 1000 --threads 2 --quiet ||
      fail "uninterrupted run"
    for s in 1000 2000 3000; do test -s "full/checkpoint-$s.bin" || fail "no full/checkpoint-$s.bin"; done
    ls full/*.tmp.* 2> /dev/null && fail "temporary files left"
    "$settle" --restart full/checkpoint-1000.bin --out resumed --threads 1 --quiet || fail "restarted run"
    compare_runs full resumed
    cmp full/vtk/settle.pvd resumed/vtk/settle.pvd || fail "VTK collections differ"
    cmp full/vtk/settle_000004.vtu resumed/vtk/settle_000004.vtu || fail "last VTK snapshots differ"
    ;;
  until_rest)
    rm -rf full resumed
    "$settle" --out full --particles 64 --steps 0 --max-time 0.2 --damping 20 --rest-tolerance 1e-2 --checkpoint-every 50000 \
      --threads 1 --quiet || fail "uninterrupted run"
    grep -q '"at_rest": true' full/summary.json || fail "the run did not come to rest (the test needs it)"
    test -s full/checkpoint-50000.bin || fail "no full/checkpoint-50000.bin"
    "$settle" --restart full/checkpoint-50000.bin --out resumed --threads 1 --quiet || fail "restarted run"
    compare_runs full resumed
    ;;
  sigterm)
    rm -rf sig
    "$settle" --out sig --particles 1000 --steps 100000 --checkpoint-every 20000 --threads 1 --quiet 2> err.txt &
    pid=$!
    # signal once the loop runs for sure: at the first periodic checkpoint (about 1 s), 60 s at most
    waited=0
    while [ ! -e sig/checkpoint-20000.bin ] && [ "$waited" -lt 600 ]; do sleep 0.1; waited=$((waited + 1)); done
    kill -TERM "$pid" 2> /dev/null || fail "the run ended before the signal (make it longer)"
    wait "$pid"
    rc=$?
    cat err.txt
    [ "$rc" -ne 0 ] || fail "exit status 0 after SIGTERM"
    [ ! -e sig/summary.json ] || fail "an interrupted run wrote its summary"
    ls sig/*.tmp.* 2> /dev/null && fail "temporary files left"
    step=$(ls sig | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ -n "$step" ] || fail "no checkpoint after SIGTERM"
    ck="sig/checkpoint-$step.bin"
    grep -qF "interrupted by SIGTERM at step $step; checkpoint written to '$ck'" err.txt ||
      fail "the message does not say where the checkpoint is"
    "$settle" --restart "$ck" --threads 1 --quiet || fail "restart from $ck"
    grep -q '"steps": 100000,' sig/summary.json || fail "the restarted run did not reach step 100000"
    ;;
  bad_missing)
    expect_refused "--restart" --restart /nonexistent/checkpoint-1.bin
    grep -qF "no such file" err.txt || fail "message does not say 'no such file'"
    ;;
  bad_garbage)
    printf 'this is not a checkpoint\n' > garbage.bin
    expect_refused "--restart" --restart garbage.bin
    grep -qF "not a bdem checkpoint" err.txt || fail "message does not say 'not a bdem checkpoint'"
    ;;
  bad_truncated)
    rm -rf src
    "$settle" --out src --particles 100 --steps 200 --checkpoint-every 100 --threads 1 --quiet || fail "source run"
    head -c 3000 src/checkpoint-100.bin > truncated.bin
    expect_refused "--restart" --restart truncated.bin
    grep -qF "truncated" err.txt || fail "message does not say 'truncated'"
    ;;
  bad_combined)
    expect_refused "--particles cannot be combined with --restart" --restart whatever.bin --particles 10
    ;;
  *)
    fail "unknown mode $mode"
    ;;
esac
echo checkpoint-ok
