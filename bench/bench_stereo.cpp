// Stereo chain stage by stage at two processing resolutions, 640×480 (the default: the seed's half
// resolution, 32 disparities) and 1280×960 (full, 64 disparities), on ONE core (OpenCV's own
// thread pool is set to one thread, evigrid's block matcher runs in a one-thread TBB arena), so
// the latency budget of issue 8 reads stage by stage. BM_BlockMatchers puts evigrid's matcher
// next to cv::StereoBM at 640×480 (32 disparities, block 15) on 1 and 2 threads.
// Input: a rendered 1280×960 Bayer GBRG pair (textured road, a box, a gate arm) with known
// geometry. Counters: heap allocations per iteration (a counting operator new), which must be 0
// for process() after warm-up.
#include <atomic>
#include <cstdlib>
#include <new>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <opencv2/calib3d.hpp>
#include <tbb/task_arena.h>

#include "bench/alloc_counter.hpp"
#include "evigrid/stereo_block_matcher.hpp"
#include "evigrid/stereo_processor.hpp"
#include "tests/stereo/stereo_test_scene.hpp"

namespace evigrid {
namespace {

const int kOneThread = [] {
  cv::setNumThreads(1);
  return 1;
}();

StereoPair render_input(int width) {
  test::TestScene sc;
  sc.camera = test::test_camera(width, 1.8, 0.0);
  sc.boxes.push_back(test::TestBox{12.0, 13.5, -1.0, 1.0, 0.0, 1.5});
  sc.boxes.push_back(test::TestBox{8.0, 8.3, -3.0, 3.0, 2.0, 2.3});
  sc.boxes.push_back(test::TestBox{18.0, 19.0, 3.0, 5.0, 0.0, 2.0});
  return test::render_test_pair(sc, true);
}

/// The 1280×960 XB3 input (or a 640×480 camera's, for the preparation stages).
const StereoPair& input_pair(int width = 1280) {
  static const StereoPair full = render_input(1280);
  static const StereoPair half = render_input(640);
  return width == 640 ? half : full;
}

/// Preparation stages: range(0) is the INPUT width, processed at that size.
StereoParams input_params(const benchmark::State& state) {
  StereoParams p;
  p.camera = test::test_camera(static_cast<int>(state.range(0)), 1.8, 0.0);
  p.image.scale = 1.0;
  return p;
}

/// One-thread TBB arena for the stages (the block matcher runs its stripes with tbb::parallel_for).
tbb::task_arena& one_thread() {
  static tbb::task_arena a(1);
  return a;
}

/// range(0): processing width (640 or 1280); range(1): 0 BM (evigrid's), 1 SGBM, 2 cv::StereoBM.
StereoParams params_for(const benchmark::State& state) {
  StereoParams p;
  p.camera = test::test_camera(1280, 1.8, 0.0);
  const bool full = state.range(0) == 1280;
  p.image.scale = full ? 1.0 : 0.5;
  if (full) {  // pixel parameters scale with the resolution (stereo_params.hpp)
    p.disparity.num_disparities = 64;
    p.disparity.block_size = 21;
    p.disparity.sgbm_block_size = 7;
    p.model.udisp_min_disparity = 10;
    p.model.udisp_max_disparity = 50;
    p.model.udisp_min_count = 22;
    p.model.sigma_u_px = 40.0;
    p.model.sigma_d_px = 1.0;
    p.model.vdisp_min_count = 16;
    p.model.ransac_tolerance_px = 2.0;
  }
  p.disparity.matcher = state.range(1) == 1   ? MatcherKind::kSemiGlobal
                        : state.range(1) == 2 ? MatcherKind::kOpenCvBlockMatching
                                              : MatcherKind::kBlockMatching;
  return p;
}

void report_allocs(benchmark::State& state, long long before) {
  state.counters["allocs_per_iter"] = benchmark::Counter(
      static_cast<double>(evigrid::bench::allocations() - before) / static_cast<double>(state.iterations()));
}

void BM_Demosaic(benchmark::State& state) {
  StereoParams p = input_params(state);
  ImagePreparer prep(p.camera, p.image);
  const StereoPair& in = input_pair(static_cast<int>(state.range(0)));
  prep.demosaic(in.left, in.right, in.format);
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(prep.demosaic(in.left, in.right, in.format));
  report_allocs(state, a0);
}

void BM_Rectify(benchmark::State& state) {
  // A LUT-like map (identity plus a small radial term) at the input resolution, as RobotCar's.
  StereoParams p = input_params(state);
  p.image.rectification = Rectification::kMaps;
  RemapTables maps;
  maps.left_x.create(p.camera.height, p.camera.width, CV_32FC1);
  maps.left_y.create(p.camera.height, p.camera.width, CV_32FC1);
  for (int r = 0; r < p.camera.height; ++r) {
    for (int c = 0; c < p.camera.width; ++c) {
      const double x = (c - p.camera.cx_px) / p.camera.f_px, y = (r - p.camera.cy_px) / p.camera.f_px;
      const double k = 1.0 + 0.05 * (x * x + y * y);
      maps.left_x.at<float>(r, c) = static_cast<float>(p.camera.cx_px + k * x * p.camera.f_px);
      maps.left_y.at<float>(r, c) = static_cast<float>(p.camera.cy_px + k * y * p.camera.f_px);
    }
  }
  maps.right_x = maps.left_x;
  maps.right_y = maps.left_y;
  ImagePreparer prep(p.camera, p.image, maps);
  const StereoPair& in = input_pair(static_cast<int>(state.range(0)));
  prep.demosaic(in.left, in.right, in.format);
  prep.rectify();
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) {
    prep.demosaic(in.left, in.right, in.format);  // resets the stage pointers; timed apart above
    prep.rectify();
  }
  report_allocs(state, a0);
  state.SetLabel("demosaic+remap");
}

void BM_Downscale(benchmark::State& state) {
  StereoParams p = params_for(state);
  ImagePreparer prep(p.camera, p.image);
  const StereoPair& in = input_pair();
  prep.demosaic(in.left, in.right, in.format);
  prep.downscale();
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) prep.downscale();
  report_allocs(state, a0);
}

