#!/bin/sh
# Smoke test of the sleeper's checkpoints (docs/checkpoint.md).
# Usage: sleeper_checkpoint.sh SLEEPER OEDOMETER
# Runs in the test's working directory; prints "checkpoint-ok" on success.
#   - a tiny bed (6 stones of ~30 particles, compacted) saved with --assembly-out; the bonded
#     phase from it with periodic checkpoints gives the loading.csv of the run without
#     checkpoints (writing checkpoints changes nothing);
#   - restarts from a checkpoint of the settling (at 2 threads) and from the last one, late in
#     the indentation (at 1 thread), end like the uninterrupted run: loading.csv, summary.json
#     (wall times and threads aside), vtk/final.vtu, the VTK series;
#   - SIGTERM during a longer settling: exit 143, a final checkpoint named in the message, no
#     summary; the restart from it ends like the uninterrupted run;
#   - with --friction 0.5 between the bonded stones (SleeperFrictionSim, whose checkpoints hold
#     the contacts' tangential history): the restarts from the settling (2 threads) and from
#     late in the indentation end like the uninterrupted run, which differs from the
#     frictionless one;
#   - refused with exit 2 before anything is written: a parameter flag with --restart, the
#     --assembly-out file, a missing file, a checkpoint of the oedometer (the same Simulator type).
set -u
bin="$1"
oedometer="$2"
export OMP_WAIT_POLICY=PASSIVE

. "$(dirname "$0")/lib.sh"  # fail, stable_summary, compare_summaries, expect_refused

compare_runs() {  # folder of the uninterrupted run, folder of the restarted run
  cmp "$1/loading.csv" "$2/loading.csv" || fail "loading.csv differ ($1, $2)"
  compare_summaries "$1" "$2"
  cmp "$1/vtk/final.vtu" "$2/vtk/final.vtu" || fail "final snapshots differ ($1, $2)"
  cmp "$1/vtk/walls_final.vtu" "$2/vtk/walls_final.vtu" || fail "final wall snapshots differ ($1, $2)"
}

rm -rf bed plain full r_settle r_load sig sigref oed ffull fr_settle fr_load foed
# the bed: ~13 s (making the stones); the bonded phase to 3 % about 17,000 settling and 200,000
# loading steps, about a second
"$bin" --out bed --stones 6 --particles 30 --grid-gap 0.02 --compaction-max-time 0.02 --settle-time 0.005 --max-strain 0.002 \
  --assembly-out bed/bed --threads 1 --quiet || fail "making the bed"
