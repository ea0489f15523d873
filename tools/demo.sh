#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on the built-in default:
# a simulated drive (sim/) mapped end to end (out/), then scored against its ground truth
# (out/eval.json, out/eval_fused_errors.png and a table).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
./build/tools/evigrid sim --config config/sim.yaml --out sim
./build/tools/evigrid replay sim --config config/sim.yaml --out out
./build/tools/evigrid eval out --config config/sim.yaml --truth sim