void BM_Disparity(benchmark::State& state) {
  StereoProcessor proc(params_for(state));
  const StereoPair& in = input_pair();
  proc.prepare(in.left, in.right, in.format);
  one_thread().execute([&] {
    proc.compute_disparity();
    const long long a0 = evigrid::bench::allocations();
    for (auto _ : state) benchmark::DoNotOptimize(proc.compute_disparity());
    report_allocs(state, a0);
  });
  state.SetLabel(state.range(1) == 1   ? "SGBM 3-way (+V-disparity)"
                 : state.range(1) == 2 ? "cv::StereoBM (+V-disparity)"
                                       : "evigrid BM (+V-disparity)");
}

/// The two block matchers alone at 640×480 (32 disparities, block 15, the shipped knobs) on the
/// prepared test pair. range(0): threads (OpenCV's pool / the TBB arena); range(1): 0 evigrid's
/// BlockMatcher, 1 cv::StereoBM.
void BM_BlockMatchers(benchmark::State& state) {
  StereoParams p = params_for(state);  // range(0) is not 1280: the 640×480 settings
  p.disparity.matcher = MatcherKind::kBlockMatching;
  ImagePreparer prep(p.camera, p.image);
  const StereoPair& in = input_pair();
  prep.prepare(in.left, in.right, in.format);
  const cv::Mat left = prep.left().clone(), right = prep.right().clone();
  const int threads = static_cast<int>(state.range(0));
  cv::Mat disp(left.size(), CV_16SC1);
  if (state.range(1) == 1) {
    const DisparityParams& d = p.disparity;
    auto bm = cv::StereoBM::create(d.num_disparities, d.block_size);
    bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
    bm->setPreFilterCap(d.prefilter_cap);
    bm->setTextureThreshold(d.texture_threshold);
    bm->setUniquenessRatio(d.uniqueness_ratio);
    bm->setSpeckleWindowSize(d.speckle_window);
    bm->setSpeckleRange(d.speckle_range);
    bm->setDisp12MaxDiff(-1);
    cv::setNumThreads(threads);
    bm->compute(left, right, disp);
    const long long a0 = evigrid::bench::allocations();
    for (auto _ : state) bm->compute(left, right, disp);
    report_allocs(state, a0);
    cv::setNumThreads(1);
    state.SetLabel("cv::StereoBM");
  } else {
    BlockMatcher bm(p.disparity);
    tbb::task_arena arena(threads);
    arena.execute([&] {
      bm.compute(left, right, disp);
      const long long a0 = evigrid::bench::allocations();
      for (auto _ : state) bm.compute(left, right, disp);
      report_allocs(state, a0);
    });
    state.SetLabel("evigrid BlockMatcher");
  }
  benchmark::DoNotOptimize(disp.data);
}

void BM_VDisparity(benchmark::State& state) {
  StereoParams p = params_for(state);
  StereoProcessor proc(p);
  const StereoPair& in = input_pair();
  proc.prepare(in.left, in.right, in.format);
  proc.compute_disparity();
  cv::Mat vdisp;
  compute_v_disparity(proc.disparity16(), p.disparity.num_disparities, vdisp);
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(compute_v_disparity(proc.disparity16(), p.disparity.num_disparities, vdisp));
  report_allocs(state, a0);
}

