#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Probes read where they sit (given positions, markers) at default settings: baked to the
# preset's tighter noise target (0.5% of the peak), so at their own positions they come
# within 3 standard errors of the closed form, with standard errors <= 0.5% of the peak; the
# file records the rule; a marker bakes to the same values as a given position at its point;
# `evaluate --at-probes` measures the file there.
# Usage: authored_probes_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"

# closed_form NAME FILE "E_r,E_g,E_b": every probe's SE <= 0.5% of its peak, and E at the 6
# axes within 3 SE (+ float rounding) of the closed form, per channel.
closed_form() {
  local name=$1 file=$2 expect=$3
  "$PB" info --json --probes "$file" >"$T/$name.info.json" || { fail "$name: info failed"; return; }
  local at
  for at in $(python3 -c "
import json
for p in json.load(open('$T/$name.info.json'))['probes']: print(','.join(repr(v) for v in p['position']))"); do
    for n in 1,0,0 -1,0,0 0,1,0 0,-1,0 0,0,1 0,0,-1; do
      "$PB" sample "$file" --at "$at" --normal "$n" --json
    done
  done >"$T/$name.samples" || { fail "$name: sample failed"; return; }
  python3 - "$T/$name.info.json" "$T/$name.samples" "$expect" "$name" <<'EOF' || fails=$((fails + 1))
import json, sys
info = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
expect = [float(v) for v in sys.argv[3].split(",")]
name = sys.argv[4]
dec, samples, i = json.JSONDecoder(), [], 0
while i < len(text):
    while i < len(text) and text[i].isspace():
        i += 1
    if i >= len(text):
        break
    obj, i = dec.raw_decode(text, i)
    samples.append(obj)
probes = info["probes"]
assert len(samples) == 6 * len(probes), (len(samples), len(probes))
peak = max(expect)
bad = 0
worst_z = 0.0
for k, p in enumerate(probes):
    se = p["irradiance_error"]
    if not se <= 0.005:
        print("FAIL: %s: probe %d: relative standard error %.4f > 0.5%% of the peak" % (name, k, se))
        bad += 1
    for s in samples[6 * k:6 * k + 6]:
        e = s["irradiance"]["n"]["lux"]
        for c in range(3):
            tol = 3 * se * peak + 1e-5 * peak
            worst_z = max(worst_z, abs(e[c] - expect[c]) / max(se * peak, 1e-12))
            if abs(e[c] - expect[c]) > tol:
                print("FAIL: %s: probe %d normal %s channel %d: E %.6f, closed form %.6f (3 SE %.6f)"
                      % (name, k, s["irradiance"]["n"]["normal"], c, e[c], expect[c], tol))
                bad += 1
print("%s: %d probes, SE <= %.4f of the peak, worst |E - closed form| = %.2f SE"
      % (name, len(probes), max(p["irradiance_error"] for p in probes), worst_z))
sys.exit(1 if bad else 0)
EOF
}

# Furnace: closed box, albedo 0.5, emission 1: L = 2, E = 2 pi for every normal.
echo '[[0,0,0],[0.5,-0.3,0.2],[-0.9,0.9,-0.9]]' >"$T/furnace.json"
"$PB" -q "$SRC/scenes/furnace_box.gltf" --positions "$T/furnace.json" -o "$T/furnace.bin" 2>"$T/err" ||
  fail "furnace bake: $(cat "$T/err")"
closed_form furnace "$T/furnace.bin" "6.283185,6.283185,6.283185"

# Uniform sky, no geometry: E = pi L per channel.
echo '{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":0}' >"$T/sky.gltf"
echo '[[0,0,0],[10,-3,2]]' >"$T/sky.json"
"$PB" -q "$T/sky.gltf" --positions "$T/sky.json" --sky 1,2,0.25 -o "$T/sky.bin" 2>"$T/err" ||
  fail "sky bake: $(cat "$T/err")"
closed_form sky "$T/sky.bin" "3.141593,6.283185,0.785398"

# The rule is recorded; a given noise target overrides it (the old default is one flag away,
# and noisier: the check above has teeth).
grep -a -q '^authored_noise_target=0.00500000035$' <("$PB" info "$T/furnace.bin" --json |
  python3 -c "import json,sys; print(json.load(sys.stdin)['metadata'])") ||
  fail "the file does not record authored_noise_target=0.005"
"$PB" -q "$SRC/scenes/furnace_box.gltf" --positions "$T/furnace.json" --noise-target 0.05 \
  -o "$T/loose.bin" || fail "loose bake"
python3 - "$T/loose.bin" "$PB" <<'EOF' || fails=$((fails + 1))
import json, subprocess, sys
j = json.loads(subprocess.run([sys.argv[2], "info", "--json", "--probes", sys.argv[1]],
                              capture_output=True, text=True, check=True).stdout)
worst = max(p["irradiance_error"] for p in j["probes"])
if not worst > 0.01:
    print("FAIL: --noise-target 0.05 should leave the probes noisier than 1%%, worst %.4f" % worst)
    sys.exit(1)
print("--noise-target 0.05: worst relative standard error %.4f" % worst)
EOF

# Markers bake to the same values as given positions at the same points (the bundled room:
# an authored volume and two markers; markers only, and the whole authored set).
S="$SRC/scenes/point_light_room.gltf"
python3 -c "
import json
g = json.load(open('$S'))
print(json.dumps([n['translation'] for n in g['nodes'] if n.get('extras', {}).get('probebake', {}).get('probe')]))" \
  >"$T/markers.json"
"$PB" -q "$S" --positions "$T/markers.json" -o "$T/at.bin" || fail "positions at the markers"
"$PB" -q "$S" --placement markers -o "$T/markers.bin" || fail "markers bake"
"$PB" -q "$S" -o "$T/volumes.bin" || fail "volumes bake"
python3 - "$PB" "$T/at.bin" "$T/markers.bin" "$T/volumes.bin" <<'EOF' || fails=$((fails + 1))
import json, subprocess, sys
pb = sys.argv[1]
def probes(f):
    return json.loads(subprocess.run([pb, "info", "--json", "--probes", f], capture_output=True,
                                     text=True, check=True).stdout)["probes"]
at = probes(sys.argv[2])
bad = 0
for f in sys.argv[3:]:
    ps = probes(f)
    for a in at:
        same = [p for p in ps if p["position"] == a["position"]]
        if len(same) != 1 or same[0]["radiance_sh"] != a["radiance_sh"]:
            print("FAIL: %s: the marker at %s differs from the given position's probe" % (f, a["position"]))
            bad += 1
        elif not same[0]["irradiance_error"] <= 0.005 and same[0]["samples"] < 131072:
            print("FAIL: %s: the marker stopped at %.4f" % (f, same[0]["irradiance_error"]))
            bad += 1
    print("%s: %d probes; its %d markers equal the given positions' probes" % (f.split("/")[-1], len(ps), len(at)))
sys.exit(1 if bad else 0)
EOF

# evaluate --at-probes: every probe measured where it sits, its error its encoding and noise.
"$PB" evaluate -q "$T/furnace.bin" "$SRC/scenes/furnace_box.gltf" --at-probes --json "$T/eval.json" ||
  fail "evaluate --at-probes"
python3 - "$T/eval.json" <<'EOF' || fails=$((fails + 1))
import json, sys
j = json.load(open(sys.argv[1]))
ok = j["samples_per_point"] == 131072 and j["rms"] < 0.005 and j["max"] < 0.02
print("evaluate --at-probes: RMS %.4f, max %.4f of the peak at %d paths" % (j["rms"], j["max"], j["samples_per_point"]))
if not ok:
    print("FAIL: evaluate --at-probes: expected 131072 paths, RMS < 0.5% and max < 2%")
sys.exit(0 if ok else 1)
EOF

finish authored_probes
