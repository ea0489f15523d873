#!/usr/bin/env bash
# Runs the LD-MRS decoder fuzzer (tests/fuzz/fuzz_ldmrs_decoder.cpp) for a bounded time on the seed
# corpus in tests/fuzz/corpus/ldmrs. Builds it first with the `fuzz` preset (clang-14, libFuzzer,
# ASan+UBSan) unless --no-build. Exit status non-zero when the fuzzer finds a crash (the reproducer
# is left in the working directory as crash-*).
#   tools/fuzz.sh [--time SECONDS] [--build-dir DIR] [--no-build]
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
time_s=60
build_dir="$src/build-fuzz"
build=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --time) time_s="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if [[ $build -eq 1 ]]; then
  cmake -S "$src" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVIGRID_FUZZ=ON \
    -DEVIGRID_BUILD_BENCH=OFF -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 > /dev/null
  cmake --build "$build_dir" -j2 --target fuzz_ldmrs_decoder
fi
fuzzer="$build_dir/tests/fuzz/fuzz_ldmrs_decoder"
[[ -x "$fuzzer" ]] || { echo "fuzz.sh: $fuzzer not built (configure with EVIGRID_FUZZ=ON)" >&2; exit 2; }
# Work on a copy so that new inputs do not pile up in the checkout.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$src"/tests/fuzz/corpus/ldmrs/* "$work/"
cd "$build_dir"
"$fuzzer" -max_total_time="$time_s" -seed=1 -max_len=70000 -timeout=10 -print_final_stats=1 "$work"
