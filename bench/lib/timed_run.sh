# Sourced by the bench/*speed_vs_error.sh scripts that run one program per setting.
# Needs: $out (run folder), $resume (1 = keep finished runs).
# run NAME -- command...: runs the command with --out $out/NAME --quiet, /usr/bin/time's
# "wall user sys" in $out/NAME/time.txt, the exit status in rc.txt; a failed run keeps no summary.
run() {
  local name="$1"
  shift 2
  local dir="$out/$name"
  if [[ "$resume" == 1 && -s "$dir/time.txt" ]]; then return 0; fi
  mkdir -p "$dir"
  echo "== $name" >&2
  local rc=0
  /usr/bin/time -f "%e %U %S" -o "$dir/time.txt.tmp" "$@" --out "$dir" --quiet > "$dir/stdout.txt" 2> "$dir/stderr.txt" || rc=$?
  echo "$rc" > "$dir/rc.txt"
  [[ "$rc" == 0 ]] || { echo "   failed with exit status $rc: $(tail -1 "$dir/stderr.txt")" >&2; rm -f "$dir/summary.json"; }
  tail -1 "$dir/time.txt.tmp" > "$dir/time.txt"
  rm -f "$dir/time.txt.tmp"
}
