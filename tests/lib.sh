# SPDX-License-Identifier: AGPL-3.0-or-later
# Sourced by the shell tests, with the test's own arguments: probebake's path, then the source
# tree. Sets PB (absolute), SRC, T (a scratch folder removed on exit), fails and fail(),
# external_buffer_scene, and `finish NAME`, which prints the outcome and exits non-zero on any
# failure.
set -uo pipefail
PB=$(realpath "$1")
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0

fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# The bundled furnace box with its buffer in a file of its own: scene.gltf and scene.bin in the
# current folder (an input the import reads beside the scene).
external_buffer_scene() {
  /usr/bin/python3 - "$SRC/scenes/furnace_box.gltf" <<'PY'
import base64, json, sys
g = json.load(open(sys.argv[1]))
b = g["buffers"][0]
open("scene.bin", "wb").write(base64.b64decode(b["uri"].split(",", 1)[1]))
b["uri"] = "scene.bin"
json.dump(g, open("scene.gltf", "w"))
PY
}

finish() {
  if [ "$fails" -gt 0 ]; then
    echo "$1: $fails failure(s)"
    exit 1
  fi
  echo "$1: all checks passed"
  exit 0
}
