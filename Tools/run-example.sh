#!/usr/bin/env bash
# The README's main job: install the dependencies, build, and mesh the bundled two-material
# sample volume, printing the mesh's quality summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash Tools/install-deps.sh
bash Tools/build.sh
mkdir -p build/example
build/bin/voxeltet Data/two-materials-48.vti -n 2000 -o build/example/two-materials.vtu "$@"
