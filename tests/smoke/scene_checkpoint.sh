#!/bin/sh
# Smoke tests of the checkpoints of rock_test and stone_crushing (docs/checkpoint.md).
# Usage: scene_checkpoint.sh PROGRAM BINARY MODE, PROGRAM = rock_test or stone_crushing.
# Runs in the test's working directory; prints "checkpoint-ok" on success.
#   restart        an uninterrupted run with periodic checkpoints (at 1 thread), restarted at 1
#                  thread from a checkpoint of the relaxation and at 2 from the last one: summary
#                  (timings and threads aside), CSV files and VTK output must equal
#   restart_triaxial  (rock_test) the same for a triaxial test (servo-controlled lateral planes)
#   restart_shear  (rock_test) the same with shear bonds and friction (beyond the seed: the
#                  checkpoint holds the bonds' elongations and the contacts' history)
#   sigterm        SIGTERM during the run (after its first periodic checkpoint): exit 143, a final
#                  checkpoint named in the message, no summary; a restart from it finishes the run
#                  (rock_test: with the summary and CSV files of the uninterrupted run)
#   bad_missing    --restart of a missing file: exit 2, a message naming --restart, no output folder
#   bad_combined   --restart with a parameter flag: exit 2, a message naming that flag
#   refused        rock_test --test friction / stone_crushing --stones 3 with --checkpoint-every:
#                  exit 2 with a message saying why
#   resume_series  (stone_crushing) a series of 2 stones; with one stone's folder and the series
#                  files removed, --resume-series reruns only that stone and gives the same series
set -u
program="$1"
bin="$2"
mode="$3"
export OMP_WAIT_POLICY=PASSIVE

. "$(dirname "$0")/lib.sh"  # fail, stable_summary, compare_summaries, expect_refused

case "$program" in
  rock_test)
    # a 6 mm prism of ~110 particles, failing after ~60000 loading steps (~2 s)
    args="--test uniaxial --width 0.006 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 40"
    csvs="stress_strain.csv breaks.csv"
    vtk_base=rock_test
    walls_base=rock_test_walls
    every=5000
    ;;
  stone_crushing)
    # a stone of ~110 particles, ~4100 loading steps at the default (spectral) step (making the
    # stone takes most of the time)
    args="--particles 100 --platen-speed 0.5"
    csvs="force_displacement.csv breaks.csv"
    vtk_base=stone_crushing
    walls_base=platens
    every=500  # the bonds break within the last ~500 steps
    ;;
  *) fail "unknown program $program" ;;
esac

compare_runs() {  # folder of the uninterrupted run, folder of the restarted run
  for f in $csvs; do cmp "$1/$f" "$2/$f" || fail "$f differ ($1, $2)"; done
  compare_summaries "$1" "$2"
}

compare_vtk() {  # the same, VTK output; a third argument "final": only the end state (a restart
                 # into another folder after the last snapshot of the series writes no series)
  if [ "${3:-}" != final ]; then
    for base in "$vtk_base" "$walls_base"; do  # the particles, the walls
      cmp "$1/vtk/$base.pvd" "$2/vtk/$base.pvd" || fail "VTK collections $base differ ($1, $2)"
      snap=$(ls "$1/vtk" | grep "^${base}_[0-9]*\.vtu$" | sort | tail -n 1)
      [ -n "$snap" ] || fail "no VTK snapshots $base in $1/vtk"
      cmp "$1/vtk/$snap" "$2/vtk/$snap" || fail "last VTK snapshots $base differ ($1, $2)"
    done
  fi
  if [ "$program" = stone_crushing ]; then
    cmp "$1/vtk/stone_final.vtu" "$2/vtk/stone_final.vtu" || fail "final stone snapshots differ ($1, $2)"
    cmp "$1/vtk/platens_final.vtu" "$2/vtk/platens_final.vtu" || fail "final platen snapshots differ ($1, $2)"
  fi
}

