#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The command-line contract (README "Exit codes"): exit codes, one-line errors on stderr that
# name the file, no partial output, earlier output intact, identical bytes for any threads.
# Usage: cli_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"

# expect CODE NEEDLE -- command...: exit code CODE, exactly one 'error: ' line on stderr that
# contains NEEDLE, nothing on stdout; other stderr lines only stage lines or warnings. With
# -q added, the error line is all of stderr.
expect() {
  local code=$1 needle=$2
  shift 3
  "$@" >"$T/stdout" 2>"$T/stderr"
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "$* -> exit $rc, expected $code ($(head -c 300 "$T/stderr"))"
  [ "$(grep -c '^error: ' "$T/stderr")" -eq 1 ] || fail "$* -> not one error line: $(head -c 300 "$T/stderr")"
  grep -vqE '^(error|warning|probebake): ' "$T/stderr" && fail "$* -> unexpected stderr: $(cat "$T/stderr")"
  grep '^error: ' "$T/stderr" | grep -qF -- "$needle" || fail "$* -> error lacks '$needle': $(cat "$T/stderr")"
  [ -s "$T/stdout" ] && fail "$* -> wrote to stdout"
  if [ "$1" = "$PB" ] && [ "${2:-}" != info ] && [ $# -gt 1 ]; then
    "$@" -q >/dev/null 2>"$T/stderr_q"
    [ "$(wc -l <"$T/stderr_q")" -eq 1 ] || fail "$* -q -> stderr is not one line: $(cat "$T/stderr_q")"
  fi
}

# --help and --version: stdout, exit 0.
"$PB" --help >"$T/out" 2>"$T/err" || fail "--help exit $?"
grep -q -- "--positions" "$T/out" || fail "--help lacks --positions"
[ -s "$T/err" ] && fail "--help wrote to stderr"
"$PB" --version | grep -q '^probebake [0-9]' || fail "--version"

# Usage errors: 64.
expect 64 "scene" -- "$PB"
expect 64 "--sky" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" --sky 1,2
expect 64 "--bogus" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" --bogus

# Light bake modes (docs/scenes_and_placement.md "Light bake modes"): a bad rule is a usage
# error; a sun baked `indirect` leaves no lobe, light read at the point or shadow map, says so
# in META, the report and the exports, and evaluate's truth leaves its direct light out too.
SUN="$SRC/scenes/sunlit_object.gltf"
expect 64 "--light-bake 'sun'" -- "$PB" "$SUN" -o "$T/lb.bin" --light-bake sun
expect 64 "no light of the scene has that name" -- "$PB" "$SUN" -o "$T/lb.bin" --light-bake window=none
"$PB" -q "$SUN" -o "$T/lb.bin" --samples 256 --grid-divisions 6 --light-bake sun=indirect --report "$T/lb.json" ||
  fail "a bake with the sun indirect failed"
"$PB" info "$T/lb.bin" >"$T/lb.info"
grep -q "light_bake=indirect" "$T/lb.info" || fail "META lacks light_bake=indirect"
grep -q "0 exact punctual lights" "$T/lb.info" || fail "an indirect sun left lobes"
grep -q "PNL0\|PSM0" "$T/lb.info" && fail "an indirect sun is read at the point"
python3 -c "import json,sys; l=json.load(open(sys.argv[1]))['scene_counts']['lights']; sys.exit(l['baked_indirect'] != 1)" "$T/lb.json" ||
  fail "the report does not count the indirect light"
"$PB" export "$T/lb.bin" --to unity -o "$T/lb_unity.json" && grep -q '"lights": *"indirect"' "$T/lb_unity.json" ||
  fail "the Unity export does not say the sun is indirect"
"$PB" -q "$SUN" -o "$T/la.bin" --samples 256 --grid-divisions 6 || fail "the same bake with the sun all failed"
# Each file measured against its own split; the `all` file against a truth without the sun's
# direct light is far off (the split is in the truth, not only in the file).
rms() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['rms'])" "$1"; }
for f in lb la; do
  "$PB" evaluate -q "$T/$f.bin" "$SUN" --count 32 --standing 0 --samples 1024 --json "$T/$f.eval.json" || fail "evaluate $f"
done
"$PB" evaluate -q "$T/la.bin" "$SUN" --count 32 --standing 0 --samples 1024 --light-bake sun=indirect --json "$T/lx.eval.json" ||
  fail "evaluate with --light-bake"
python3 -c "import sys; a, b, x = map(float, sys.argv[1:]); sys.exit(not (a < 0.2 and b < 0.2 and x > 1.0))" \
  "$(rms "$T/lb.eval.json")" "$(rms "$T/la.eval.json")" "$(rms "$T/lx.eval.json")" ||
  fail "evaluate RMS indirect $(rms "$T/lb.eval.json"), all $(rms "$T/la.eval.json"), all against indirect $(rms "$T/lx.eval.json")"

