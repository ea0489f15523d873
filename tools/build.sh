#!/usr/bin/env bash
# Configures and builds evigrid in build/ (RelWithDebInfo). Extra arguments go to cmake --build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build build -j2 "$@"