restart_test() {
  rm -rf full resumed_relax resumed_load
  # relaxation of 5500 steps: checkpoint 5000 is in it, the last one late in the loading (after
  # the first bond breaks, so that the restart rewrites rows of breaks.csv from the saved log)
  "$bin" $args --relax-steps 5500 --out full --checkpoint-every $every --vtk-every 2000 --threads 1 --quiet ||
    fail "uninterrupted run"
  last=$(ls full | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
  test -s full/checkpoint-5000.bin || fail "no full/checkpoint-5000.bin"
  [ -n "$last" ] && [ "$last" -gt 5500 ] || fail "no checkpoint in the loading"
  ls full/*.tmp.* 2> /dev/null && fail "temporary files left"
  "$bin" --restart full/checkpoint-5000.bin --out resumed_relax --threads 1 --quiet || fail "restart from the relaxation"
  compare_runs full resumed_relax
  compare_vtk full resumed_relax
  "$bin" --restart "full/checkpoint-$last.bin" --out resumed_load --threads 2 --quiet || fail "restart from the loading"
  compare_runs full resumed_load
  compare_vtk full resumed_load final
}

case "$mode" in
  restart)
    restart_test
    ;;
  restart_triaxial)
    [ "$program" = rock_test ] || fail "restart_triaxial is a rock_test mode"
    args="--test triaxial --confinement 5e6 --width 0.006 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 40"
    restart_test
    ;;
  restart_shear)
    [ "$program" = rock_test ] || fail "restart_shear is a rock_test mode"
    # 10 1/s: the shear-bond specimen fails after ~4000 loading steps at 40 1/s, before a second checkpoint
    args="--test uniaxial --width 0.006 --radius-min 0.6e-3 --radius-max 1.0e-3 --strain-rate 10 --time-step-method guard"
    args="$args --bond-shear-stiffness-ratio 0.3 --bond-cohesion-ratio 0.3 --bond-friction 0.5 --friction 0.5"
    restart_test
    grep -q '"shear_breaks": [1-9]' full/summary.json || fail "no shear breaks in the shear-bond run"
    ;;
  sigterm)
    rm -rf sig ref
    # a long relaxation so that the signal surely comes during the run
    long="--relax-steps 50000"
    "$bin" $args $long --out sig --checkpoint-every 1000 --threads 1 --quiet 2> err.txt &
    pid=$!
    # signal once the loop runs for sure: at the first periodic checkpoint, 120 s at most
    waited=0
    while [ ! -e sig/checkpoint-1000.bin ] && [ "$waited" -lt 1200 ]; do sleep 0.1; waited=$((waited + 1)); done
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
    "$bin" --restart "$ck" --threads 1 --quiet || fail "restart from $ck"
    test -s sig/summary.json || fail "the restarted run wrote no summary"
    grep -q '"stopped_by"' sig/summary.json || fail "the restarted run's summary has no stopped_by"
    if [ "$program" = rock_test ]; then
      # cheap here (making a stone is not): the restart from the signal's step equals the uninterrupted run
      "$bin" $args $long --out ref --threads 1 --quiet || fail "uninterrupted reference run"
      compare_runs ref sig
    fi
    ;;
  bad_missing)
    expect_refused "--restart" --restart /nonexistent/checkpoint-1.bin
    grep -qF "no such file" err.txt || fail "message does not say 'no such file'"
    ;;
  bad_combined)
    if [ "$program" = rock_test ]; then
      expect_refused "--width cannot be combined with --restart" --restart whatever.bin --width 0.01
    else
      expect_refused "--particles cannot be combined with --restart" --restart whatever.bin --particles 300
    fi
    ;;
  refused)
    if [ "$program" = rock_test ]; then
      expect_refused "--test friction" --test friction --checkpoint-every 1000
    else
      expect_refused "--resume-series" --stones 3 --checkpoint-every 1000
      expect_refused "--restart" --particles 100 --resume-series
    fi
    ;;
  resume_series)
    [ "$program" = stone_crushing ] || fail "resume_series is a stone_crushing mode"
    rm -rf series partial
    "$bin" $args --relax-steps 300 --stones 2 --out series --threads 2 --quiet || fail "uninterrupted series"
    mkdir partial
    cp -R series/stone_00 partial/
    # stone_01 as an interrupted series leaves it: a folder without summary.json
    mkdir partial/stone_01
    "$bin" $args --relax-steps 300 --stones 2 --out partial --threads 2 --resume-series 2> err.txt > /dev/null ||
      { cat err.txt; fail "resumed series"; }
    cat err.txt
    grep -qF "stone 0 (" err.txt && grep -F "stone 0 (" err.txt | grep -qF "kept from" || fail "stone 0 was not kept"
    cmp series/stone_00/summary.json partial/stone_00/summary.json || fail "the kept stone's summary changed"
    stable_summary series/stone_01/summary.json > a.txt
    stable_summary partial/stone_01/summary.json > b.txt
    diff a.txt b.txt || fail "the rerun stone differs"
    stable_summary series/summary.json > a.txt
    stable_summary partial/summary.json > b.txt
    diff a.txt b.txt || fail "series summaries differ"
    cmp series/weibull.csv partial/weibull.csv || fail "weibull.csv differ"
    # series.csv: the same but for the wall_seconds column (the last)
    sed 's/,[^,]*$//' series/series.csv > a.txt
    sed 's/,[^,]*$//' partial/series.csv > b.txt
    cmp a.txt b.txt || fail "series.csv differ"
    ;;
  *)
    fail "unknown mode $mode"
    ;;
esac
echo checkpoint-ok