# Bad input: 65, the file named, nothing written.
printf '{"asset": [' >"$T/broken.gltf"
expect 65 "broken.gltf" -- "$PB" "$T/broken.gltf" -o "$T/broken.bin"
[ -e "$T/broken.bin" ] && fail "a failed bake wrote its output"
echo '[[0,0,0],[0.5,0,0],[0,0,0.5],[0,0,0]]' >"$T/coincident.json"
expect 65 "probe 0 and probe 3 coincide" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/c.bin" --positions "$T/coincident.json"
# A coplanar set (one floor) falls back to triangles.
echo '[[0,0,0],[0.5,0,0],[0,0,0.5],[0.5,0,0.5]]' >"$T/coplanar.json"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/c.bin" --positions "$T/coplanar.json" --samples 8 || fail "coplanar bake"
"$PB" info "$T/c.bin" | grep -q "cells: 2 triangles" || fail "coplanar set did not give 2 triangles"
# --wall-probes: an engine's reading without visibility (sample --no-visibility) 5 cm behind
# the two rooms' wall, over the lit side's reading at the mirrored point (the dark room is
# black there): most of the lit side without them, none of it with them.
behind() {
  python3 - "$PB" "$1" <<'PY'
import json, subprocess, sys
pb, f = sys.argv[1:]
def peak(x, y, z, plain):
    out = subprocess.run([pb, "sample", f, "--at", f"{x},{y},{z}", "--json"] + (["--no-visibility"] if plain else []),
                         capture_output=True, text=True, check=True).stdout
    return max(max(v["lux"]) for v in json.loads(out)["irradiance"].values())
print(max(peak(0.06, y, z, True) / peak(-0.06, y, z, False) for y in (0.5, 1.0, 1.5) for z in (-0.5, 0.0, 0.5)))
PY
}
"$PB" -q "$SRC/scenes/two_rooms.gltf" -o "$T/tr.bin" --quality draft --samples 64 || fail "two rooms draft"
"$PB" -q "$SRC/scenes/two_rooms.gltf" -o "$T/trw.bin" --quality draft --samples 64 --wall-probes || fail "two rooms --wall-probes"
"$PB" info "$T/trw.bin" | grep -q "wall_probes=on" || fail "META lacks wall_probes=on"
python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(not (a > 0.2 and b < 0.02))" "$(behind "$T/tr.bin")" "$(behind "$T/trw.bin")" ||
  fail "leak 5 cm behind the wall: $(behind "$T/tr.bin") without wall probes, $(behind "$T/trw.bin") with"

# evaluate --reader: Godot reads tetrahedra only; its reading is named in the JSON.
expect 65 "Godot reads tetrahedra" -- "$PB" evaluate "$T/c.bin" "$SRC/scenes/furnace_box.gltf" --reader godot --count 4 --standing 0 --samples 8
"$PB" evaluate -q "$T/lb.bin" "$SUN" --count 8 --standing 0 --samples 64 --reader godot --json "$T/lg.eval.json" &&
  python3 -c "import json,sys; sys.exit(json.load(open(sys.argv[1]))['reader'] != 'godot')" "$T/lg.eval.json" ||
  fail "evaluate --reader godot"
echo '[[0,0,0],[1,0]]' >"$T/short.json"
expect 65 "short.json: /1" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/c.bin" --positions "$T/short.json"

# Unsupported required extension: 69, naming it.
sed 's/"asset"/"extensionsRequired":["KHR_draco_mesh_compression"],"asset"/' \
  "$SRC/scenes/furnace_box.gltf" >"$T/draco.gltf"
expect 69 "KHR_draco_mesh_compression" -- "$PB" "$T/draco.gltf" -o "$T/d.bin"

# I/O: 74.
expect 74 "missing.gltf" -- "$PB" "$T/missing.gltf" -o "$T/m.bin"
expect 74 "no-such-dir" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/no-such-dir/p.bin" --samples 8

# A failed run leaves the earlier output byte-identical.
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/keep.bin" --samples 16 || fail "furnace bake"
cp "$T/keep.bin" "$T/keep.orig"
expect 65 "broken.gltf" -- "$PB" "$T/broken.gltf" -o "$T/keep.bin"
cmp -s "$T/keep.bin" "$T/keep.orig" || fail "earlier output changed by a failed run"
ls -a "$T" | grep -q 'tmp-' && fail "temporary file left behind"

# Hostile outputs and inputs (checked before any work): an output that is not a regular file,
# an output naming an input, inputs that are FIFOs, coordinates rays cannot reach, results
# beyond float range, more positions than the probe limit. Each: one error line, no output,
# the earlier output intact.
mkfifo "$T/fifo"
expect 64 "not a regular file" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/fifo" --samples 8
[ -p "$T/fifo" ] || fail "-o at a FIFO replaced it"
cp "$SRC/scenes/furnace_box.gltf" "$T/self.gltf"
expect 64 "would overwrite the input" -- "$PB" "$T/self.gltf" -o "$T/self.gltf" --samples 8
cmp -s "$T/self.gltf" "$SRC/scenes/furnace_box.gltf" || fail "-o naming the scene changed it"
mkdir -p "$T/report_dir" "$T/dbg/view.exr"
expect 64 "report_dir" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/keep.bin" --samples 8 --report "$T/report_dir"
expect 64 "view.exr" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/keep.bin" --samples 8 --debug-dir "$T/dbg"
cmp -s "$T/keep.bin" "$T/keep.orig" || fail "a refused output path changed the earlier output"
expect 74 "not a regular file" -- timeout 20 "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/f.bin" --positions "$T/fifo"
expect 74 "not a regular file" -- timeout 20 "$PB" info "$T/fifo"
echo '[[2e18,1,0]]' >"$T/far.json"
expect 65 "far.json: /0/0" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/f.bin" --positions "$T/far.json"
python3 - "$SRC/scenes/point_light_room.gltf" "$T/hot.gltf" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 3.4e38
json.dump(d, open(sys.argv[2], "w"))
PY
expect 65 "cannot be stored" -- "$PB" "$T/hot.gltf" -o "$T/hot.bin" --samples 4 --visibility-resolution 0
[ -e "$T/hot.bin" ] && fail "a result the reader refuses was written"
echo '[[0.1,0.1,0.1],[0.2,0.1,0.1],[0.1,0.2,0.1],[0.1,0.1,0.2],[0.2,0.2,0.2]]' >"$T/five.json"
expect 64 "probe limit of 4" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/f.bin" --positions "$T/five.json" --max-probes 4

