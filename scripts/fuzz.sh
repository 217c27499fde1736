#!/usr/bin/env bash
# Fuzzes the probes.bin reader with libFuzzer under ASan+UBSan (clang), seeded from valid files.
#   scripts/fuzz.sh [RUNS]      (default 300000 executions per build, as CI runs it)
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
# Seeds: small valid files of every cell dimension, float32 and float16.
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
done
for variant in checked unchecked; do
  echo "fuzz ($variant checksums): $RUNS runs"
  "$OUT/probe_file_fuzz_$variant" -runs="$RUNS" -max_len=8192 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$OUT/findings/" -print_final_stats=1 "$OUT/corpus" 2>"$OUT/$variant.log" ||
    { tail -n 40 "$OUT/$variant.log"; exit 1; }
  grep -E '^(Done|stat::(number_of_executed_units|new_units_added|peak_rss_mb))' "$OUT/$variant.log"
done
