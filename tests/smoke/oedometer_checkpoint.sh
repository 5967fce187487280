#!/bin/sh
# Smoke tests of the oedometer's checkpoints (docs/checkpoint.md).
# Usage: oedometer_checkpoint.sh OEDOMETER MODE [STONE_CRUSHING SETTLE]
# Runs in the test's working directory; prints "checkpoint-ok" on success.
#   restart      a tiny aggregate (2 stones of ~20 particles, bonds weakened so that they all
#                break early in the loading) generated and loaded with periodic checkpoints:
#                - the loading from its compacted aggregate (--assembly-in) without checkpoints
#                  gives the same loading.csv, fragments.csv and stones.csv (writing checkpoints
#                  changes nothing);
#                - restarts from a checkpoint of the reload-and-hold (at 2 threads), from the last
#                  one, late in the loading after the bonds broke (at 1 thread), and from the one
#                  written when the sedimentation started give the same CSV files, summary
#                  (timings and threads aside) and VTK output;
#                - SIGTERM during a longer hold: exit 143, a final checkpoint named in the message,
#                  no summary; the restart from it ends like the uninterrupted run;
#                - a branch from the hold with --stress-rate equals the run from the saved aggregate
#                  at that rate; the same flag with a checkpoint of the loading is refused
#                - --restart of the --assembly-out file is refused, saying what it is
#                - SIGTERM during the compaction (started from the sedimented aggregate): exit
#                  143, a checkpoint of the sedimented aggregate named in the message, no summary;
#                  the restart from it does the compaction again and ends like the uninterrupted
#                  run
#   friction     the same tiny aggregate's bonded phase with --friction 0.5 (BondedFrictionSim,
#                whose checkpoints hold the contacts' tangential history): restarts from the
#                hold (2 threads) and from late in the loading, after the bonds broke and the
#                pieces rub, end like the uninterrupted run; a frictionless checkpoint does not
#                restart as a frictional one (the Simulator's fingerprint tells them apart); with
#                --wall-friction 0.5 too, a restart from the loading ends like the uninterrupted run
#   inflation    the aggregate by inflation: restarts from the checkpoints of the start grid and
#                of the inflated aggregate end like the uninterrupted run
#   bad_missing  --restart of a missing file: exit 2, "no such file", no output folder
#   bad_combined --restart with a parameter flag: exit 2, a message naming that flag
#   bad_foreign  --restart of a checkpoint of stone_crushing (the same Simulator type) and of
#                settle (another one): exit 2, a message saying it is not an oedometer checkpoint
set -u
bin="$1"
mode="$2"
export OMP_WAIT_POLICY=PASSIVE

. "$(dirname "$0")/lib.sh"  # fail, stable_summary, compare_summaries, expect_refused

compare_csv() {  # two folders
  for f in loading.csv fragments.csv stones.csv; do cmp "$1/$f" "$2/$f" || fail "$f differ ($1, $2)"; done
}
compare_runs() {  # folder of the uninterrupted run, folder of the restarted run
  compare_csv "$1" "$2"
  compare_summaries "$1" "$2"
  cmp "$1/vtk/final.vtu" "$2/vtk/final.vtu" || fail "final snapshots differ ($1, $2)"
  cmp "$1/vtk/walls_final.vtu" "$2/vtk/walls_final.vtu" || fail "final wall snapshots differ ($1, $2)"
}

# the tiny aggregate: ~6 s to make the stones, the bonded phase (about 6,100 steps of reload and
# hold, 5,600 of loading at the default spectral step) well under a second
gen="--stones 2 --particles 20 --box-width 0.1 --grid-gap 0.02 --compaction-max-time 0.02 --strength-scale 1e-4"
load="--max-stress 2e6 --stress-rate 1e9 --relax-time 2e-3"

