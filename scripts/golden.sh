#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Golden regression: tests/golden/<case>/ holds `cmd` (the bake's arguments, paths relative to
# the repository), `thresholds` and reference/ (probes.bin and the debug EXRs). This reruns
# every case (or the named ones) and compares each output with its reference:
#   byte-identical -> "identical" (what a same-machine rerun gives: the bake is deterministic);
#   otherwise      -> probes.bin with `probebake compare`, EXRs with OpenImageIO's idiff, at
#                     the case's cross-machine thresholds (docs/runtime_and_outputs.md "Golden tests").
# --exact fails on any byte difference; --update rewrites the references from this build.
# Env: PROBEBAKE (default build/apps/probebake), GOLDEN_ARGS_SED (a sed script applied to the
# arguments, for tests that check a changed input fails).
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PB=${PROBEBAKE:-$ROOT/build/apps/probebake}
mode=compare
cases=()
for a in "$@"; do
  case $a in
    --update) mode=update ;;
    --exact) mode=exact ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) cases+=("$a") ;;
  esac
done
[ ${#cases[@]} -gt 0 ] || for d in "$ROOT"/tests/golden/*/; do cases+=("$(basename "$d")"); done
command -v idiff >/dev/null || { echo "golden: idiff (openimageio-tools) is missing"; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failed=0
for c in "${cases[@]}"; do
  dir="$ROOT/tests/golden/$c"
  [ -f "$dir/cmd" ] || { echo "golden: no case '$c'"; failed=$((failed + 1)); continue; }
  args=$(grep -v '^#' "$dir/cmd" | tr '\n' ' ')
  [ -n "${GOLDEN_ARGS_SED:-}" ] && args=$(printf '%s' "$args" | sed "$GOLDEN_ARGS_SED")
  out="$WORK/$c"
  mkdir -p "$out"
  # shellcheck disable=SC2086
  if ! (cd "$ROOT" && "$PB" -q $args -o "$out/probes.bin" --debug-dir "$out/debug") 2>"$out/err"; then
    echo "FAIL $c: the bake failed: $(head -c 300 "$out/err")"
    failed=$((failed + 1))
    continue
  fi
  if [ $mode = update ]; then
    rm -rf "$dir/reference" && mkdir -p "$dir/reference"
    cp "$out/probes.bin" "$out"/debug/*.exr "$dir/reference/"
    echo "updated $c: $(cd "$dir/reference" && ls | tr '\n' ' ')"
    continue
  fi
  # Thresholds (cross-machine): probes_fail, probes_failpercent, image_fail, image_failpercent,
  # image_hardfail.
  probes_fail=0.002 probes_failpercent=0 image_fail=0.002 image_failpercent=0.05 image_hardfail=1
  # shellcheck disable=SC1091
  [ -f "$dir/thresholds" ] && . "$dir/thresholds"
  for ref in "$dir"/reference/*; do
    name=$(basename "$ref")
    got="$out/$name"
    [ "$name" = probes.bin ] || got="$out/debug/$name"
    if [ ! -f "$got" ]; then echo "FAIL $c/$name: not written"; failed=$((failed + 1)); continue; fi
    if cmp -s "$ref" "$got"; then echo "identical $c/$name"; continue; fi
    if [ $mode = exact ]; then echo "FAIL $c/$name: bytes differ (--exact)"; failed=$((failed + 1)); continue; fi
    if [ "$name" = probes.bin ]; then
      report=$("$PB" compare "$ref" "$got" --fail "$probes_fail" --failpercent "$probes_failpercent" --show 3)
    else
      report=$(idiff -fail "$image_fail" -failpercent "$image_failpercent" -hardfail "$image_hardfail" "$ref" "$got")
    fi
    rc=$?
    if [ $rc -ge 2 ]; then
      echo "FAIL $c/$name (beyond the case's thresholds):"
      printf '%s\n' "$report" | sed 's/^/    /'
      failed=$((failed + 1))
    else
      echo "within thresholds $c/$name: $(printf '%s\n' "$report" | grep -m1 -E 'worst|Max error' | sed 's/^ *//')"
    fi
  done
done
[ $mode = update ] && exit $failed
echo "golden: ${#cases[@]} cases, $failed failing outputs"
[ $failed -eq 0 ]
