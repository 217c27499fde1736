#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Fuzzes probebake's readers with libFuzzer under ASan+UBSan (clang), each seeded from valid
# files: the probes.bin reader, the scene inputs, the plan and shard readers, and --config.
#   scripts/fuzz.sh [RUNS]      (default 300000 executions of the checked probe-file reader, as
#                               CI runs it; UNCHECKED_RUNS, default RUNS / 3, of the unchecked
#                               one, whose every mutation reaches the chunk parsers: 14x slower
#                               a run; SCENE_RUNS RUNS / 10; PLAN_RUNS RUNS of each plan/shard
#                               reader; CONFIG_RUNS RUNS / 100, a file and a parse each)
# Needs a built probebake for the seeds ($PROBEBAKE, default build/apps/probebake) and its
# build's libraries for the config target. Findings land in $FUZZ_DIR/findings/ (default
# build-fuzz) and fail the run; copy each into tests/fuzz/regressions/, where a unit test keeps
# it fixed. FUZZ_SECONDS, when set, runs each target for that long instead (a campaign).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-300000}
OUT=${FUZZ_DIR:-build-fuzz}
PB=${PROBEBAKE:-build/apps/probebake}
BUILD_DIR=$(dirname "$(dirname "$PB")")
VERSION=$("$PB" --version | cut -d' ' -f2)  # the seeds' build: plans and shards name it
rm -rf "$OUT/obj"  # objects are made once a run (below), never kept across runs
mkdir -p "$OUT/corpus" "$OUT/findings" "$OUT/obj"
CXXFLAGS_FUZZ=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -Ilib -Iformats/include -I/usr/include/OpenEXR -I/usr/include/Imath -DPROBEBAKE_VERSION=\"$VERSION\")
IMAGE_LIBS="-lOpenEXR-3_1 -lIex-3_1 -lIlmThread-3_1 -lImath-3_1 -lpng -ljpeg -lwebp"
# Objects shared by the targets, once per variant: the real readers, and with checksums off so
# that mutations reach the parsers.
objects() {  # variant, then sources: prints the objects
  local variant=$1 f o flags=()
  shift
  [ "$variant" = unchecked ] && flags=(-DPROBEBAKE_FUZZING_SKIP_CHECKSUMS)
  for f in "$@"; do
    o="$OUT/obj/$variant.$(echo "$f" | tr / _).o"
    [ "$o" -nt "$f" ] || clang++ "${CXXFLAGS_FUZZ[@]}" -fsanitize=fuzzer-no-link "${flags[@]}" -c "$f" -o "$o"
    echo "$o"
  done
}
# run NAME RUNS TARGET CORPUS [libFuzzer options]: a run (or FUZZ_SECONDS of one), its stats.
run() {
  local name=$1 runs=$2 target=$3 corpus=$4 limit
  shift 4
  limit=-runs="$runs"
  [ -n "${FUZZ_SECONDS:-}" ] && limit=-max_total_time="$FUZZ_SECONDS"
  echo "fuzz ($name): ${FUZZ_SECONDS:+$FUZZ_SECONDS s}${FUZZ_SECONDS:-$runs runs}"
  "$target" "$limit" -rss_limit_mb=2048 -artifact_prefix="$OUT/findings/" -print_final_stats=1 \
    "$@" "$corpus" 2>"$OUT/$name.log" || { tail -n 40 "$OUT/$name.log"; exit 1; }
  grep -E '^(Done|stat::(number_of_executed_units|new_units_added|peak_rss_mb))' "$OUT/$name.log"
}
for variant in checked unchecked; do
  flags=()
  [ $variant = unchecked ] && flags=(-DPROBEBAKE_FUZZING_SKIP_CHECKSUMS)
  mapfile -t formats < <(objects $variant formats/src/*.cpp)
  clang++ "${CXXFLAGS_FUZZ[@]}" "${flags[@]}" tests/fuzz/probe_file_fuzz.cpp "${formats[@]}" \
    -o "$OUT/probe_file_fuzz_$variant"
  mapfile -t plan < <(objects $variant lib/pipeline/plan_file.cpp lib/core/atomic_file.cpp lib/core/interrupt.cpp)
  clang++ "${CXXFLAGS_FUZZ[@]}" "${flags[@]}" tests/fuzz/plan_file_fuzz.cpp "${plan[@]}" "${formats[@]}" \
    -o "$OUT/plan_file_fuzz_$variant"
done
# Seeds: small valid files of every cell dimension, float32 and float16, and with bands 4 and 6
# (chunk SHX0: every probe at order 6, and a point light so the automatic choice mixes orders).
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
run "probe file, checked checksums" "$RUNS" "$OUT/probe_file_fuzz_checked" "$OUT/corpus" -max_len=8192 -timeout=10
run "probe file, unchecked checksums" "$UNCHECKED_RUNS" "$OUT/probe_file_fuzz_unchecked" "$OUT/corpus" \
  -max_len=8192 -timeout=10

# The scene inputs (glTF text and binary, positions files) through the real importers, seeded
# from the bundled scenes and the malformed corpus. The first byte of an input picks the
# reader (0 .gltf, 1 .glb, 2 positions file).
SCENE_RUNS=${SCENE_RUNS:-$((RUNS / 10))}
mkdir -p "$OUT/scene_corpus"
mapfile -t scene < <(objects checked lib/import/gltf_import.cpp lib/import/texture.cpp lib/import/scene.cpp \
  lib/import/positions_file.cpp lib/core/image_io.cpp lib/core/progress.cpp)
clang++ "${CXXFLAGS_FUZZ[@]}" tests/fuzz/scene_input_fuzz.cpp "${scene[@]}" \
  "$OUT/obj/checked.lib_core_atomic_file.cpp.o" "$OUT/obj/checked.lib_core_interrupt.cpp.o" \
  "$OUT"/obj/checked.formats_src_*.o -ltinygltf $IMAGE_LIBS -o "$OUT/scene_input_fuzz"
i=0
for f in scenes/*.gltf tests/malformed/*.gltf tests/malformed/*.glb tests/golden/coplanar/positions.json; do
  case $f in *.glb) k='\x01' ;; *.json) k='\x02' ;; *) k='\x00' ;; esac
  { printf "$k"; cat "$f"; } >"$OUT/scene_corpus/seed$i"
  i=$((i + 1))
done
# Full stacks for leaks (libstdc++ frames hide the caller otherwise).
ASAN_OPTIONS=fast_unwind_on_malloc=0 \
  run "scene inputs" "$SCENE_RUNS" "$OUT/scene_input_fuzz" "$OUT/scene_corpus" -max_len=65536 -timeout=20

# Plans and shards (the first byte picks the reader: even a plan, odd a shard), seeded from
# real ones: given positions and a grid, the depth maps on and off.
PLAN_RUNS=${PLAN_RUNS:-$RUNS}
mkdir -p "$OUT/plan_corpus"
"$PB" plan -q scenes/furnace_box.gltf -o "$OUT/a.pbp" --positions "$OUT/p5.json" --samples 4 --visibility-resolution 2
"$PB" bake-shard -q "$OUT/a.pbp" --shard 1/2 -o "$OUT/a.shard"
"$PB" plan -q scenes/point_light_room.gltf -o "$OUT/b.pbp" --samples 4 --grid-divisions 2 --placement grid \
  --visibility-resolution 0
"$PB" bake-shard -q "$OUT/b.pbp" --shard 0/3 -o "$OUT/b.shard"
for f in a.pbp b.pbp; do { printf '\x00'; cat "$OUT/$f"; } >"$OUT/plan_corpus/$f"; done
for f in a.shard b.shard; do { printf '\x01'; cat "$OUT/$f"; } >"$OUT/plan_corpus/$f"; done
for variant in checked unchecked; do
  run "plans and shards, $variant checksums" "$PLAN_RUNS" "$OUT/plan_file_fuzz_$variant" "$OUT/plan_corpus" \
    -max_len=65536 -timeout=10
done

# --config files through the bake's command line, seeded from configs of every kind of value.
CONFIG_RUNS=${CONFIG_RUNS:-$((RUNS / 100))}
mkdir -p "$OUT/config_corpus"
mapfile -t config < <(objects checked apps/probebake/bake_options.cpp apps/probebake/option_groups.cpp \
  lib/settings/pipeline_settings.cpp lib/settings/quality.cpp)
clang++ "${CXXFLAGS_FUZZ[@]}" -Iapps/probebake tests/fuzz/config_fuzz.cpp "${config[@]}" \
  "$OUT/obj/checked.lib_core_atomic_file.cpp.o" "$OUT/obj/checked.lib_core_interrupt.cpp.o" \
  "$OUT/obj/checked.lib_core_progress.cpp.o" "$BUILD_DIR/lib/libprobebake_lib.a" \
  "$BUILD_DIR/formats/libprobebake_formats.a" -ltbb -lembree3 -ltinygltf $IMAGE_LIBS \
  -ltet -o "$OUT/config_fuzz"
printf 'samples = 16\nquality = "draft"\n' >"$OUT/config_corpus/a.toml"
printf '# a bake\nsky = "1,1,1"\nspacing = 0.25\nthreads = 2\n[section]\nseed = 3\n' >"$OUT/config_corpus/b.toml"
printf 'target-error = 0.05\nradiance-cache = "bounce"\nsh-order = "auto"\nprune-error = 0.1\n' \
  >"$OUT/config_corpus/c.toml"
printf "positions = 'p.json'\nplacement = \"markers\"\nmax-probes = 1000\nstrict = true\n" >"$OUT/config_corpus/d.toml"
run "config files" "$CONFIG_RUNS" "$OUT/config_fuzz" "$OUT/config_corpus" -max_len=4096 -timeout=10 -close_fd_mask=2
