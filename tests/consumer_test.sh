#!/usr/bin/env bash
# cmake --install the project into a temporary prefix, build tests/consumer against it with
# find_package(probebake), and read a probe file with it: the package an engine would use.
# Usage: consumer_test.sh path/to/build path/to/source path/to/probebake
set -euo pipefail
BUILD=$1
SRC=$2
PB=$3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$BUILD" --prefix "$T/prefix" >/dev/null
cmake -S "$SRC/tests/consumer" -B "$T/build" -DCMAKE_PREFIX_PATH="$T/prefix" >/dev/null
cmake --build "$T/build" >/dev/null
# The consumer links nothing but the formats library (and the C++ runtime).
if ldd "$T/build/consumer" | grep -qiE 'embree|tet|OpenImageIO|tbb|gltf'; then
  echo "FAIL: the consumer links a baker dependency"; ldd "$T/build/consumer"; exit 1
fi
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/p.bin" --samples 16
out=$("$T/build/consumer" "$T/p.bin" 0 0.3 0)
echo "$out"
echo "$out" | grep -qE '^probes [0-9]+ cell [0-9]+ E' || { echo "FAIL: consumer output"; exit 1; }