# A symlink planted at the temporary's name (the PID is known: exec keeps it) must not
# redirect the write: the temporary is claimed exclusively, following no link.
echo "precious" >"$T/victim"
bash -c 'ln -s "$1/victim" "$1/.planted.bin.tmp-$$" && exec "$2" -q "$3" -o "$1/planted.bin" --samples 4' \
  _ "$T" "$PB" "$SRC/scenes/furnace_box.gltf" || fail "the bake with a planted symlink failed"
[ "$(cat "$T/victim")" = "precious" ] || fail "a planted symlink redirected the write"
[ -f "$T/planted.bin" ] && [ ! -L "$T/planted.bin" ] || fail "planted.bin is not a regular file"

expect 64 "--spacing: nan is not a finite number" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/f.bin" --spacing nan
expect 64 "--clamp: nan is not a finite number" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/f.bin" --clamp nan
expect 64 "NaN" -- "$PB" compare "$T/keep.bin" "$T/keep.bin" --fail nan
# A negative threshold would fail identical files: refused.
expect 64 "negative" -- "$PB" compare "$T/keep.bin" "$T/keep.bin" --fail -1
expect 64 "negative" -- "$PB" compare "$T/keep.bin" "$T/keep.bin" --hardfail -0.5
# A NaN SH-order error would pass the range check and change the output unrecorded: refused.
expect 64 "--sh-order-error: nan is not a finite number" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/nan.bin" --sh-order-error nan

# "-" sends the probe file or the report to stdout (the same bytes as the file); not both.
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o - --samples 8 >"$T/stdout.bin" || fail "-o -"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/file.bin" --samples 8 || fail "furnace bake"
cmp -s "$T/stdout.bin" "$T/file.bin" || fail "-o - wrote other bytes than -o FILE"
[ -e ./- ] && fail "-o - created a file named -"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/file.bin" --samples 8 --report - >"$T/report_stdout.json" || fail "--report -"
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['probes']['count']>0" "$T/report_stdout.json" || fail "--report - is not the report"
expect 64 "both go to stdout" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o - --report - --samples 8

# --progress json: every stderr line one JSON event; warnings carry their stable code.
printf '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":0}]}],"accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3"}],"bufferViews":[{"buffer":0,"byteLength":12}],"buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}]}' >"$T/points.gltf"
echo '[[0,0,0],[1,0,0],[0,1,0],[0,0,1]]' >"$T/tet.json"
"$PB" "$T/points.gltf" -o "$T/points.bin" --positions "$T/tet.json" --samples 8 --progress json 2>"$T/events" ||
  fail "bake with --progress json"
python3 - "$T/events" <<'PY' || fail "--progress json lines"
import json, sys
events = [json.loads(line) for line in open(sys.argv[1])]
kinds = {e["event"] for e in events}
assert {"stage", "warning", "progress"} <= kinds, kinds
w = [e for e in events if e["event"] == "warning"]
assert any(e["code"] == "W103" and e["pointer"] == "/meshes/0/primitives/0" for e in w), w
assert all(e["code"] for e in w) and events[-1]["event"] == "stage" and "wrote" in events[-1]["text"]
PY
"$PB" "$T/points.gltf" -o "$T/points.bin" --positions "$T/tet.json" --samples 8 --progress lines 2>"$T/lines" || fail "lines"
grep -q "^warning: .*points and lines do not take part in lighting; skipped \[W103\]$" "$T/lines" || fail "warning line lacks its code"
"$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/v.bin" --samples 8 -v --progress lines 2>"$T/verbose" || fail "-v"
grep -qE '^probebake: \[ *[0-9]+\.[0-9]{2}s\] place: ' "$T/verbose" || fail "-v stage lines lack their time"
expect 64 "--progress" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/v.bin" --progress loud

# --dry-run: placement and an estimate as JSON on stdout, nothing written.
"$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/dry.bin" --quality draft --dry-run >"$T/dry.json" 2>/dev/null ||
  fail "--dry-run"
