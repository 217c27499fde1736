#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Optional: every real scene in the team's shared folder either bakes or stops with a
# documented exit code and one error line -- never a signal or a hang. Skips (77) when the
# folder is absent, as in any clone outside the team's workspace.
# Usage: shared_scenes_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
SHARED=${PROBEBAKE_SHARED_DIR:-$SRC/../shared}
[ -d "$SHARED/scenes" ] || { echo "no shared scenes at $SHARED: skipped"; exit 77; }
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

# The real scenes' counts against shared/scenes/README.md (read with tinygltf 2.7): triangles
# reached from the default scene (kept + dropped), punctual lights by type, emissive or not.
# file | triangles | point spot directional | emissive triangles > 0
check() {
  "$PB" -q "$SHARED/scenes/$1" -o "$T/c.bin" --samples 4 --report "$T/c.json" 2>"$T/err" || {
    echo "FAIL: $1 did not bake: $(head -c 300 "$T/err")"; fails=$((fails + 1)); return; }
  got=$(python3 -c "import json,sys; c=json.load(open('$T/c.json'))['scene_counts']; l=c['lights']
print(c['triangles_kept']+c['triangles_dropped_degenerate']+c['triangles_dropped_non_finite'],
      l['point'], l['spot'], l['directional'], int(c['emissive_triangles'] > 0))")
  if [ "$got" != "$2" ]; then echo "FAIL: $1 counts '$got', README says '$2'"; fails=$((fails + 1))
  else echo "counts ok: $1: $got"; fi
}
check cornell-box-bevy/CornellBox.glb "36 0 0 0 1"
check pccm-room-pointlight-bevy/PCCMExample.glb "12 1 0 0 0"
check spotlights-animated-bevy/animated_camera_and_light.glb "448 0 3 0 0"
check depth-of-field-emissive-bevy/DepthOfFieldExample.glb "10610 0 0 1 1"
check flight-helmet-bevy/FlightHelmet.gltf "94722 0 0 0 0"
check zdm2-multiroom-godot/zdm2.glb "58772 0 0 0 0"
check living-room-godot/living_room.glb "5088 0 0 0 0"
check truck-town-webp-godot/town_model.gltf "30477 0 0 0 0"
# zdm2 (white, lit by the sky through openings, 58k triangles of brushwork): 15% of the
# radiance cache's gathers hit a point that cannot read its cell (none of the cell's groups is
# seen from there). Those reads go on as paths; before they did, they brought no light and the
# default file came out 10.7% RMS dark at held-out points. Now the cache stays on, loses
# almost nothing, and the default file is as good as with full paths (0.97% RMS).
"$PB" "$SHARED/scenes/zdm2-multiroom-godot/zdm2.glb" --sky 1,1,1 --target-error 0 \
  -o "$T/z.bin" 2>"$T/z.err" || { echo "FAIL: zdm2 did not bake"; fails=$((fails + 1)); }
grep -q "radiance cache: [0-9]* cells, .*% of reads continued, 0\.[0-9]*% lost" "$T/z.err" ||
  { echo "FAIL: zdm2's radiance cache: $(grep 'radiance cache' "$T/z.err")"; fails=$((fails + 1)); }
"$PB" evaluate "$T/z.bin" "$SHARED/scenes/zdm2-multiroom-godot/zdm2.glb" --sky 1,1,1 \
  --count 128 --json "$T/z.json" >/dev/null 2>&1 || { echo "FAIL: zdm2 evaluate"; fails=$((fails + 1)); }
python3 -c "import json,sys; r=json.load(open('$T/z.json'))['rms']; print('zdm2 end-to-end RMS', r)
sys.exit(0 if r < 0.02 else 1)" || { echo "FAIL: zdm2's default file is over 2% RMS"; fails=$((fails + 1)); }
finish "shared scenes"