test -s bed/bed-compacted.bin || fail "no bed/bed-compacted.bin"
run="--assembly-in bed/bed-compacted.bin --settle-time 0.005 --max-strain 0.03"
"$bin" $run --out plain --threads 1 --quiet || fail "run without checkpoints"
"$bin" $run --out full --checkpoint-every 5000 --vtk-every 40000 --threads 1 --quiet || fail "run with checkpoints"
cmp plain/loading.csv full/loading.csv || fail "the checkpoints changed loading.csv"
ls full/*.tmp.* 2> /dev/null && fail "temporary files left"
settle=$(sed -n 's/^ *"settle_steps": \([0-9]*\),*$/\1/p' full/summary.json)
[ -n "$settle" ] && [ "$settle" -gt 5000 ] || fail "the settling has no checkpoint (settle_steps '$settle')"
last=$(ls full | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
[ -n "$last" ] && [ "$last" -gt "$settle" ] || fail "no checkpoint in the indentation"
"$bin" --restart full/checkpoint-5000.bin --out r_settle --threads 2 --quiet || fail "restart from the settling"
compare_runs full r_settle
cmp full/vtk/sleeper.pvd r_settle/vtk/sleeper.pvd || fail "VTK collections differ"
snap=$(ls full/vtk | grep '^sleeper_.*\.vtu$' | sort | tail -n 1)
cmp "full/vtk/$snap" "r_settle/vtk/$snap" || fail "last VTK snapshots differ"
cmp full/vtk/settled.vtu r_settle/vtk/settled.vtu || fail "settled snapshots differ"
"$bin" --restart "full/checkpoint-$last.bin" --out r_load --threads 1 --quiet || fail "restart from the indentation"
compare_runs full r_load

# with friction between the bonded stones
"$bin" $run --friction 0.5 --out ffull --checkpoint-every 5000 --threads 1 --quiet || fail "run with friction"
grep -q '"friction": 0.5' ffull/summary.json || fail "the summary does not report the friction"
cmp -s plain/loading.csv ffull/loading.csv && fail "friction changed nothing in the indentation"
flast=$(ls ffull | sed -n 's/^checkpoint-\([0-9]*\)\.bin$/\1/p' | sort -n | tail -n 1)
[ -n "$flast" ] && [ "$flast" -gt "$settle" ] || fail "no checkpoint in the frictional indentation"
"$bin" --restart ffull/checkpoint-5000.bin --out fr_settle --threads 2 --quiet || fail "restart from the frictional settling"
compare_runs ffull fr_settle
"$bin" --restart "ffull/checkpoint-$flast.bin" --out fr_load --threads 1 --quiet || fail "restart from the frictional indentation"
compare_runs ffull fr_load

# SIGTERM during a longer settling (0.2 s at most, about 680,000 steps, some seconds)
long="--assembly-in bed/bed-compacted.bin --settle-time 0.2 --max-strain 0.002"
"$bin" $long --out sig --checkpoint-every 2000 --threads 1 --quiet 2> err.txt &
pid=$!
waited=0
while [ ! -e sig/checkpoint-2000.bin ] && [ "$waited" -lt 3000 ]; do sleep 0.02; waited=$((waited + 1)); done
kill -TERM "$pid" 2> /dev/null || fail "the run ended before the signal (make it longer)"
wait "$pid"
rc=$?
cat err.txt
[ "$rc" -eq 143 ] || fail "exit status $rc after SIGTERM, expected 143"
[ ! -e sig/summary.json ] || fail "an interrupted run wrote a summary"
file=$(sed -n "s/.*checkpoint written to '\([^']*\)'.*/\1/p" err.txt)
[ -n "$file" ] && [ -s "$file" ] || fail "no final checkpoint named in the message"
"$bin" --restart "$file" --checkpoint-every 0 --threads 1 --quiet || fail "restart after SIGTERM"
"$bin" $long --out sigref --threads 1 --quiet || fail "the uninterrupted long run"
cmp sig/loading.csv sigref/loading.csv || fail "loading.csv after SIGTERM and restart differs"
stable_summary sig/summary.json > a.txt
stable_summary sigref/summary.json > b.txt
diff a.txt b.txt || fail "summary after SIGTERM and restart differs"

expect_refused "--strain-rate cannot be combined with --restart" --restart full/checkpoint-5000.bin --strain-rate 2
expect_refused "written by --assembly-out" --restart bed/bed-compacted.bin
expect_refused "--restart" --restart no/such/checkpoint.bin
# a checkpoint of the oedometer's bonded phase from the same bed
"$oedometer" --assembly-in bed/bed-compacted.bin --max-stress 2e6 --stress-rate 1e9 --relax-time 1e-3 --checkpoint-every 2000 \
  --out oed --threads 1 --quiet || fail "oedometer run"
expect_refused "but of oedometer" --restart oed/checkpoint-2000.bin
"$oedometer" --assembly-in bed/bed-compacted.bin --max-stress 2e6 --stress-rate 1e9 --relax-time 1e-3 --checkpoint-every 2000 \
  --friction 0.5 --out foed --threads 1 --quiet || fail "oedometer run with friction"
expect_refused "but of oedometer" --restart foed/checkpoint-2000.bin
echo checkpoint-ok
