#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The generated 10M-triangle hall, scaled to 4.5M triangles, at a 1 m finest spacing: its
# default placement must go through (a --dry-run: import, BVH, placement, a calibration bake).
# The adaptive placement refused it ("touches too many cells"), and the full hall at every
# spacing the scale table uses: its fixed budget of 200M cell visits did not grow with the
# mesh, whose small triangles each visit ~27 cells a pass.
# Usage: scale_smoke_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
PY=/usr/bin/python3
if ! "$PY" -c 'import numpy' 2>/dev/null; then echo "SKIP: $PY has no numpy"; exit 77; fi

"$PY" "$SRC/scripts/make_scale_scenes.py" --out "$T" --rooms 2 --dense-quads 1500 >"$T/make.log" 2>&1 ||
  fail "make_scale_scenes.py: $(tail -1 "$T/make.log")"
"$PB" "$T/dense.gltf" -o "$T/probes.bin" --dry-run --spacing 1.0 >"$T/dry.json" 2>"$T/err"
rc=$?
if [ $rc -ne 0 ]; then
  fail "dry run of a 4.5M-triangle hall: exit $rc: $(tail -1 "$T/err")"
else
  "$PY" - "$T/dry.json" <<'PY' || fail "dry run report"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["triangles"] > 4_000_000, d["triangles"]
assert d["probes"] > 1000, d["probes"]
print(f'{d["triangles"]:,} triangles: {d["probes"]:,} probes placed, estimate {d["memory"]["estimate_bytes"] / 1e9:.2f} GB')
PY
fi
[ -e "$T/probes.bin" ] && fail "a dry run wrote the probe file"
finish scale_smoke
