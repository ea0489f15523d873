// Laser grid build per scan (µs per scan, points per second) and the laser branch per frame
// (ray casting, LG ⊕ SG', temporal merge of the fused and laser-only layers, life-long update)
// on a 400×400 local grid, with heap allocations per iteration counted by a replaced operator new.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/alloc_counter.hpp"
#include "evigrid/global_map.hpp"
#include "evigrid/laser_model.hpp"
#include "evigrid/ldmrs_geometry.hpp"
#include "evigrid/lifelong.hpp"
#include "evigrid/sensor_fusion.hpp"

namespace evigrid {
namespace {

// 400 × 400 cells of 0.25 m: ±50 m around the vehicle, the LD-MRS's trusted range.
GridGeometry bench_geometry() { return GridGeometry{0.25, -50.0, -50.0, 400, 400, Frame::kVehicle}; }

// A street: building fronts at y = ±9 m, a parked car row at y = 5.5 m from x = 8 to 30 m, a
// building across the road at x = 45 m; 4 layers over 85° every `step_deg`, 2 cm range noise.
LaserScan street_scan(double step_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  LaserScan s;
  for (int layer = 0; layer < kLdmrsLayerCount; ++layer) {
    const double el = kLdmrsLayerElevationRad[static_cast<std::size_t>(layer)];
    for (double a_deg = -42.5; a_deg <= 42.5; a_deg += step_deg) {
      const double a = a_deg * kDegToRad;
      const double ca = std::cos(a);
      const double sa = std::sin(a);
      double r = 45.0 / std::max(ca, 1e-6);
      if (std::abs(sa) > 1e-6) r = std::min(r, 9.0 / std::abs(sa));
      if (sa > 1e-6) {
        const double rc = 5.5 / sa;
        const double xc = rc * ca;
        if (xc > 8.0 && xc < 30.0) r = std::min(r, rc);
      }
      r += noise(rng);
      LaserPoint p;
      p.x_m = static_cast<float>(r * ca * std::cos(el));
      p.y_m = static_cast<float>(r * sa * std::cos(el));
      p.z_m = static_cast<float>(-r * std::sin(el));
      p.layer = static_cast<std::int8_t>(layer);
      s.points.push_back(p);
    }
  }
  return s;
}

void BM_BuildLaserGrid(benchmark::State& state) {
  const double step_deg = state.range(0) / 1000.0;
  const LaserScan scan = street_scan(step_deg, 1);
  EvidenceGrid lg(bench_geometry());
  LaserGridScratch scratch;
  const Pose3 pose = pose_from_xyzrpy(1.5, 0.0, 0.5, 0.0, 0.0, 0.0);
  const LaserModelParams params;
  build_laser_grid(scan, pose, params, lg, scratch);  // warm-up
  const long long alloc0 = bench::allocations();
  for (auto _ : state) {
    build_laser_grid(scan, pose, params, lg, scratch);
    benchmark::DoNotOptimize(lg.occ().data());
  }
  const auto iters = static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(scan.points.size());
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(scan.points.size()) * iters, benchmark::Counter::kIsRate);
  state.counters["allocs_per_scan"] = static_cast<double>(bench::allocations() - alloc0) / iters;
  state.counters["free_cells"] = static_cast<double>(scratch.stats.free_cells);
}
// Angular steps 0.25° (1364 points) and 0.125° (2724 points).
BENCHMARK(BM_BuildLaserGrid)->Arg(250)->Arg(125)->Unit(benchmark::kMicrosecond);

void BM_LaserBranchPerFrame(benchmark::State& state) {
  const LaserScan scan = street_scan(0.25, 2);
  const GridGeometry geo = bench_geometry();
  EvidenceGrid lg(geo);
  EvidenceGrid sg(geo);  // vacuous stereo grid: the laser branch alone, fusion still performed
  EvidenceGrid fg(geo);
  std::vector<float> conflict(geo.cells());
  LaserGridScratch scratch;
  GlobalMap map(GlobalMapParams{0.25, 128});
  LifelongLayer lifelong(map.params());
  MergeReport report;
  const Pose3 pose = pose_from_xyzrpy(1.5, 0.0, 0.5, 0.0, 0.0, 0.0);
  const LaserModelParams lp;
  const TemporalParams tp;
  const LifelongParams llp;
  // The vehicle drives along a straight road at 10 m/s, 12.5 Hz; warm-up over a loop of frames
  // so that the tiles it revisits exist. Each iteration is one frame at the same place modulo the
  // loop, so the map stops growing after warm-up.
  constexpr int kLoop = 50;
  std::int64_t t_us = 1'000'000;
  int k = 0;
  auto frame = [&]() {
    build_laser_grid(scan, pose, lp, lg, scratch);
    fuse_laser_stereo(lg, sg, fg, conflict);
    const Pose2 at{0.8 * (k % kLoop), 0.0, 0.0};
    merge_into_global(map, lg, at, tp, MapLayer::kLaser, report);
    merge_into_global(map, fg, at, tp, MapLayer::kFused, report);
    lifelong.update(report, from_micros(t_us), 10.0, llp);
    t_us += 80'000;
    ++k;
  };
  for (int i = 0; i < kLoop; ++i) frame();
  const long long alloc0 = bench::allocations();
  for (auto _ : state) {
    frame();
    benchmark::DoNotOptimize(report.cells.data());
  }
  state.counters["allocs_per_frame"] =
      static_cast<double>(bench::allocations() - alloc0) / static_cast<double>(state.iterations());
  state.counters["merged_cells"] = static_cast<double>(report.cells.size());
  state.counters["tiles"] = static_cast<double>(map.tile_count());
}
BENCHMARK(BM_LaserBranchPerFrame)->Unit(benchmark::kMillisecond);

// The fused temporal merge of one frame by temporal.stereo_independence (arg: γ × 1000): 1000 is
// Dempster's rule (the default path), 0 the cautious rule, 300 the general case with std::pow. A
// frame of the default local grid where a fifth of the cells hold occupied evidence, half of it
// the camera's, and half the cells free evidence.
void BM_FusedMergeByStereoIndependence(benchmark::State& state) {
  const GridGeometry geo = bench_geometry();
  EvidenceGrid fg(geo);
  std::vector<float> stereo_occ(geo.cells(), 0.0F);
  for (std::size_t i = 0; i < geo.cells(); ++i) {
    const std::size_t r = (i * 2654435761U) % 10;  // fixed pseudo-random pattern
    if (r < 2) {
      fg.set(i, Bba{0.0F, 0.0F, 0.85F, 0.15F});  // laser 0.7 ⊕ camera 0.5
      stereo_occ[i] = 0.5F;
    } else if (r < 7) {
      fg.set(i, Bba{0.0F, 0.7F, 0.0F, 0.3F});
    }
  }
  GlobalMap map(GlobalMapParams{0.25, 128});
  MergeReport report;
  TemporalParams tp;
  tp.stereo_independence = static_cast<float>(state.range(0)) / 1000.0F;
  const Pose2 at{0.0, 0.0, 0.0};
  merge_into_global(map, fg, at, tp, MapLayer::kFused, report, {}, stereo_occ);  // tiles exist
  for (auto _ : state) {
    merge_into_global(map, fg, at, tp, MapLayer::kFused, report, {}, stereo_occ);
    benchmark::DoNotOptimize(report.cells.data());
  }
  state.counters["merged_cells"] = static_cast<double>(report.cells.size());
}
BENCHMARK(BM_FusedMergeByStereoIndependence)->Arg(1000)->Arg(0)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace evigrid