[ -e "$T/dry.bin" ] && fail "--dry-run wrote the probe file"
python3 - "$T/dry.json" <<'PY' || fail "--dry-run content"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["schema"] == "probebake.dryrun/1" and d["probes"] > 100, d
assert 0 < d["rays"]["min"] <= d["rays"]["max"] and 0 < d["seconds"]["min"] <= d["seconds"]["max"], d
assert d["memory"]["fits"] is True and d["memory"]["estimate_bytes"] > 0, d
PY
# --config: a TOML file of long options; the command line wins; an unknown key is refused.
printf 'samples = 8\nseed = 3\n' >"$T/bake.toml"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/cfg.bin" --config "$T/bake.toml" || fail "--config"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/cli.bin" --samples 8 --seed 3 || fail "the same options given"
cmp -s "$T/cfg.bin" "$T/cli.bin" || fail "--config gave another bake than the same options on the command line"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/cfg2.bin" --config "$T/bake.toml" --seed 4 || fail "--config and --seed"
cmp -s "$T/cfg2.bin" "$T/cfg.bin" && fail "the command line did not win over --config"
printf 'sampels = 8\n' >"$T/typo.toml"
expect 64 "sampels" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg3.bin" --config "$T/typo.toml"
# A config file is an input like the others: missing or unreadable 74, naming it; a FIFO or a
# device refused at once (no hang, no unbounded read), and so is one over 1 MiB.
expect 74 "missing.toml" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config "$T/missing.toml"
mkfifo "$T/fifo.toml"
expect 74 "not a regular file" -- timeout 20 "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config "$T/fifo.toml"
expect 74 "not a regular file" -- timeout 20 "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config=/dev/zero
head -c 1100000 /dev/zero | tr '\0' '#' >"$T/big.toml"
expect 74 "larger than 1 MiB" -- "$PB" plan "$SRC/scenes/furnace_box.gltf" -o "$T/p.pbp" --config "$T/big.toml"
# What TOML allows but the option parser would misread is refused by line, naming the file: a
# byte-order mark (was "INI was not able to parse"), a multi-line string and a key given twice
# (were "--sky: At Most 1 required but received 4", "--samples: ... received 2").
printf '\xef\xbb\xbfsamples = 8\n' >"$T/bom.toml"
expect 64 "bom.toml: line 1: the file starts with a UTF-8 byte-order mark" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config "$T/bom.toml"
printf "seed = 3\nsky = '''1,1,1'''\n" >"$T/multi.toml"
expect 64 "multi.toml: line 2: multi-line strings" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config "$T/multi.toml"
printf 'samples = 8\n# again\nsamples = 16\n' >"$T/twice.toml"
expect 64 "twice.toml: line 3: key 'samples' is given twice (first on line 1)" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/cfg4.bin" --config "$T/twice.toml"
[ -e "$T/cfg4.bin" ] && fail "a refused config left an output"
# (The man page and docs/cli.md are written from --help: ctest cli_reference_current.)

# export: to stdout and to a file; a corrupt probe file or unknown target refused.
"$PB" export "$T/keep.bin" --to unity -o - >"$T/unity.json" || fail "export --to unity -o -"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['schema']=='probebake.unity/1' and len(j['coefficients'])==27*j['count'] and len(j['positions'])==3*j['count']" "$T/unity.json" || fail "export unity content"
"$PB" export "$T/keep.bin" --to json -o "$T/export.json" || fail "export --to json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['schema']=='probebake.export/1' and len(j['probes'])==j['count']>0" "$T/export.json" || fail "export json content"
"$PB" export "$T/keep.bin" --to godot -o "$T/keep.tres" || fail "export --to godot"
head -n 1 "$T/keep.tres" | grep -qF '[gd_resource type="LightmapGIData" format=3]' || fail "export godot header"
expect 64 "--to" -- "$PB" export "$T/keep.bin" --to unreal -o "$T/x.json"
# By name only: the number a name maps to is refused, and the refusal lists names, not a mapping.
expect 64 "--to: 0 not in {unity,godot,json}" -- "$PB" export "$T/keep.bin" --to 0 -o "$T/x.json"
head -c 100 "$T/keep.bin" >"$T/cut.bin"
expect 65 "cut.bin" -- "$PB" export "$T/cut.bin" --to json -o "$T/x.json"
[ -e "$T/x.json" ] && fail "a failed export wrote its output"

# Every verb checks its outputs before any work: none replaces an input, another output, a
# FIFO or a device, and each one's folder exists; stdout that cannot be written is 74.
expect 64 "overwrite the input" -- "$PB" evaluate "$T/keep.bin" "$SRC/scenes/furnace_box.gltf" --count 4 --standing 0 --samples 8 --json "$T/keep.bin"
cmp -s "$T/keep.bin" "$T/keep.orig" || fail "evaluate --json over its probe file changed it"
expect 64 "named for two outputs" -- "$PB" evaluate "$T/keep.bin" "$SRC/scenes/furnace_box.gltf" --json "$T/e.json" --slice "$T/e.json"
expect 64 "not a regular file" -- "$PB" export "$T/keep.bin" --to json -o /dev/null
expect 74 "does not exist" -- "$PB" export "$T/keep.bin" --to json -o "$T/nodir/x.json"
"$PB" plan "$SRC/scenes/furnace_box.gltf" -o "$T/p74.pbp" --samples 8 -q || fail "plan for the output checks"
expect 74 "does not exist" -- "$PB" bake-shard "$T/p74.pbp" --shard 0/1 -o "$T/nodir/s.bin"
if [ -e /dev/full ]; then
  "$PB" info "$T/keep.bin" --json >/dev/full 2>"$T/full.err"
  rc=$?
  [ $rc -eq 74 ] || fail "info --json > /dev/full: exit $rc, expected 74"
  grep -q "^error: stdout: cannot write" "$T/full.err" || fail "info > /dev/full: $(cat "$T/full.err")"
