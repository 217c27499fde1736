#!/usr/bin/env bash
# The project's own malformed corpus (tests/malformed, written by scripts/make_malformed.py):
# every file must give its documented exit code, exactly one stderr line that names the file
# and contains the expected text (a JSON pointer or the cause), and no output file.
set -u
PROBEBAKE="$1"
SRC="$2"
DIR="$SRC/tests/malformed"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0
count=0
while IFS='|' read -r name code needle args; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  count=$((count + 1))
  # shellcheck disable=SC2086
  "$PROBEBAKE" -q "$DIR/$name" -o "$WORK/out.bin" --report "$WORK/report.json" \
      --debug-dir "$WORK/debug" $args >"$WORK/stdout" 2>"$WORK/stderr"
  rc=$?
  lines=$(wc -l <"$WORK/stderr")
  problem=""
  if [[ $rc -ne $code ]]; then problem="exit $rc, expected $code"
  elif [[ $lines -ne 1 ]]; then problem="$lines stderr lines, expected 1"
  elif ! grep -qF -- "$name" "$WORK/stderr" && [[ "$needle" != --* ]]; then problem="the error does not name the file"
  elif ! grep -qF -- "$needle" "$WORK/stderr"; then problem="the error lacks '$needle'"
  elif [[ -e "$WORK/out.bin" || -e "$WORK/report.json" || -e "$WORK/debug" ]]; then problem="an output was written"
  fi
  if [[ -n "$problem" ]]; then
    echo "FAIL $name: $problem"
    sed 's/^/    /' "$WORK/stderr"
    failures=$((failures + 1))
  fi
  rm -rf "$WORK/out.bin" "$WORK/report.json" "$WORK/debug"
done <"$DIR/EXPECTED"
echo "malformed corpus: $count files, $failures failures"
[[ $count -gt 30 && $failures -eq 0 ]]