void BM_GroundFit(benchmark::State& state) {
  StereoProcessor proc(params_for(state));
  const StereoPair& in = input_pair();
  proc.prepare(in.left, in.right, in.format);
  proc.compute_disparity();
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(proc.estimate_ground().slope);
  report_allocs(state, a0);
}

void BM_ObstaclesUDisparity(benchmark::State& state) {
  StereoProcessor proc(params_for(state));
  const StereoPair& in = input_pair();
  proc.prepare(in.left, in.right, in.format);
  proc.compute_disparity();
  proc.estimate_ground();
  proc.detect_obstacles();
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(proc.detect_obstacles());
  report_allocs(state, a0);
}

void BM_Projection(benchmark::State& state) {
  StereoParams p = params_for(state);
  p.model.free_space = state.range(2) == 1;  // with the camera's free space (stereo_free_space())
  if (state.range(2) == 2) {                 // see-through in 7 height slices and the peak spread
    p.model.see_through_slices = 7;
    p.model.peak_spread = true;
  }
  if (state.range(2) == 3) p.model.udisp_merge_px = 0.5;  // adjacent bins of one surface merged
  StereoProcessor proc(p);
  EvidenceGrid sg(test::test_local_geometry());
  const StereoPair& in = input_pair();
  proc.prepare(in.left, in.right, in.format);
  proc.compute_disparity();
  proc.estimate_ground();
  proc.detect_obstacles();
  int cells = proc.project(sg);
  const long long a0 = evigrid::bench::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(cells = proc.project(sg));
  report_allocs(state, a0);
  state.counters["udisp_cells"] = cells;
  state.SetLabel(p.model.free_space                ? "with free space"
                 : p.model.see_through_slices > 0     ? "see-through (7 slices), peak spread"
                 : p.model.udisp_merge_px > 0.0       ? "merged bins (udisp_merge_px 0.5)"
                                                      : "seed's model");
}

void BM_WholeChain(benchmark::State& state) {
  StereoProcessor proc(params_for(state));
  EvidenceGrid sg(test::test_local_geometry());
  const StereoPair& in = input_pair();
  one_thread().execute([&] {
    proc.process(in, sg);  // warm-up
    const long long a0 = evigrid::bench::allocations();
    for (auto _ : state) benchmark::DoNotOptimize(proc.process(in, sg).status);
    report_allocs(state, a0);
  });
  state.SetLabel(state.range(1) == 1 ? "SGBM" : state.range(1) == 2 ? "cv::StereoBM" : "evigrid BM");
}

void sizes(benchmark::internal::Benchmark* b) { b->Args({640, 0})->Args({1280, 0})->Unit(benchmark::kMillisecond); }
void sizes_and_matchers(benchmark::internal::Benchmark* b) {
  b->Args({640, 0})->Args({640, 2})->Args({640, 1})->Args({1280, 0})->Args({1280, 2})->Args({1280, 1});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_Demosaic)->Apply(sizes);  // both images, Bayer GBRG → grey, at the input size
BENCHMARK(BM_Rectify)->Apply(sizes);   // both images, bilinear remap at the input size
BENCHMARK(BM_Downscale)->Args({640, 0})->Unit(benchmark::kMillisecond);  // 1280×960 → 640×480
BENCHMARK(BM_Disparity)->Apply(sizes_and_matchers);
BENCHMARK(BM_BlockMatchers)->Args({1, 0})->Args({1, 1})->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VDisparity)->Apply(sizes);
BENCHMARK(BM_GroundFit)->Apply(sizes);
BENCHMARK(BM_ObstaclesUDisparity)->Apply(sizes);
// U-disparity → SG: the seed's model, with the camera's free space (stereo.model.free_space),
// with see-through and peak spread (stereo.model.see_through_slices 7, peak_spread),
// with merged U-disparity bins (stereo.model.udisp_merge_px 0.5).
// Arguments: input width, matcher (0: evigrid BM), 0 / 1 free space / 2 see-through / 3 merged.
BENCHMARK(BM_Projection)
    ->Args({640, 0, 0})
    ->Args({640, 0, 1})
    ->Args({640, 0, 2})
    ->Args({640, 0, 3})
    ->Args({1280, 0, 0})
    ->Args({1280, 0, 1})
    ->Args({1280, 0, 2})
    ->Args({1280, 0, 3})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WholeChain)->Apply(sizes_and_matchers);

}  // namespace
}  // namespace evigrid