fi

# A file name that is not UTF-8 reaches every JSON writer (the report, progress events)
# without aborting it: its bytes become U+FFFD.
bad_name="$T/$(printf 'scene\xff')"
cp "$SRC/scenes/furnace_box.gltf" "$bad_name.gltf"
"$PB" "$bad_name.gltf" -o "$T/utf.bin" --samples 4 --report "$T/utf.json" --progress json 2>"$T/utf.err" \
  || fail "a scene whose name is not UTF-8: exit $?"
python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$T/utf.json" || fail "its report is not JSON"
python3 -c "import json,sys; [json.loads(l) for l in open(sys.argv[1])]" "$T/utf.err" || fail "its progress events are not JSON"
# evaluate says when a file was baked from another scene (W401), and measures it anyway.
"$PB" evaluate "$T/keep.bin" "$SRC/scenes/cornell_box.gltf" --count 4 --standing 0 --samples 8 \
  >/dev/null 2>"$T/w401.err" || fail "evaluate in another scene: exit $?"
grep -q "W401" "$T/w401.err" || fail "evaluate in another scene: no W401 ($(cat "$T/w401.err"))"

# Out of memory (a 1.2 GB address-space limit, a 30M-probe grid): one line, exit 71, no output.
(ulimit -v 1200000; exec "$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/oom.bin" --spacing 0.006 \
  --max-probes 50000000 --samples 1 --visibility-resolution 0 --no-validity) 2>"$T/oom.err"
rc=$?
[ $rc -eq 71 ] || fail "out of memory: exit $rc, expected 71 ($(head -c 200 "$T/oom.err"))"
[ "$(cat "$T/oom.err")" = "error: out of memory" ] || fail "out of memory: stderr '$(head -c 200 "$T/oom.err")'"
[ -e "$T/oom.bin" ] && fail "an out-of-memory run wrote its output"

# Embree itself out of memory (a 600 MB address-space limit: it cannot create its device) is
# out of memory, 71, not an internal error.
(ulimit -v 600000; exec "$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/embree.bin") 2>"$T/embree.err"
rc=$?
[ $rc -eq 71 ] && grep -q "out of memory" "$T/embree.err" && [ ! -e "$T/embree.bin" ] ||
  fail "Embree out of memory: exit $rc, expected 71 ($(head -c 200 "$T/embree.err"))"

# A bake estimated larger than the memory left (a 2.5 GB address-space limit, 318k probes with
# 16x16 depth maps: ~3.8 GB) stops before the work: one line, exit 71, no output.
(ulimit -v 2500000; exec "$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/big.bin" --samples 1 \
  --spacing 0.008 --adaptive-levels 0 --max-probes 400000) 2>"$T/big.err"
rc=$?
[ $rc -eq 71 ] || fail "memory estimate: exit $rc, expected 71 ($(head -c 200 "$T/big.err"))"
grep -q "cornell_box.gltf: out of memory: a bake of [0-9]* probes needs an estimated" "$T/big.err" ||
  fail "memory estimate: stderr '$(head -c 300 "$T/big.err")'"
[ "$(wc -l <"$T/big.err")" -eq 1 ] || fail "memory estimate: more than one stderr line"
[ -e "$T/big.bin" ] && fail "a bake refused for memory wrote its output"

# Success: quiet means nothing at all; info reads it back; --json parses.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/a.bin" --samples 32 --threads 1 --debug-dir "$T/da" \
  >"$T/out" 2>"$T/err" || fail "cornell bake exit $?"
[ -s "$T/out" ] || [ -s "$T/err" ] && fail "-q printed something"
# The default quality's one-level octree at 24 divisions, with its feature level where planes
# meet and beside the light: 10030 candidates here, and the ones inside the blocks are
# relocated or dropped (validity).
N=$("$PB" info "$T/a.bin" | sed -n 's/^  probes: \([0-9]*\).*/\1/p')
[ -n "$N" ] && [ "$N" -gt 6000 ] && [ "$N" -le 10030 ] || fail "info text: probes '$N'"
"$PB" info --json "$T/a.bin" >"$T/a.json" || fail "info --json"
python3 - "$T/a.json" <<'PY' || fail "info --json content"
import json, sys
d = json.load(open(sys.argv[1]))
assert 6000 < d["probe_count"] == len(d["probes"]) <= 10030, d["probe_count"]
p = d["probes"][0]
assert len(p["position"]) == 3 and len(p["radiance_sh"]) == 9 and len(p["radiance_sh"][0]) == 3
assert d["conventions"]["sh_ordering"] == "acn"
PY
head -c 100 "$T/a.bin" >"$T/trunc.bin"
expect 65 "trunc.bin" -- "$PB" info "$T/trunc.bin"
"$PB" info --probes "$T/a.bin" | grep -cE '^  [0-9]+  ' | grep -qx "$N" || fail "info --probes rows"

