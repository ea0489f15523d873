#!/usr/bin/env bash
# Runs a libFuzzer target of tests/fuzz for a bounded time on its seed corpus (tests/fuzz/corpus/...):
#   fuzz_ldmrs_decoder (default): the LD-MRS stream and payload decoders (corpus ldmrs);
#   fuzz_map_load: the persistent map loader, with and without recomputed checksums (corpus map);
#   fuzz_candump: the candump-log reader and CAN odometry decoding (corpus candump);
#   fuzz_robotcar_log: a RobotCar log folder's index, INS, VO and calibration files and a scan (corpus robotcar);
#   fuzz_config: the config reader on a YAML text (corpus config);
#   all: each in turn, SECONDS each.
# Builds first with the `fuzz` preset (clang-14, libFuzzer, ASan+UBSan) unless --no-build. Exit
# status non-zero when a fuzzer finds a crash (the reproducer is left in the build folder as crash-*).
#   tools/fuzz.sh [--target NAME|all] [--time SECONDS] [--build-dir DIR] [--no-build]
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
time_s=60
build_dir="$src/build-fuzz"
build=1
target=fuzz_ldmrs_decoder
while [[ $# -gt 0 ]]; do
  case "$1" in
    --time) time_s="$2"; shift 2 ;;
    --target) target="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
case "$target" in
  all) targets=(fuzz_ldmrs_decoder fuzz_map_load fuzz_candump fuzz_robotcar_log fuzz_config) ;;
  fuzz_ldmrs_decoder|fuzz_map_load|fuzz_candump|fuzz_robotcar_log|fuzz_config) targets=("$target") ;;
  *) echo "fuzz.sh: unknown target $target" >&2; exit 2 ;;
esac
corpus_of() {
  case "$1" in
    fuzz_ldmrs_decoder) echo ldmrs ;;
    fuzz_map_load) echo map ;;
    fuzz_candump) echo candump ;;
    fuzz_robotcar_log) echo robotcar ;;
    fuzz_config) echo config ;;
  esac
}
if [[ $build -eq 1 ]]; then
  cmake -S "$src" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVIGRID_FUZZ=ON \
    -DEVIGRID_BUILD_BENCH=OFF -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 > /dev/null
  cmake --build "$build_dir" -j2 --target "${targets[@]}"
fi
# Work on copies so that new inputs do not pile up in the checkout.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
status=0
for t in "${targets[@]}"; do
  fuzzer="$build_dir/tests/fuzz/$t"
  [[ -x "$fuzzer" ]] || { echo "fuzz.sh: $fuzzer not built (configure with EVIGRID_FUZZ=ON)" >&2; exit 2; }
  mkdir -p "$work/$t"
  cp "$src/tests/fuzz/corpus/$(corpus_of "$t")"/* "$work/$t/"
  # The shipped configs seed the config reader (no copy of them in the corpus to go stale).
  if [[ $t == fuzz_config ]]; then cp "$src"/config/*.yaml "$work/$t/"; fi
  (cd "$build_dir" && "$fuzzer" -max_total_time="$time_s" -seed=1 -max_len=70000 -timeout=10 \
     -print_final_stats=1 "$work/$t") || status=$?
done
exit $status
