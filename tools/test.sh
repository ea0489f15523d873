#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite under ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
cd build
# Serial: several suites run servers, fake cameras and whole replays; one at a time keeps their
# timing honest on a 2-core machine (the suite takes about 2-3 minutes).
ctest --output-on-failure --timeout 600