# sample: the cell, its weights, irradiance.
"$PB" sample "$T/a.bin" --at 0,0.3,0.1 >"$T/s.txt" || fail "sample exit $?"
grep -q "inside" "$T/s.txt" && grep -q "E(+Y" "$T/s.txt" || fail "sample output: $(cat "$T/s.txt")"
"$PB" sample "$T/a.bin" --at 0,0.3,0.1 --normal 0,2,0 --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert abs(sum(w["weight"] for w in d["weights"]) - 1) < 1e-5, d["weights"]
assert d["irradiance"]["n"]["normal"] == [0, 1, 0]' || fail "sample --json"
expect 64 "--at" -- "$PB" sample "$T/a.bin" --at 1,2
# A normal is a direction at any length a float holds: 1e30 and 1e-30 are +X.
for n in 1e30,0,0 1e-30,0,0; do
  "$PB" sample "$T/a.bin" --at 0,0.3,0.1 --normal "$n" --json | python3 -c '
import json, sys
assert json.load(sys.stdin)["irradiance"]["n"]["normal"] == [1, 0, 0]' || fail "sample --normal $n"
done
expect 64 "non-zero" -- "$PB" sample "$T/a.bin" --at 0,0.3,0.1 --normal 0,0,0
expect 65 "trunc.bin" -- "$PB" sample "$T/trunc.bin" --at 0,0,0

# compare: idiff's exit codes (0 pass, 1 warn, 2 fail, 3 not comparable, 4 unreadable).
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/seed1.bin" --samples 32 --seed 1 || fail "seed bake"
"$PB" compare "$T/a.bin" "$T/a.bin" >"$T/c.txt"; [ $? -eq 0 ] || fail "compare identical"
"$PB" compare "$T/a.bin" "$T/seed1.bin" >"$T/c.txt"; [ $? -eq 2 ] || fail "compare different seed not 2"
grep -q "^  probe [0-9]* at .* differs by" "$T/c.txt" || fail "compare does not name probes"
"$PB" compare "$T/a.bin" "$T/seed1.bin" --fail 10 --warn 0.001 >/dev/null; [ $? -eq 1 ] || fail "compare warn not 1"
"$PB" compare "$T/a.bin" "$T/seed1.bin" --fail 0 --failpercent 100 --warn 10 >/dev/null; [ $? -eq 0 ] || fail "failpercent 100 not 0"
"$PB" compare "$T/a.bin" "$T/c.bin" >/dev/null; [ $? -eq 3 ] || fail "compare of different probe sets not 3"
"$PB" compare "$T/a.bin" "$T/trunc.bin" >/dev/null 2>&1; [ $? -eq 4 ] || fail "compare unreadable not 4"
# compare --json: the same verdicts and exit codes, as one document.
"$PB" compare "$T/a.bin" "$T/seed1.bin" --json >"$T/c.json"; [ $? -eq 2 ] || fail "compare --json exit not 2"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['schema']=='probebake.compare/1' and j['verdict']=='FAILURE' and j['exit_code']==2 and j['over_fail']>0 and j['differing'][0]['difference']==j['worst']['difference']" "$T/c.json" || fail "compare --json content"
"$PB" compare "$T/a.bin" "$T/a.bin" --json | python3 -c "import json,sys; j=json.load(sys.stdin); assert j['verdict']=='PASS' and j['worst'] is None" || fail "compare --json identical"
"$PB" compare "$T/a.bin" "$T/c.bin" --json >"$T/nc.json"; [ $? -eq 3 ] || fail "compare --json not comparable: exit not 3"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['verdict']=='NOT COMPARABLE' and j['exit_code']==3" "$T/nc.json" || fail "compare --json not comparable"

# Determinism: other thread count, other working directory, relative paths: same bytes.
mkdir -p "$T/elsewhere" && cp "$SRC/scenes/cornell_box.gltf" "$T/elsewhere/"
(cd "$T/elsewhere" && "$PB" -q cornell_box.gltf -o b.bin --samples 32 --threads 2 --debug-dir db --png) ||
  fail "bake from another folder"
cmp -s "$T/a.bin" "$T/elsewhere/b.bin" || fail "probes.bin differs between 1 and 2 threads / folders"
for img in sphere_atlas view slice_x slice_y slice_z; do
  cmp -s "$T/da/$img.exr" "$T/elsewhere/db/$img.exr" || fail "$img.exr differs"
  [ -s "$T/elsewhere/db/$img.png" ] || fail "--png did not write $img.png"
done

# The default bake itself (octree, target round, cache, SH orders, depth and shadow maps):
# the same bytes for 1 and 2 threads.
for t in 1 2; do
  "$PB" -q "$SRC/scenes/sunlit_object.gltf" --sky 0.3,0.35,0.4 --threads $t -o "$T/default$t.bin" ||
    fail "default bake ($t threads)"
done
cmp -s "$T/default1.bin" "$T/default2.bin" || fail "the default bake differs between 1 and 2 threads"

# --debug-probe and --reference: a probe's irradiance map and an error atlas.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/e.bin" --samples 16 --debug-dir "$T/de" \
  --debug-probe 7 --reference "$T/a.bin" || fail "debug-probe/reference bake"
[ -s "$T/de/probe_7.exr" ] && [ -s "$T/de/error_atlas.exr" ] || fail "probe_7.exr or error_atlas.exr missing"
expect 64 "debug probe 9999" -- "$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/e2.bin" --samples 4 --debug-dir "$T/de2" --debug-probe 9999
expect 65 "not at this bake's positions" -- "$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/e3.bin" --samples 4 --debug-dir "$T/de3" --reference "$T/c.bin"
[ -e "$T/e2.bin" ] || [ -e "$T/e3.bin" ] && fail "a failed debug run wrote its probe file"

