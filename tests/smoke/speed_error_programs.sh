#!/bin/sh
# Smoke tests of the programs behind docs/speed-vs-error.md (bench/speed_vs_error.sh).
# Usage: speed_error_programs.sh MODE PROGRAM. Runs in the test's working directory; prints
# "speed-error-ok" on success.
#   collision_physics  two-sphere collisions against the exact law of contact/restitution.hpp:
#                      at 0.05 of the pair's critical step the mean restitution (e = 0.5) is within
#                      1 % of e and the contact time within 2 % of the exact duration; without
#                      damping (e = 1) the restitution is within 1e-4 and the contact time within
#                      1e-3 (the undamped error is second order in the step); the float build of
#                      the same collision agrees with double within 0.1 %
#   collision_bad      bad input: exit 2 and a message naming the flag
#   settle_float       settle --scalar float runs, says so in the summary, and a restart from its
#                      checkpoint (read as float) ends with the same packing as the uninterrupted run
#   stone_sweep_bad    stone_sweep refuses a malformed --settings list (also an unknown time-step method)
set -u
mode="$1"
prog="$2"
export OMP_WAIT_POLICY=PASSIVE
bin="$prog"  # for expect_refused
. "$(dirname "$0")/lib.sh"  # fail, expect_refused
# value of a numeric key of a flat summary.json
key() { sed -n "s/^ *\"$2\": *\([-+0-9.eE]*\),*$/\1/p" "$1"; }
# |a| <= b
within() { awk -v a="$1" -v b="$2" 'BEGIN { if (a < 0) a = -a; exit !(a <= b) }'; }

case "$mode" in
  collision_physics)
    rm -rf d e f
    "$prog" --dt-fraction 0.05 --out d --quiet || fail "collision (e = 0.5) failed"
    "$prog" --dt-fraction 0.05 --restitution 1 --out e --quiet || fail "collision (e = 1) failed"
    "$prog" --dt-fraction 0.05 --scalar float --out f --quiet || fail "collision (float) failed"
    er=$(key d/summary.json restitution_error_mean); et=$(key d/summary.json contact_time_error_mean)
    echo "e = 0.5: restitution error $er, contact time error $et"
    within "$er" 0.01 || fail "restitution error $er above 1 %"
    within "$et" 0.02 || fail "contact time error $et above 2 %"
    er=$(key e/summary.json restitution_error_mean); et=$(key e/summary.json contact_time_error_mean)
    echo "e = 1: restitution error $er, contact time error $et"
    within "$er" 1e-4 || fail "undamped restitution error $er above 1e-4"
    within "$et" 1e-3 || fail "undamped contact time error $et above 1e-3"
    ed=$(key d/summary.json restitution_mean); ef=$(key f/summary.json restitution_mean)
    within "$(awk -v a="$ef" -v b="$ed" 'BEGIN { print a / b - 1 }')" 1e-3 || fail "float restitution $ef differs from double $ed"
    grep -q '"scalar": "float"' f/summary.json || fail "the float run does not say float"
    ;;
  collision_bad)
    expect_refused "--restitution" --restitution 1.5
    expect_refused "--dt-fraction" --dt-fraction 2
    expect_refused "--scalar" --scalar half
    expect_refused "did you mean '--speed'" --speeed 1
    ;;
  settle_float)
    rm -rf full part
    "$prog" --scalar float --particles 300 --steps 2000 --threads 1 --out full --quiet || fail "float settle failed"
    grep -q '"scalar": "float"' full/summary.json || fail "the summary does not say float"
    "$prog" --scalar float --particles 300 --steps 2000 --threads 1 --checkpoint-every 1000 --out part --quiet || fail "float settle with checkpoints failed"
    "$prog" --restart part/checkpoint-1000.bin --out resumed --quiet || fail "restart of a float checkpoint failed"
    grep -q '"scalar": "float"' resumed/summary.json || fail "the restarted run is not float"
    cmp full/packing.txt resumed/packing.txt || fail "restarted float run ends elsewhere"
    ;;
  stone_sweep_bad)
    expect_refused "--settings" --settings 0.5
    expect_refused "--settings" --settings 1.5:0.2
    expect_refused "--settings" --settings 0.5:-1
    expect_refused "--settings" --settings 0.5:0.2:fast
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo speed-error-ok