case "$mode" in
  restart)
    rm -rf full fromagg resumed_hold resumed_load resumed_gen sig ref gsig gref
    "$bin" $gen $load --out full --assembly-out full/agg --checkpoint-every 5000 --vtk-every 4000 --threads 1 --quiet ||
      fail "uninterrupted run"
    test -s full/agg-compacted.bin || fail "no full/agg-compacted.bin"
    relax=$(sed -n 's/^ *"relax_steps": \([0-9]*\),*$/\1/p' full/summary.json)
    [ -n "$relax" ] && [ "$relax" -gt 5000 ] || fail "the hold has no checkpoint (relax_steps '$relax')"
    last=$(ls full | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ -n "$last" ] && [ "$last" -gt "$relax" ] || fail "no checkpoint in the loading"
    ls full/*.tmp.* 2> /dev/null && fail "temporary files left"
    # the same loading from the saved aggregate, without checkpoints
    "$bin" --assembly-in full/agg-compacted.bin $load --out fromagg --threads 1 --quiet || fail "run from the aggregate"
    compare_csv full fromagg
    "$bin" --restart full/checkpoint-5000.bin --out resumed_hold --threads 2 --quiet || fail "restart from the hold"
    compare_runs full resumed_hold
    cmp full/vtk/oedometer.pvd resumed_hold/vtk/oedometer.pvd || fail "VTK collections differ"
    snap=$(ls full/vtk | grep '^oedometer_.*\.vtu$' | sort | tail -n 1)
    cmp "full/vtk/$snap" "resumed_hold/vtk/$snap" || fail "last VTK snapshots differ"
    cmp full/vtk/aggregate_converted.vtu resumed_hold/vtk/aggregate_converted.vtu || fail "converted snapshots differ"
    "$bin" --restart "full/checkpoint-$last.bin" --out resumed_load --threads 1 --quiet || fail "restart from the loading"
    compare_runs full resumed_load
    # a branch from the hold with another stress rate is the run from the saved aggregate at that
    # rate; its summary reports the new rate; the loading parameters of a checkpoint taken in the
    # loading cannot change
    "$bin" --restart full/checkpoint-5000.bin --out branch --stress-rate 5e8 --threads 1 --quiet || fail "branch from the hold"
    "$bin" --assembly-in full/agg-compacted.bin --max-stress 2e6 --stress-rate 5e8 --relax-time 2e-3 --out fromagg_slow \
      --threads 1 --quiet || fail "run from the aggregate at 5e8 Pa/s"
    compare_csv fromagg_slow branch
    cmp -s full/loading.csv branch/loading.csv && fail "the branch loaded at the original rate"
    grep -qE '"param_stress_rate_pa_per_s": (500000000(\.0*)?|5e\+0?8),?$' branch/summary.json || fail "the branch's summary does not report 5e8 Pa/s"
    expect_refused "was written during the loading" --restart "full/checkpoint-$last.bin" --stress-rate 5e8
    # the checkpoint written (with --checkpoint-every) when the sedimentation started: the restart
    # does sedimentation, compaction and bonded phase and ends like the uninterrupted run
    for st in assembled sedimented compacted; do test -s "full/checkpoint-$st.bin" || fail "no full/checkpoint-$st.bin"; done
    "$bin" --restart full/checkpoint-assembled.bin --out resumed_gen --checkpoint-every 0 --threads 1 --quiet ||
      fail "restart from the assembled aggregate"
    compare_runs full resumed_gen
    # an --assembly-out file is not a checkpoint
    "$bin" --restart full/agg-compacted.bin --out notck --quiet 2> err.txt && fail "the aggregate file was accepted"
    cat err.txt
    grep -qF "written by --assembly-out" err.txt || fail "the message does not say what the file is"
    [ ! -e notck ] || fail "output folder was created"
    # SIGTERM during a longer hold: limit 0.5 s, at rest after 1,145,300 steps, 2 s of run (the hold of
    # 0.02 s used before, 61,264 steps, took 0.1 s: on a busy machine the run could end within one
    # 0.1 s poll of the loop below, and the signal found a finished process; CI, 2026-12-22)
    long="--max-stress 2e6 --stress-rate 1e9 --relax-time 0.5"
    "$bin" --assembly-in full/agg-compacted.bin $long --out sig --checkpoint-every 2000 --threads 1 --quiet 2> err.txt &
    pid=$!
    waited=0
    while [ ! -e sig/checkpoint-2000.bin ] && [ "$waited" -lt 3000 ]; do sleep 0.02; waited=$((waited + 1)); done
    kill -TERM "$pid" 2> /dev/null || fail "the run ended before the signal (make it longer)"
    wait "$pid"
    rc=$?
    cat err.txt
    [ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM, expected 143"
    [ ! -e sig/summary.json ] || fail "an interrupted run wrote its summary"
    ls sig/*.tmp.* 2> /dev/null && fail "temporary files left"
    step=$(ls sig | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ -n "$step" ] || fail "no checkpoint after SIGTERM"
    ck="sig/checkpoint-$step.bin"
    grep -qF "interrupted by SIGTERM at step $step; checkpoint written to '$ck'" err.txt ||
      fail "the message does not say where the checkpoint is"
    # (--checkpoint-every 0: no more checkpoints; the interval in force is otherwise the original's)
    "$bin" --restart "$ck" --threads 1 --checkpoint-every 0 --quiet || fail "restart from $ck"
    after=$(ls sig | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ "$after" = "$step" ] || fail "the restart with --checkpoint-every 0 wrote checkpoints (last $after)"
    "$bin" --assembly-in full/agg-compacted.bin $long --out ref --threads 1 --quiet || fail "uninterrupted reference run"
    compare_runs ref sig
    # a signal during the compaction: the checkpoint of the sedimented aggregate; the restart does
    # the compaction again and ends like the uninterrupted run. The rigid step at 0.02 of its bound
    # (default 0.5) makes the compaction about 1-2 s of run: at the default it took 0.09 s, and once
    # the force loop got faster (2026-12-23) it ended within one 0.1 s poll of the loop below.
    comp="--assembly-in full/agg-sedimented.bin $load --compaction-max-time 0.4 --compaction-damping-rate 1 --rigid-dt-fraction 0.02"
    "$bin" $comp --out gref --threads 1 --quiet || fail "uninterrupted run from the sedimented aggregate"
    # --checkpoint-every also writes OUT/checkpoint-sedimented.bin when the compaction starts
    "$bin" $comp --out gsig --checkpoint-every 5000 --threads 1 --quiet 2> err.txt &
    pid=$!
    waited=0
    while [ ! -e gsig/checkpoint-sedimented.bin ] && [ "$waited" -lt 3000 ]; do sleep 0.02; waited=$((waited + 1)); done
    kill -TERM "$pid" 2> /dev/null || fail "the run ended before the signal (make it longer)"
    wait "$pid"
    rc=$?
    cat err.txt
    [ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM, expected 143"
    grep -qF "interrupted by SIGTERM during the compaction; checkpoint of the sedimented aggregate written to 'gsig/checkpoint-sedimented.bin'" err.txt ||
      fail "the message does not say where the checkpoint is (or the signal came after the compaction)"
    [ ! -e gsig/summary.json ] || fail "an interrupted run wrote its summary"
    "$bin" --restart gsig/checkpoint-sedimented.bin --threads 2 --quiet || fail "restart from the sedimented aggregate"
    test -s gsig/checkpoint-compacted.bin || fail "no checkpoint at the start of the bonded phase"
    compare_runs gref gsig
    ;;
  friction)
    rm -rf fagg ffull fr_hold fr_load
    "$bin" $gen --max-stress 2e6 --stress-rate 1e9 --relax-time 1e-4 --out fagg --assembly-out fagg/agg --threads 1 --quiet ||
      fail "making the aggregate"
    fload="--assembly-in fagg/agg-compacted.bin $load --friction 0.5"
    "$bin" $fload --out ffull --checkpoint-every 5000 --vtk-every 4000 --threads 1 --quiet || fail "uninterrupted run with friction"
    grep -q '"friction": 0.5' ffull/summary.json || fail "the summary does not report the friction"
    relax=$(sed -n 's/^ *"relax_steps": \([0-9]*\),*$/\1/p' ffull/summary.json)
    [ -n "$relax" ] && [ "$relax" -gt 5000 ] || fail "the hold has no checkpoint (relax_steps '$relax')"
    last=$(ls ffull | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ -n "$last" ] && [ "$last" -gt "$relax" ] || fail "no checkpoint in the loading"
    broken=$(sed -n 's/^ *"broken_bonds_total": \([0-9]*\),*$/\1/p' ffull/summary.json)
    [ -n "$broken" ] && [ "$broken" -gt 0 ] || fail "no bond broke (the history of broken pairs is not exercised)"
    "$bin" --restart ffull/checkpoint-5000.bin --out fr_hold --threads 2 --quiet || fail "restart from the frictional hold"
    compare_runs ffull fr_hold
    "$bin" --restart "ffull/checkpoint-$last.bin" --out fr_load --threads 1 --quiet || fail "restart from the frictional loading"
    compare_runs ffull fr_load
    # the frictionless run of the same aggregate differs (friction acts in this test)
    "$bin" --assembly-in fagg/agg-compacted.bin $load --out fplain --threads 1 --quiet || fail "frictionless run"
    cmp -s ffull/loading.csv fplain/loading.csv && fail "friction changed nothing in the loading"
    # friction at the walls too (--wall-friction): a restart from the loading (2 threads) ends like
    # the uninterrupted run (the walls' contact history is in the checkpoint), and it acts
    rm -rf fwall fw_load
    "$bin" $fload --wall-friction 0.5 --out fwall --checkpoint-every 5000 --threads 1 --quiet || fail "uninterrupted run with wall friction"
    grep -q '"wall_friction": 0.5' fwall/summary.json || fail "the summary does not report the wall friction"
    lastw=$(ls fwall | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
    [ -n "$lastw" ] && [ "$lastw" -gt "$relax" ] || fail "no checkpoint in the loading with wall friction"
    "$bin" --restart "fwall/checkpoint-$lastw.bin" --out fw_load --threads 2 --quiet || fail "restart from the loading with wall friction"
    compare_runs fwall fw_load
    cmp -s ffull/loading.csv fwall/loading.csv && fail "wall friction changed nothing in the loading"
    ;;
  inflation)
    # the aggregate by inflation: restarts from the checkpoint written when the inflation started
    # (the start grid; the inflation is done again from the seed) and from the one of the inflated
    # aggregate (the compaction starts again) end exactly like the uninterrupted run
    infl="--stones 3 --particles 20 --grid-gap 0.02 --generation inflation --inflation-rate 3 --inflation-hold-time 0.02 --compaction-max-time 0.02"
    rm -rf full r_assembled r_inflated
    "$bin" $infl $load --checkpoint-every 100000000 --out full --threads 1 --quiet || fail "inflation run"
    test -s full/checkpoint-assembled.bin || fail "no checkpoint of the assembled aggregate"
    test -s full/checkpoint-inflated.bin || fail "no checkpoint of the inflated aggregate"
    grep -q '"generation_method": "inflation"' full/summary.json || fail "summary does not say inflation"
    "$bin" --restart full/checkpoint-assembled.bin --out r_assembled --quiet || fail "restart from the assembled aggregate"
    compare_runs full r_assembled
    "$bin" --restart full/checkpoint-inflated.bin --out r_inflated --threads 2 --quiet || fail "restart from the inflated aggregate"
    compare_runs full r_inflated
    echo checkpoint-ok
    ;;
  bad_missing)
    expect_refused "--restart" --restart /nonexistent/checkpoint-1.bin
    grep -qF "no such file" err.txt || fail "message does not say 'no such file'"
    ;;
  bad_combined)
    expect_refused "--stones cannot be combined with --restart" --restart whatever.bin --stones 3
    expect_refused "--particles cannot be combined with --restart" --restart whatever.bin --particles 50
    ;;
  bad_foreign)
    crush="$3"
    settle="$4"
    rm -rf crush settle
    # stone_crushing's bonded Simulator has the oedometer's type: refused by the program's sections
    "$crush" --out crush --particles 20 --relax-steps 100 --platen-speed 2 --checkpoint-every 15000 --threads 1 --quiet ||
      fail "stone_crushing run"
    test -s crush/checkpoint-15000.bin || fail "no stone_crushing checkpoint"
    expect_refused "is not a checkpoint of oedometer but of stone_crushing" --restart crush/checkpoint-15000.bin
    "$settle" --out settle --particles 50 --steps 20 --checkpoint-every 10 --threads 1 --quiet || fail "settle run"
    expect_refused "is not a checkpoint of oedometer: it holds a simulation of another configuration" \
      --restart settle/checkpoint-10.bin
    ;;
  *)
    fail "unknown mode $mode"
    ;;
esac
echo checkpoint-ok