expect 64 "end-to-end target" -- "$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/tr.bin" --target-error 0.05 \
  --debug-dir "$T/dtr" --reference "$T/a.bin"
# evaluate: the file as an engine reads it against exact irradiance; JSON, CSV, errors.
"$PB" evaluate -q "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --count 20 --samples 64 --json - \
  --csv "$T/e.csv" >"$T/e.json" || fail "evaluate exit $?"
python3 - "$T/e.json" "$T/e.csv" <<'PY' || fail "evaluate --json / --csv content"
import json, sys
d = json.load(open(sys.argv[1]))
b = d["bands"]
assert d["schema"] == "probebake.evaluate/1" and b["free_air"]["points"] == 20, d
assert b["standing"]["points"] > 0 and d["points"] == 20 + b["standing"]["points"], b
assert 0 < d["rms"] <= d["max"] and len(d["normals"]) == 26 and d["worst"][0]["cause"]
assert len(open(sys.argv[2]).read().splitlines()) == d["points"] + 1
PY
"$PB" evaluate -q "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --count 20 --samples 64 --json - \
  --threads 1 | cmp -s - "$T/e.json" || fail "evaluate differs between thread counts"
expect 65 "trunc.bin" -- "$PB" evaluate "$T/trunc.bin" "$SRC/scenes/cornell_box.gltf"
expect 65 "broken.gltf" -- "$PB" evaluate "$T/a.bin" "$T/broken.gltf"
expect 64 "--count" -- "$PB" evaluate "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --count 0
# The slice is a file: '-' is refused (no file named '-'), and so is a height that is not finite.
expect 64 "--slice -" -- "$PB" evaluate "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --count 2 --slice -
[ -e ./- ] && { rm -f ./-; fail "evaluate --slice - made a file named '-'"; }
expect 64 "--slice-y" -- "$PB" evaluate "$T/a.bin" "$SRC/scenes/cornell_box.gltf" --slice "$T/s.exr" --slice-y inf

# The radiance cache is the same bytes for any thread count too, and is named in the settings.
for t in 1 2; do
  "$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/cache$t.bin" --quality draft --samples 64 \
    --radiance-cache bounce --cache-resolution 32 --threads $t || fail "cache bake, $t threads"
done
cmp -s "$T/cache1.bin" "$T/cache2.bin" || fail "the radiance cache bake differs between thread counts"
"$PB" info "$T/cache1.bin" | grep -q "radiance_cache=bounce" || fail "info does not name the cache"
expect 64 "feedback" -- "$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/x.bin" --radiance-cache hit \
  --feedback-passes 1 --target-error 0

# --report: counts, warnings and per-probe state; not written when the bake fails.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/r.bin" --samples 16 --report "$T/report.json" \
  --evaluate 16 --adaptive-levels 0 --grid-divisions 16 || fail "report bake"
python3 - "$T/report.json" <<'PY' || fail "report content"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["scene_counts"]["triangles_kept"] == 36 and r["scene_counts"]["emissive_triangles"] == 2
p = r["probes"]
assert p["candidates"] == 4913 and p["count"] == len(r["per_probe"]) == 4913 - p["dropped"], p
assert p["relocated"] > 0 and p["relocated"] == sum(1 for q in r["per_probe"] if q["relocated"])
assert all(p["samples"] == 16 for p in r["per_probe"])
e = r["evaluation"]["end_to_end"]
assert e["bands"]["free_air"]["points"] == 16 and e["points"] == 16 + e["bands"]["standing"]["points"], e
assert e["rms"] > 0 and e["schema"] == "probebake.evaluate/1", e
PY
expect 65 "broken.gltf" -- "$PB" "$T/broken.gltf" -o "$T/r2.bin" --report "$T/report2.json"
[ -e "$T/report2.json" ] && fail "a failed bake wrote its report"

# Bounds as written, and what the parser echoes clipped to a line: a negative --spacing printed
# DBL_MAX in 309 digits, and a config's 10 MB key or raw bytes came back whole.
expect 64 "--spacing: -1 is not in (0, 1e+18]" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" --spacing -1
head -c 1000000 /dev/zero | tr '\0' k >"$T/long.toml" && echo ' = 1' >>"$T/long.toml"
"$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" --config "$T/long.toml" 2>"$T/long.err"
[ $? -eq 64 ] && [ "$(wc -c <"$T/long.err")" -lt 400 ] || fail "a 1 MB config key: $(head -c 300 "$T/long.err")"
printf 'sam\x01ples = 3\n' >"$T/raw.toml"
expect 64 'sam\x01ples' -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" --config "$T/raw.toml"

# An empty value is refused, naming the option: '--checkpoint ""' (an unset variable) baked
# with no checkpoint at all, and an empty --report or --debug-dir wrote none.
for opt in --checkpoint --report --debug-dir --positions; do
  expect 64 "$opt: an empty value" -- "$PB" "$SRC/scenes/furnace_box.gltf" -o "$T/x.bin" $opt ""
done

# A probe a million units outside the scene bakes (its MIS weights were NaN: exit 65, blaming
# the scene's lights).
echo '[[1e6, 0.5, 0.5], [0.5, 0.5, 0.5]]' >"$T/far.json"
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/far.bin" --positions "$T/far.json" --samples 64 ||
  fail "a probe 1e6 from the scene did not bake"

