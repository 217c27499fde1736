#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Refactor check: bakes every bundled scene under a spread of settings (default bake, priority,
# evaluation, feedback, dering, float16, debug probes, reference atlas, report) at 1 and 2
# threads with probebake binary A and binary B, and fails on any byte that differs. The
# report's timing and peak-memory fields (which vary run to run) are the only ones removed.
# With --settings-may-change first, a change to the probe file's provenance is allowed: probe
# files must match in every chunk but META (whose changed keys are listed) and EXRs in their
# pixels (scripts/same_but_settings.py).
#   scripts/same_bytes.sh [--settings-may-change] OLD_PROBEBAKE NEW_PROBEBAKE [scene ...]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
settings_may_change=0
if [ "${1:-}" = "--settings-may-change" ]; then settings_may_change=1; shift; fi
A=$(realpath "$1") B=$(realpath "$2"); shift 2
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=("$ROOT"/scenes/*.gltf)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
variants=(
  "--samples 64"
  "--max-samples 512 --min-samples 64"
  "--samples 64 --adaptive-levels 1 --prune-error 0.05 --refine-error 0.2 --evaluate 64 --max-probes 3000"
  "--samples 32 --feedback-passes 2 --dering --sh-half --visibility-resolution 4"
  "--min-samples 32 --max-samples 256 --estimator nee --clamp 50 --debug-probe 0 --debug-probe 1 --png --view auto"
  "--samples 16 --no-validity --estimator plain --spacing 0.4"
)
fail=0 n=0
run() {  # bin out args...
  local bin=$1 out=$2; shift 2
  mkdir -p "$out"
  (cd "$ROOT" && "$bin" -q "$@" -o "$out/probes.bin" --debug-dir "$out/debug" \
      --report "$out/report.json") >"$out/stdout" 2>"$out/stderr"
  echo "rc=$?" >>"$out/stdout"
  [ -f "$out/report.json" ] && sed -i -E '/"(seconds|total_seconds|peak_bytes)":/d' "$out/report.json"
}
for scene in "${scenes[@]}"; do
  for v in "${!variants[@]}"; do
    for t in 1 2; do
      # shellcheck disable=SC2086
      args=("$scene" ${variants[$v]} --threads "$t")
      run "$A" "$WORK/a" "${args[@]}"
      run "$B" "$WORK/b" "${args[@]}"
      n=$((n + 1))
      if [ $settings_may_change -eq 1 ] && ! diff -r "$WORK/a" "$WORK/b" >/dev/null; then
        if ! python3 "$ROOT/scripts/same_but_settings.py" "$WORK/a" "$WORK/b" >"$WORK/why"; then
          echo "DIFFER $(basename "$scene") [${variants[$v]}] threads $t:"; cat "$WORK/why"
          fail=$((fail + 1))
        else
          sort -u "$WORK/why" >>"$WORK/keys"
        fi
      elif ! diff -r "$WORK/a" "$WORK/b" >/dev/null; then
        echo "DIFFER $(basename "$scene") [${variants[$v]}] threads $t:"
        diff -rq "$WORK/a" "$WORK/b" | sed 's/^/    /'
        fail=$((fail + 1))
      fi
      rm -rf "$WORK/a" "$WORK/b"
    done
  done
done
[ -f "$WORK/keys" ] && sort -u "$WORK/keys"
echo "same_bytes: $n runs, $fail differing"
[ $fail -eq 0 ]
