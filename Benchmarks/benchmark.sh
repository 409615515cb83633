#!/usr/bin/env bash
# The benchmark of issue 7 in one command: VoxelTet against CGAL Mesh_3 and TetGen on the same
# volumes at the same vertex count. Installs tetgen and python3-matplotlib if missing (Debian),
# builds the benchmark targets, runs the cases, writes the tables (stdout and
# $BUILD_DIR/benchmark/results.md, .csv) and the quality histograms (Documentation/images/).
#   Benchmarks/benchmark.sh                      the synthetic cases (the 512^3 one needs ~16 GB)
#   Benchmarks/benchmark.sh --cases sphere-50,sphere-100 --meshers voxeltet,cgal
#   Benchmarks/benchmark.sh --cases realdata --meshers voxeltet,cgal-opt --repeat 3  (BENCHMARKS.md)
# Environment: BUILD_DIR (default build), OUT_DIR (default $BUILD_DIR/benchmark).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
out="${OUT_DIR:-$build/benchmark}"

missing=()
command -v tetgen >/dev/null || missing+=(tetgen)
/usr/bin/python3.11 -c "import matplotlib" 2>/dev/null || missing+=(python3-matplotlib)
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get install -y --no-install-recommends "${missing[@]}"
fi

if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DPython3_EXECUTABLE=/usr/bin/python3.11
fi
ninja -C "$build" voxeltet-benchmark voxeltet-bench-pipeline voxeltet-peer-cgal \
  voxeltet-peer-tetgen

mkdir -p "$out"
{
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "nproc: $(nproc)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "memory: $(grep MemTotal /proc/meminfo | awk '{printf "%.1f GiB", $2 / 1048576}')"
  echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "tetgen: $(dpkg-query -W -f='${Version}' tetgen 2>/dev/null || echo unknown)"
  echo "cgal: $(dpkg-query -W -f='${Version}' libcgal-dev 2>/dev/null || echo unknown)"
  echo "command: Benchmarks/benchmark.sh $*"
} > "$out/machine.txt"
cat "$out/machine.txt"

"$build/bin/voxeltet-benchmark" --out "$out" --tools "$build/bin" "$@"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
/usr/bin/python3.11 Benchmarks/plot_quality.py "$out/qualities.csv" Documentation/images
