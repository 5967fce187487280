#!/bin/sh
# Triaxial tests of several aggregates (docs/aggregate-triaxial.md), two at a time, one thread
# each, then the table and figure of scripts/plot_aggregate_triaxial.py.
#
#   scripts/aggregate_triaxial_series.sh OUT LABEL=AGGREGATE_FILE [LABEL=AGGREGATE_FILE ...]
#
# Environment (defaults): BIN (build/examples/aggregate_triaxial), RATE (0.25 1/s), CONF (1e5 Pa),
# MAX_STRAIN (0.1), JOBS (2), EXTRA (more aggregate_triaxial flags, e.g. "--contact-overlap 1e-2"),
# BAND (0.03-0.1: the strain band whose angle is averaged over the runs).
# Writes OUT/LABEL/ (each run's triaxial.csv, summary.json, log.txt), OUT/table.txt, OUT/triaxial.png
# and OUT/machine.txt (host, CPU, commit, flags, date).
set -eu
[ $# -ge 2 ] || { echo "usage: $0 OUT LABEL=AGGREGATE_FILE [...]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
BIN=${BIN:-$here/../build/examples/aggregate_triaxial}
RATE=${RATE:-0.25}
CONF=${CONF:-1e5}
MAX_STRAIN=${MAX_STRAIN:-0.1}
JOBS=${JOBS:-2}
EXTRA=${EXTRA:-}
BAND=${BAND:-0.03-0.1}
OUT=$1
shift
[ -x "$BIN" ] || { echo "$0: no program $BIN (build it, or set BIN)" >&2; exit 2; }
mkdir -p "$OUT"
for spec in "$@"; do
  case $spec in *=*) ;; *) echo "$0: '$spec' is not LABEL=AGGREGATE_FILE" >&2; exit 2 ;; esac
  [ -f "${spec#*=}" ] || { echo "$0: no aggregate file ${spec#*=}" >&2; exit 2; }
done
{
  echo "host: $(hostname), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
  echo "commit: $(git -C "$here/.." rev-parse --short HEAD 2>/dev/null || echo unknown)$(git -C "$here/.." diff --quiet 2>/dev/null || echo -dirty)"
  echo "program: $BIN"
  echo "flags: --confinement $CONF --strain-rate $RATE --max-strain $MAX_STRAIN --threads 1 $EXTRA"
  echo "started: $(date -u '+%Y-%m-%d %H:%M UTC'), $JOBS runs at a time"
} > "$OUT/machine.txt"
for spec in "$@"; do echo "$spec"; done |
  OMP_WAIT_POLICY=PASSIVE xargs -P "$JOBS" -I{} sh -c '
    spec="{}"; label=${spec%%=*}; file=${spec#*=}
    mkdir -p "$0/$label"
    "$1" --assembly-in "$file" --out "$0/$label" --confinement "$2" --strain-rate "$3" --max-strain "$4" --threads 1 $5 \
      > "$0/$label/log.txt" 2>&1 || { echo "run $label failed, see $0/$label/log.txt" >&2; exit 1; }
    tail -n 1 "$0/$label/log.txt"' "$OUT" "$BIN" "$CONF" "$RATE" "$MAX_STRAIN" "$EXTRA"
echo "finished: $(date -u '+%Y-%m-%d %H:%M UTC')" >> "$OUT/machine.txt"
args=""
for spec in "$@"; do args="$args ${spec%%=*}=$OUT/${spec%%=*}"; done
# shellcheck disable=SC2086
/usr/bin/python3 "$here/plot_aggregate_triaxial.py" $args --out "$OUT/triaxial.png" --bands-summary "$BAND" \
  --note "$(head -n 4 "$OUT/machine.txt" | tr '\n' ';')" | tee "$OUT/table.txt"
