#!/usr/bin/env bash
# Installs what VoxelTet needs to build and test on Debian 12 (run as root).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(cmake ninja-build g++ git paraview paraview-dev python3-paraview qtbase5-dev
  libcgal-dev libtbb-dev libeigen3-dev libgtest-dev python3-numpy xvfb xauth
  python3-scipy mricron-data libcgal-demo)
# mricron-data: the brain atlases of Testing/RealData (/usr/share/mricron/templates);
# libcgal-demo: CGAL's demo images (/usr/share/doc/libcgal-dev/data.tar.gz: skull_2.9.inr,
# liver.inr.gz), extracted into the build tree by the tests; python3-scipy: their measures.
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
