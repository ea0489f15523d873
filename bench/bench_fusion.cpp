// Throughput of the grid fusion kernel (Dempster, with the conflict plane) per SIMD path on 256²,
// 1024² and 4096² cells, of the grid quality reduction, and of a plain memcpy moving the same
// number of bytes, so the kernel's share of the memory bandwidth reads off one run (64² is an extra,
// L2-resident case).
//
// Bytes are counted as traffic (read + written): the kernel reads 8 planes and writes 5 (52 B per
// cell); BM_Copy copies 26 B per cell, i.e. also 52 B of traffic per cell. items/s = cells/s.
#include <cstddef>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "evigrid/fusion_kernel.hpp"
#include "evigrid/quality.hpp"
#include "tests/core/random_bba.hpp"

namespace evigrid {
namespace {

constexpr std::size_t kFusionBytesPerCell = (8 + 5) * sizeof(float);
constexpr std::size_t kQualityBytesPerCell = 4 * sizeof(float);
const int kSides[] = {64, 256, 1024, 4096};  // 64²: 213 KB of traffic, fits L2

struct Inputs {
  EvidenceGrid a, b, out;
  AlignedFloats conflict;
};

// One set of grids per side, built once and shared by every case of that side.
Inputs& inputs(int side) {
  static std::map<int, std::unique_ptr<Inputs>> cache;
  auto& slot = cache[side];
  if (!slot) {
    testing::RandomBba gen(static_cast<std::uint64_t>(side));
    slot = std::make_unique<Inputs>();
    slot->a = gen.grid(side, side);
    slot->b = gen.grid(side, side);
    slot->out = EvidenceGrid(slot->a.geometry());
    slot->conflict = make_aligned_floats(slot->a.cells());
  }
  return *slot;
}

void bm_fusion(benchmark::State& state, SimdPath path, int side) {
  Inputs& in = inputs(side);
  const std::span<float> conflict(in.conflict.get(), in.a.cells());
  for (auto _ : state) {
    fuse_dempster(in.a, in.b, in.out, conflict, path);
    benchmark::DoNotOptimize(in.out.free().data());
    benchmark::ClobberMemory();
  }
  const auto cells = static_cast<std::int64_t>(in.a.cells());
  state.SetItemsProcessed(state.iterations() * cells);
  state.SetBytesProcessed(state.iterations() * cells * static_cast<std::int64_t>(kFusionBytesPerCell));
}

void bm_quality(benchmark::State& state, SimdPath path, int side) {
  Inputs& in = inputs(side);
  for (auto _ : state) {
    GridQuality q = grid_quality(in.a, path);
    benchmark::DoNotOptimize(q);
  }
  const auto cells = static_cast<std::int64_t>(in.a.cells());
  state.SetItemsProcessed(state.iterations() * cells);
  state.SetBytesProcessed(state.iterations() * cells * static_cast<std::int64_t>(kQualityBytesPerCell));
}

void bm_copy(benchmark::State& state, int side) {
  const std::size_t cells = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  const std::size_t bytes = cells * kFusionBytesPerCell / 2;
  std::vector<char> src(bytes, 1), dst(bytes, 0);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cells));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(2 * bytes));
}

bool register_all() {
  for (int side : kSides) {
    const std::string n = std::to_string(side);
    benchmark::RegisterBenchmark(("BM_Copy/" + n).c_str(), bm_copy, side)->Unit(benchmark::kMicrosecond);
    for (SimdPath p : available_paths()) {
      const std::string name = std::string(to_string(p)) + "/" + n;
      benchmark::RegisterBenchmark(("BM_FuseDempster/" + name).c_str(), bm_fusion, p, side)
          ->Unit(benchmark::kMicrosecond);
    }
    for (SimdPath p : available_paths()) {
      const std::string name = std::string(to_string(p)) + "/" + n;
      benchmark::RegisterBenchmark(("BM_GridQuality/" + name).c_str(), bm_quality, p, side)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}

[[maybe_unused]] const bool kRegistered = register_all();

}  // namespace
}  // namespace evigrid