# stdout refused (a full disk) with files beside it: 74, one line, and none of the files is
# written (stdout goes first), nor the folder made for them.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o - --quality draft --report "$T/full.json" \
  --debug-dir "$T/full_dir" >/dev/full 2>"$T/full.err"
rc=$?
[ $rc -eq 74 ] || fail "-o - >/dev/full -> exit $rc, expected 74"
[ "$(wc -l <"$T/full.err")" -eq 1 ] || fail "-o - >/dev/full -> not one line: $(cat "$T/full.err")"
[ -e "$T/full.json" ] || [ -e "$T/full_dir" ] && fail "-o - >/dev/full wrote the report or the images"

# --if-changed: a second run with the same options and bytes does nothing (the file's inode and
# bytes stay), and says so; another option, a changed config or a changed external buffer bakes
# again; a file merged from shards is current for the one-machine command.
mkdir -p "$T/ic" && cd "$T/ic" || exit 1
external_buffer_scene
echo 'samples = 8' >ic.toml
ic() { "$PB" scene.gltf -o ic.bin --config ic.toml --if-changed "$@" 2>ic.err; }
ic || fail "--if-changed, no file yet: $(cat ic.err)"
grep -q "is current" ic.err && fail "--if-changed: called a missing file current"
inode=$(stat -c %i ic.bin)
ic --threads 1 -q || fail "--if-changed, second run"
[ "$(stat -c %i ic.bin)" = "$inode" ] || fail "--if-changed rewrote a current file"
ic --threads 1 && grep -q "ic.bin is current (inputs_hash [0-9a-f]\{16\}); nothing to do" ic.err ||
  fail "--if-changed did not say the file is current: $(cat ic.err)"
ic --seed 2 && [ "$(stat -c %i ic.bin)" != "$inode" ] || fail "--if-changed kept a file of other options"
inode=$(stat -c %i ic.bin)
echo 'samples = 4' >ic.toml
ic && [ "$(stat -c %i ic.bin)" != "$inode" ] || fail "--if-changed kept a file of another config"
ic --seed 2 && inode=$(stat -c %i ic.bin)
printf '\x01' | dd of=scene.bin bs=1 seek=3 conv=notrunc status=none
ic --seed 2 && [ "$(stat -c %i ic.bin)" != "$inode" ] || fail "--if-changed kept a file of another buffer"
"$PB" plan -q scene.gltf -o ic.pbp --config ic.toml --seed 2 && "$PB" bake-shard -q ic.pbp --shard 0/1 -o ic.0 &&
  "$PB" merge -q ic.pbp ic.0 -o merged.bin || fail "--if-changed: sharded bake"
cmp -s merged.bin ic.bin || fail "--if-changed: the merged file differs from the one-machine bake"
"$PB" scene.gltf -o merged.bin --config ic.toml --seed 2 --if-changed 2>ic.err && grep -q "is current" ic.err ||
  fail "--if-changed: a merged file is not current for the one-machine command: $(cat ic.err)"
expect 64 "--if-changed" -- "$PB" plan scene.gltf -o x.pbp --if-changed
cd "$T" || exit 1

# Interrupted: SIGINT during a long bake exits 130 and writes nothing.
# The signal goes once the bake has begun (its "bake:" stage line): a background job of a
# script starts with SIGINT ignored until probebake installs its handler, so on a loaded
# machine a signal sent after a fixed second could be lost and the bake run on for hours.
"$PB" "$SRC/scenes/cornell_box.gltf" -o "$T/int.bin" --samples 200000 --threads 1 2>"$T/int.err" &
pid=$!
for _ in $(seq 600); do grep -q "^probebake: bake:" "$T/int.err" && break; sleep 0.1; done
kill -INT $pid
for _ in $(seq 600); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -0 $pid 2>/dev/null && { kill -9 $pid; fail "SIGINT did not stop the bake within 60 s"; }
wait $pid
rc=$?
[ $rc -eq 130 ] || fail "SIGINT -> exit $rc, expected 130"
[ -e "$T/int.bin" ] && fail "interrupted bake wrote output"

# Probe priority (prune + refine) and adaptive placement are deterministic across threads too.
for t in 1 2; do
  "$PB" -q "$SRC/scenes/cornell_box.gltf" --spacing 0.1 --samples 32 --prune-error 0.2 \
    --refine-error 0.2 --threads $t -o "$T/pr$t.bin" --debug-dir "$T/pr$t" || fail "priority bake ($t threads)"
  "$PB" -q "$SRC/scenes/point_light_room.gltf" --adaptive-levels 2 --samples 16 --threads $t \
    -o "$T/ad$t.bin" || fail "adaptive bake ($t threads)"
done
cmp -s "$T/pr1.bin" "$T/pr2.bin" || fail "priority: probes.bin differs between 1 and 2 threads"
cmp -s "$T/pr1/placement.json" "$T/pr2/placement.json" || fail "priority: placement.json differs"
cmp -s "$T/ad1.bin" "$T/ad2.bin" || fail "adaptive: probes.bin differs between 1 and 2 threads"
grep -q '"dropped_pruned"' "$T/pr1/placement.json" || fail "placement.json lists no pruned probe"
grep -q '"refined"' "$T/pr1/placement.json" || fail "placement.json lists no refined probe"

finish "cli contract"
