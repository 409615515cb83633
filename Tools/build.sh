#!/usr/bin/env bash
# Configures and builds VoxelTet into ./build (Release, Ninja, against Debian's ParaView 5.11).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3.11 -DCMAKE_INSTALL_PREFIX="${VOXELTET_PREFIX:-/usr/local}"
cmake --build build -j "$(nproc)"
