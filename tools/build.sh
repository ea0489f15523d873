#!/usr/bin/env bash
# Configures and builds evigrid in build/ (RelWithDebInfo). Extra arguments go to cmake --build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
# ccache across clones: paths below the checkout are hashed relative to it, and the working
# directory is not hashed, so a fresh clone on the same machine reuses earlier compilations.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build build -j2 "$@"
