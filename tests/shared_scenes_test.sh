#!/usr/bin/env bash
# Optional: every real scene in the team's shared folder either bakes or stops with a
# documented exit code and one error line -- never a signal or a hang. Skips (77) when the
# folder is absent, as in any clone outside the team's workspace.
# Usage: shared_scenes_test.sh path/to/probebake path/to/source
set -uo pipefail
PB=$1
SRC=$2
SHARED=${PROBEBAKE_SHARED_DIR:-$SRC/../shared}
[ -d "$SHARED/scenes" ] || { echo "no shared scenes at $SHARED: skipped"; exit 77; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
while IFS= read -r -d '' f; do
  timeout 300 "$PB" -q "$f" -o "$T/p.bin" --samples 4 2>"$T/err"
  rc=$?
  case $rc in
    0|65|69|74) ;;
    *) echo "FAIL: $f -> exit $rc: $(head -c 300 "$T/err")"; fails=$((fails + 1)); continue ;;
  esac
  if [ $rc -ne 0 ] && [ "$(wc -l <"$T/err")" -ne 1 ]; then
    echo "FAIL: $f -> $(wc -l <"$T/err") stderr lines"; fails=$((fails + 1))
  fi
  printf '%3d %s %s\n' "$rc" "${f#$SHARED/scenes/}" "$(head -c 160 "$T/err")"
done < <(find "$SHARED/scenes" \( -name '*.gltf' -o -name '*.glb' \) -print0 | sort -z)
[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
