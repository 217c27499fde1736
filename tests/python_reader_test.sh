#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# formats/python/probebake_reader.py against the C++ reader: every chunk of real bakes (L2 and
# bands 4/6, float32 and float16 SH, exact punctual lobes, tetrahedra with visibility and the hull, a 2-D set) read
# the same as `probebake info --json --probes`, and its interpolation gives `probebake sample`'s
# weights and irradiance at random points inside and outside the hull. Skips (77) without numpy.
# Usage: python_reader_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
PY=${PROBEBAKE_PYTHON:-/usr/bin/python3}
"$PY" -c "import numpy" 2>/dev/null || { echo "no numpy for $PY: skipped"; exit 77; }
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/auto.bin" --samples 64 --grid-divisions 6 --sh-order 6 ||
  fail "bake with bands 4 and 6"
"$PB" -q "$SRC/scenes/two_rooms.gltf" -o "$T/half.bin" --samples 16 --grid-divisions 6 --sh-half ||
  fail "float16 bake"
echo '[[0,0.5,0],[1,0.5,0],[0,0.5,1],[1,0.5,1],[0.5,0.5,0.4]]' >"$T/flat.json"
"$PB" -q "$SRC/scenes/furnace_box.gltf" -o "$T/flat.bin" --samples 16 --positions "$T/flat.json" ||
  fail "2-D bake"
"$PB" -q "$SRC/scenes/point_light_room.gltf" -o "$T/lobes.bin" --samples 16 --grid-divisions 5 ||
  fail "bake with exact punctual lobes"
"$PB" -q "$SRC/scenes/sunlit_object.gltf" -o "$T/sun.bin" --samples 16 --grid-divisions 6 \
  --sky 0.3,0.35,0.4 --shadow-map-resolution 64 || fail "bake with a sun's shadow map"
for f in auto half flat lobes sun; do
  "$PB" info --json --probes "$T/$f.bin" >"$T/$f.info.json" || fail "info $f"
  PYTHONPATH="$SRC/formats/python" "$PY" - "$PB" "$T/$f.bin" "$T/$f.info.json" <<'PY' || fail "python reader on $f.bin"
import json, re, subprocess, sys
import numpy as np
from probebake_reader import read_probe_file, Interpolator, probe_irradiance

pb, path, info_path = sys.argv[1:4]
f = read_probe_file(path)
info = json.load(open(info_path))
n = len(f.positions)
assert n == info["probe_count"], (n, info["probe_count"])
assert len(f.cells) == info["cells"]["count"] and f.dimension == info["cells"]["dimension"]
assert f.metadata == info["metadata"]
assert not path.endswith("lobes.bin") or (f.lobes is not None and len(f.lobes) > 0), "no lobes read"
assert not path.endswith("sun.bin") or len(getattr(f, "shadow_maps", None) or {}) == 1, "no shadow map read"
assert (f.sh_half and info["sh_storage"] == "float16") or (not f.sh_half and info["sh_storage"] == "float32")
for p, q in zip(range(n), info["probes"]):
    assert np.array_equal(f.positions[p], np.float32(q["position"])), p
    assert np.array_equal(f.sh[p], np.float32(q["radiance_sh"])), p
    assert f.flags[p] == q["flags"] and f.samples[p] == q["samples"], p
    assert f.irradiance_error[p] == np.float32(q["irradiance_error"]) and f.window_s[p] == np.float32(q["window"])
    assert np.array_equal(f.offset[p], np.float32(q["offset"]))
