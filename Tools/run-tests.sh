#!/usr/bin/env bash
# The README's test command: install the dependencies, build, run the whole ctest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash Tools/install-deps.sh
bash Tools/build.sh
cd build
env -u DISPLAY ctest --output-on-failure -j 2 --timeout 900
