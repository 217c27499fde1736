#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Every bundled scene bakes at every quality preset (target rounds, denoising and SH orders
# as each preset has them), and the file it writes reads back.
# Usage: presets_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
for scene in "$SRC"/scenes/*.gltf; do
  name=$(basename "$scene" .gltf)
  sky=()
  case $name in open_sky | sunlit_object | window_room) sky=(--sky 1,1,1) ;; esac
  for q in draft default final; do
    if ! "$PB" -q "$scene" -o "$T/$name.$q.bin" --quality "$q" "${sky[@]}" 2>"$T/err"; then
      fail "$name at $q: $(head -c 300 "$T/err")"
      continue
    fi
    probes=$("$PB" info --json "$T/$name.$q.bin" | python3 -c "import json,sys; print(json.load(sys.stdin)['probe_count'])") ||
      { fail "$name at $q: info cannot read the file"; continue; }
    echo "$name at $q: $probes probes"
  done
done
finish bundled_scenes_every_preset