interp = Interpolator(f)
rng = np.random.default_rng(5)
lo, hi = f.positions.min(axis=0), f.positions.max(axis=0)
span = np.maximum(hi - lo, 1e-3)
points = [lo + rng.random(3) * span for _ in range(24)]           # inside the bounds
points += [lo - 0.3 * span + rng.random(3) * 1.6 * span for _ in range(12)]  # around them
outside = 0
worst = 0.0
for pt in points:
    pt = np.float32(pt)
    out = json.loads(subprocess.run([pb, "sample", path, "--at", "%.9g,%.9g,%.9g" % tuple(pt), "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    probes, w, inside = interp.weights(pt)
    outside += not inside
    got = {int(p): float(x) for p, x in zip(probes, w) if x > 0}
    want = {e["probe"]: e["weight"] for e in out["weights"] if e["weight"] > 0}
    assert inside == out["inside"], (pt, inside, out["inside"])
    assert got.keys() == want.keys(), (pt, got, want)
    for k in got:
        assert abs(got[k] - want[k]) < 2e-5, (pt, k, got[k], want[k])
    peak = max(max(abs(v) for v in e["lux"]) for e in out["irradiance"].values())
    for e in out["irradiance"].values():
        mine = interp.irradiance(pt, e["normal"])
        err = float(np.max(np.abs(mine - np.array(e["lux"])))) / max(peak, 1e-30)
        worst = max(worst, err)
        assert err < 2e-5, (pt, e["normal"], mine, e["lux"])
# SPEC §4 META: settings_hash is FNV-1a 64 of the setting lines after scene_hash's line.
meta = f.metadata
start = meta.index("\n", meta.index("scene_hash=")) + 1
stop = meta.index("settings_hash=")
h = 0xCBF29CE484222325
for byte in meta[start:stop].encode():
    h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
assert meta[stop:].splitlines()[0] == "settings_hash=%016x" % h, (meta[stop:], "%016x" % h)
assert re.fullmatch(r"inputs_hash=[0-9a-f]{16}", meta[stop:].splitlines()[1]), meta[stop:]
# One probe's own irradiance through its full encoding.
e0 = probe_irradiance(f, 0, (0.0, 1.0, 0.0))
assert np.all(np.isfinite(e0))
print("%s: %d probes, %d cells (dim %d)%s%s%s; %d points (%d outside cells), worst irradiance "
      "difference %.2g of the peak" % (path.split("/")[-1], n, len(f.cells), f.dimension,
      ", VIS0" if f.visibility_resolution else "", ", HUL0" if f.hull is not None else "",
      ", SHX0" if f.sh_high is not None else "", len(points), outside, worst))
PY
done
# A corrupted byte is refused, as the C++ reader refuses it.
cp "$T/flat.bin" "$T/bad.bin"
printf '\x55' | dd of="$T/bad.bin" bs=1 seek=200 conv=notrunc 2>/dev/null
"$PB" info "$T/bad.bin" >/dev/null 2>&1 && fail "the C++ reader took a corrupted file"
PYTHONPATH="$SRC/formats/python" "$PY" -c "
import sys
from probebake_reader import read_probe_file, ProbeFileError
try:
    read_probe_file(sys.argv[1]); sys.exit(1)
except ProbeFileError as e:
    print('corrupted file refused:', e)" "$T/bad.bin" || fail "the python reader took a corrupted file"
# formats/SPEC.md §7: both worked examples decode, and the second reads at its two points as
# the SPEC's table says (to 1e-5 of the peak, the conformance tolerance).
PYTHONPATH="$SRC/formats/python" "$PY" - "$SRC/formats/SPEC.md" <<'PY' || fail "the SPEC's worked examples"
import re, sys
import numpy as np
from probebake_reader import decode, Interpolator
dumps = [bytes(int(b, 16) for b in d.split()) for d in re.findall(r"```hex\n(.*?)```", open(sys.argv[1]).read(), re.S)]
assert [len(d) for d in dumps] == [432, 1584], [len(d) for d in dumps]
one = decode(dumps[0])
assert one.positions.tolist() == [[1.0, 2.0, -0.5]] and one.samples[0] == 256
f = decode(dumps[1])
it = Interpolator(f)
for p, inside, probes, weights, up, forward in [
        ((0.25, 0.25, 0.25), True, [0, 1, 2, 3], [0.25] * 4, 2.053892, 1.860014),
        ((0.8, 0.5, 0.1), False, [1, 2, 3], [6 / 13, 9 / 26, 5 / 26], 2.605020, 1.563997)]:
    got_probes, got_weights, got_inside = it.weights(p)
    assert got_inside == inside and list(got_probes) == probes, (p, got_probes, got_inside)
    assert np.allclose(got_weights, weights, atol=1e-7), (p, got_weights)
    assert np.all(np.abs(it.irradiance(p, (0, 1, 0)) - up) <= 1e-5 * up), (p, it.irradiance(p, (0, 1, 0)))
    assert np.all(np.abs(it.irradiance(p, (0, 0, 1)) - forward) <= 1e-5 * up), (p, it.irradiance(p, (0, 0, 1)))
print("SPEC worked examples: read as the SPEC says")
PY
# A crafted file (checksums made right again) whose tetrahedron 0 is inverted is refused by
# both readers, naming the cell (SPEC §4 CEL0).
PYTHONPATH="$SRC/formats/python" "$PY" - "$T/auto.bin" "$T/inverted.bin" <<'PY' || fail "crafting an inverted cell"
import struct, sys
from probebake_reader import crc32c
data = bytearray(open(sys.argv[1], "rb").read())
header_size, count = struct.unpack_from("<II", data, 12)
for e in range(header_size, header_size + 32 * count, 32):
    if data[e:e + 4] == b"CEL0":
        offset, length = struct.unpack_from("<QQ", data, e + 8)
        v = offset + 8  # cell 0's four vertices: swap slots 1 and 2
        data[v + 4:v + 8], data[v + 8:v + 12] = data[v + 8:v + 12], data[v + 4:v + 8]
        struct.pack_into("<I", data, e + 24, crc32c(bytes(data[offset:offset + length])))
struct.pack_into("<I", data, 36, crc32c(bytes(data[header_size:header_size + 32 * count])))
struct.pack_into("<I", data, header_size - 4, crc32c(bytes(data[:header_size - 4])))
open(sys.argv[2], "wb").write(data)
PY
"$PB" info "$T/inverted.bin" >/dev/null 2>"$T/inverted.err" && fail "the C++ reader took an inverted cell"
grep -q "cell 0 is not positively oriented" "$T/inverted.err" || fail "C++ reader: $(cat "$T/inverted.err")"
PYTHONPATH="$SRC/formats/python" "$PY" -c "
import sys
from probebake_reader import read_probe_file, ProbeFileError
try:
    read_probe_file(sys.argv[1]); sys.exit(1)
except ProbeFileError as e:
    assert 'cell 0 is not positively oriented' in str(e), e
    print('inverted cell refused:', e)" "$T/inverted.bin" || fail "the python reader took an inverted cell"
finish "python reader"
