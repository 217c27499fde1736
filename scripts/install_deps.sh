#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# Installs probebake's build and test dependencies from Debian 12's archive: only what is
# missing, quietly. Idempotent: on a machine that has everything it installs nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config python3 python3-numpy python3-jsonschema
  libembree-dev libtinygltf-dev libopenexr-dev libpng-dev libjpeg-dev libwebp-dev libtet1.5-dev
  libglm-dev libtbb-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libbenchmark-dev clang libclang-rt-14-dev
  openimageio-tools  # idiff and oiiotool: the golden tests compare EXRs with them
  slurm-wlm munge  # the Slurm test's single-node cluster (tests/slurm_test.sh)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install_deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
