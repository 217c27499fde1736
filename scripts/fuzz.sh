#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Fuzzes the probes.bin reader with libFuzzer under ASan+UBSan (clang), seeded from valid files.
#   scripts/fuzz.sh [RUNS]      (default 300000 executions of the checked reader, as CI runs it;
#                               UNCHECKED_RUNS, default RUNS / 3, of the unchecked one, whose
#                               every mutation reaches the chunk parsers: 14x slower a run)
# Needs a built probebake for the seeds ($PROBEBAKE, default build/apps/probebake). Findings
# land in $FUZZ_DIR/findings/ (default build-fuzz) and fail the run; copy each into
# tests/fuzz/regressions/, where a unit test keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-300000}
OUT=${FUZZ_DIR:-build-fuzz}
mkdir -p "$OUT/corpus" "$OUT/findings"
# Two builds: the real reader, and one with checksums off so mutations reach the chunk parsers.
for variant in checked unchecked; do
  flags=()
  [ $variant = unchecked ] && flags=(-DPROBEBAKE_FUZZING_SKIP_CHECKSUMS)
  clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    "${flags[@]}" -Iformats/include formats/src/*.cpp tests/fuzz/probe_file_fuzz.cpp \
    -o "$OUT/probe_file_fuzz_$variant"
done
# Seeds: small valid files of every cell dimension, float32 and float16, and with bands 4 and 6
# (chunk SHX0: every probe at order 6, and a point light so the automatic choice mixes orders).
PB=${PROBEBAKE:-build/apps/probebake}
echo '[[0,0,0]]' >"$OUT/p1.json"
echo '[[0,0,0],[0.5,0.5,0.5]]' >"$OUT/p2.json"
echo '[[0,0,0],[0.5,0,0],[0,0,0.5]]' >"$OUT/p3.json"
echo '[[0,0,0],[0.5,0,0],[0,0.5,0],[0,0,0.5],[0.3,0.3,0.3]]' >"$OUT/p5.json"
for p in 1 2 3 5; do
  "$PB" -q scenes/furnace_box.gltf -o "$OUT/corpus/seed$p.bin" --positions "$OUT/p$p.json" --samples 4 \
    --visibility-resolution 2
  "$PB" -q scenes/furnace_box.gltf -o "$OUT/corpus/seed${p}h.bin" --positions "$OUT/p$p.json" --samples 4 \
    --sh-half --visibility-resolution 0
  "$PB" -q scenes/furnace_box.gltf -o "$OUT/corpus/seed${p}x.bin" --positions "$OUT/p$p.json" --samples 4 \
    --sh-order 6 --visibility-resolution 0
done
"$PB" -q scenes/point_light_room.gltf -o "$OUT/corpus/seed_auto.bin" --samples 16 --grid-divisions 3 \
  --placement grid --visibility-resolution 0
UNCHECKED_RUNS=${UNCHECKED_RUNS:-$((RUNS / 3))}
for variant in checked unchecked; do
  runs=$RUNS
  [ $variant = unchecked ] && runs=$UNCHECKED_RUNS
  echo "fuzz ($variant checksums): $runs runs"
  "$OUT/probe_file_fuzz_$variant" -runs="$runs" -max_len=8192 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$OUT/findings/" -print_final_stats=1 "$OUT/corpus" 2>"$OUT/$variant.log" ||
    { tail -n 40 "$OUT/$variant.log"; exit 1; }
  grep -E '^(Done|stat::(number_of_executed_units|new_units_added|peak_rss_mb))' "$OUT/$variant.log"
done

# The scene inputs (glTF text and binary, positions files) through the real importers, seeded
# from the bundled scenes and the malformed corpus. The first byte of an input picks the
# reader (0 .gltf, 1 .glb, 2 positions file).
SCENE_RUNS=${SCENE_RUNS:-$((RUNS / 10))}
mkdir -p "$OUT/scene_corpus"
CXXFLAGS_FUZZ=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -Ilib -Iformats/include -I/usr/include/OpenImageIO -DPROBEBAKE_VERSION=\"fuzz\")
clang++ "${CXXFLAGS_FUZZ[@]}" tests/fuzz/scene_input_fuzz.cpp lib/import/gltf_import.cpp \
  lib/import/texture.cpp lib/import/scene.cpp lib/import/positions_file.cpp \
  lib/core/image_io.cpp lib/core/progress.cpp lib/core/atomic_file.cpp formats/src/*.cpp \
  -ltinygltf -lOpenImageIO -lOpenImageIO_Util -o "$OUT/scene_input_fuzz"
i=0
for f in scenes/*.gltf tests/malformed/*.gltf tests/malformed/*.glb tests/golden/coplanar/positions.json; do
  case $f in *.glb) k='\x01' ;; *.json) k='\x02' ;; *) k='\x00' ;; esac
  { printf "$k"; cat "$f"; } >"$OUT/scene_corpus/seed$i"
  i=$((i + 1))
done
echo "fuzz (scene inputs): $SCENE_RUNS runs"
# Full stacks for leaks (libstdc++ frames hide the caller otherwise), so the suppression matches.
ASAN_OPTIONS=fast_unwind_on_malloc=0 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp \
  "$OUT/scene_input_fuzz" -runs="$SCENE_RUNS" -max_len=65536 -rss_limit_mb=2048 -timeout=20 \
  -artifact_prefix="$OUT/findings/" -print_final_stats=1 "$OUT/scene_corpus" 2>"$OUT/scene.log" ||
  { tail -n 40 "$OUT/scene.log"; exit 1; }
grep -E '^(Done|stat::(number_of_executed_units|new_units_added|peak_rss_mb))' "$OUT/scene.log"
