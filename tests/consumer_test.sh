#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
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
if ldd "$T/build/consumer" | grep -qiE 'embree|tet|OpenEXR|png|jpeg|webp|tbb|gltf'; then
  echo "FAIL: the consumer links a baker dependency"; ldd "$T/build/consumer"; exit 1
fi
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/p.bin" --samples 16
out=$("$T/build/consumer" "$T/p.bin" 0 0.3 0)
echo "$out"
echo "$out" | grep -qE '^probes [0-9]+ cell [0-9]+ E' || { echo "FAIL: consumer output"; exit 1; }
# A file with bands 4 and 6 (chunk SHX0) reads through the same L2-only path, with the same L2
# coefficients as an L2 bake with the same seed: the consumer prints the same irradiance.
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/l2.bin" --samples 16 --sh-order 2
"$PB" -q "$SRC/scenes/cornell_box.gltf" -o "$T/l6.bin" --samples 16 --sh-order 6
cmp -s "$T/l2.bin" "$T/l6.bin" && { echo "FAIL: --sh-order 6 wrote the L2 file"; exit 1; }
a=$("$T/build/consumer" "$T/l2.bin" 0 0.3 0)
b=$("$T/build/consumer" "$T/l6.bin" 0 0.3 0)
[ "$a" = "$b" ] || { echo "FAIL: L2 path differs with higher bands: '$a' vs '$b'"; exit 1; }
echo "L2-only read of a file with bands 4 and 6: $b"

# formats/ on its own (no parent project, no baker dependencies): configure, build, install,
# then build the consumer against that prefix with CMake and with pkg-config.
cmake -S "$SRC/formats" -B "$T/fbuild" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$T/fbuild" >/dev/null
cmake --install "$T/fbuild" --prefix "$T/fprefix" >/dev/null
[ -f "$T/fprefix/share/probebake/LICENSE" ] || { echo "FAIL: formats installs no LICENSE"; exit 1; }
cmake -S "$SRC/tests/consumer" -B "$T/fconsumer" -DCMAKE_PREFIX_PATH="$T/fprefix" >/dev/null
cmake --build "$T/fconsumer" >/dev/null
c=$("$T/fconsumer/consumer" "$T/l2.bin" 0 0.3 0)
[ "$c" = "$a" ] || { echo "FAIL: standalone formats build reads differently: '$c' vs '$a'"; exit 1; }
pc=$(find "$T/fprefix" -name probebake-formats.pc)
[ -n "$pc" ] || { echo "FAIL: formats installs no probebake-formats.pc"; exit 1; }
flags=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs probebake-formats)
# shellcheck disable=SC2086
g++ "$SRC/tests/consumer/main.cpp" -o "$T/pkgconsumer" $flags
p=$("$T/pkgconsumer" "$T/l2.bin" 0 0.3 0)
[ "$p" = "$a" ] || { echo "FAIL: the pkg-config build reads differently: '$p' vs '$a'"; exit 1; }
echo "formats standalone: cmake -S formats builds and installs; CMake and pkg-config consumers agree"
