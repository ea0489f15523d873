// `evigrid run` end to end against real parts on loopback, inside a private network namespace:
// the LD-MRS emulator (the binary protocol over TCP, its "room" scene: walls 25 m ahead, 10 m left,
// 8 m right, a pedestrian-sized cylinder crossing at 8 m) and two in-process Aravis fake GigE
// Vision cameras (127.0.0.1 and 127.0.0.2, a texture and the same texture shifted: a constant
// disparity). The process is stopped by SIGINT as a user would: frames in flight finish, the
// outputs are written, exit status 0. The written map must hold the scene.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/drivers/gige/gige_test_support.hpp"
#include "tests/support/files.hpp"
#include "tools/emulator/ldmrs_emulator.hpp"
#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::testing {
namespace {

namespace fs = std::filesystem;

cv::Mat shifted_left(const cv::Mat& img, int d) {
  cv::Mat out = img.clone();
  img.colRange(d, img.cols).copyTo(out.colRange(0, img.cols - d));
  return out;
}

// 512x512 Mono8 cameras (the fake's sensor), processed at full resolution.
constexpr const char* kConfig = R"(general:
  log_level: info
camera:
  layout: two_cameras
  pixel_format: Mono8
  frame_rate_hz: 10.0
  pair_tolerance_us: 20000
stereo:
  camera:
    width: 512
    height: 512
    f_px: 400.0
    cx_px: 256.0
    cy_px: 256.0
    baseline_m: 0.24
    nominal_height_m: 1.5
  image:
    bayer_pattern: mono
    rectification: none
    scale: 1.0
output:
  every_n_frames: 10
  side_by_side: true
  video: false
  metrics: true
)";

struct Csv {
  std::size_t laser = 0, stereo = 0;
};

Csv count_trajectory(const fs::path& file) {
  Csv c;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string t, stream;
    std::getline(ls, t, ',');
    std::getline(ls, stream, ',');
    c.laser += stream == "laser";
    c.stereo += stream == "stereo";
  }
  return c;
}

TEST(RunLive, EmulatorAndFakeCamerasAreMappedUntilSigint) {
  EVIGRID_RUN_IN_NETNS();
  emulator::EmulatorOptions eo;  // 12.5 Hz, room scene
  emulator::LdmrsEmulator emu(eo);
  emu.start();
  const cv::Mat left = random_texture(512, 512, 7);
  FakeCamera cam_l("127.0.0.1", "RUNL", left);
  FakeCamera cam_r("127.0.0.2", "RUNR", shifted_left(left, 12));
  ASSERT_TRUE(cam_l.running() && cam_r.running());

  const fs::path dir = fs::temp_directory_path() / ("evigrid-run-live-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path cfg = dir / "live-test.yaml";
  std::ofstream(cfg) << kConfig;
  const fs::path out_dir = dir / "out";
  const fs::path log = dir / "run.log";
  const std::vector<std::string> args{EVIGRID_CLI, "run", "--config", cfg.string(), "--ldmrs",
                                      "127.0.0.1:" + std::to_string(emu.port()), "--camera", "127.0.0.1,127.0.0.2",
                                      "--out", out_dir.string()};
  ChildProcess run(args, log.string());
  ASSERT_GT(run.pid(), 0) << "cannot start " << EVIGRID_CLI;
  // SIGINT once the sensors have delivered enough data to the running process (not after a fixed
  // time: start-up under a sanitizer takes seconds of its own), bounded by 90 s. 85 scans: the
  // room's pillar (y = 6 m - 0.1 m per scan) crosses the forward axis in scans 56-64 and is 2.1 m
  // to the right by then, so the road ahead has been seen free again.
  constexpr std::uint64_t kScans = 85;
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::steady_clock::now() - started; };
  while (elapsed() < std::chrono::seconds(90) &&
         (emu.scans_sent() < kScans || cam_l.fills().size() < 40 || cam_r.fills().size() < 40)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::uint64_t scans_at_sigint = emu.scans_sent();
  const int rc = run.interrupt_and_wait(std::chrono::seconds(60));
  const std::string out = test::file_bytes(log);
  ASSERT_GE(scans_at_sigint, kScans) << "the emulator served too few scans in 90 s\n" << out;
  ASSERT_EQ(rc, 0) << out;
  EXPECT_GE(emu.connections(), 1U);
  EXPECT_FALSE(emu.measuring()) << "the driver stops measuring on shutdown";

  // Both sensors were mapped: rows in trajectory.csv for each stream (at least 85 scans and 40
  // camera frames were delivered; a loaded machine may drop some live frames, counted, oldest
  // first, and the driver connects a moment after the emulator starts sending).
  const Csv rows = count_trajectory(out_dir / "trajectory.csv");
  EXPECT_GE(rows.laser, 10U) << out;
  EXPECT_GE(rows.stereo, 5U) << out;
  for (const char* f : {"map/fused.npy", "map/laser.npy", "map/stereo.npy", "map/lifelong.png", "map/geometry.json",
                        "map.evigmap", "metrics.csv", "map_lifelong.png", "map_fused.png"}) {
    EXPECT_TRUE(fs::exists(out_dir / f)) << f << "\n" << out;
  }
  bool frame = false;
  if (fs::exists(out_dir / "frames")) {
    for (const auto& e : fs::directory_iterator(out_dir / "frames")) frame = frame || e.path().extension() == ".png";
  }
  EXPECT_TRUE(frame) << "no frame image";

  // The scene is in the laser-only map: the vehicle stands at the origin (no odometry), so along
  // its forward axis the front wall (25 m from the scanner, which sits ~1.5 m ahead of the
  // vehicle origin in the RobotCar extrinsics) is the most occupied cell, and the road between
  // 10 m and 20 m is free.
  const output::RasterGeometry g = output::read_geometry_json(out_dir / "map" / "geometry.json");
  const double res = g.resolution_m;
  const output::NpyArray laser = output::read_npy(out_dir / "map/laser.npy");
  ASSERT_EQ(laser.shape.size(), 3U);
  ASSERT_EQ(laser.shape[1], static_cast<std::size_t>(g.width));
  // Mass k of the cell at (northing, easting) of a (H, W, 4) map array; -1 outside the map.
  auto mass = [&](const output::NpyArray& a, double northing, double easting, int k) {
    const auto c = g.cell_of(northing, easting);
    if (!c) return -1.0F;
    const auto at = static_cast<std::size_t>(c->iy) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(c->ix);
    return a.data[at * 4 + static_cast<std::size_t>(k)];
  };
  double best_x = 0.0;
  float best_o = -1.0F;
  for (double x = 1.0; x < 40.0; x += res) {
    const float o = mass(laser, x, 0.0, 2);
    if (o > best_o) {
      best_o = o;
      best_x = x;
    }
  }
  EXPECT_GT(best_o, 0.5F);
  EXPECT_NEAR(best_x, 26.5, 2.0) << "most occupied cell ahead";
  for (double x = 10.0; x < 20.0; x += 1.0) {
    EXPECT_GT(mass(laser, x, 0.0, 1), 0.5F) << "free road at " << x << " m";
  }

  // The cameras see a fronto-parallel textured plane at z = f·b/d = 400 · 0.24 / 12 = 8 m: the
  // stereo-only map holds occupied evidence there (the camera is the vehicle origin).
  const output::NpyArray stereo = output::read_npy(out_dir / "map/stereo.npy");
  ASSERT_EQ(stereo.shape, laser.shape);
  double first = -1.0, last = -1.0;
  std::string profile;
  for (double x = 1.0; x < 30.0; x += res) {
    const float o = mass(stereo, x, 0.0, 2);
    if (o < 0.0F) continue;
    profile += std::to_string(x).substr(0, 5) + ":" + std::to_string(o).substr(0, 4) + " ";
    if (o > 0.5F) {
      if (first < 0.0) first = x;
      last = x;
    }
  }
  // One occupied band (the Gaussian spread of the model, σ_z = z²σd/(f·b) ≈ 0.33 m, and the
  // 7-cell window) around 8 m, nothing nearer or farther.
  ASSERT_GT(first, 0.0) << "no stereo evidence ahead: " << profile << "\n" << out;
  EXPECT_NEAR(0.5 * (first + last), 8.0, 0.7) << profile;
  EXPECT_GT(first, 5.5) << profile;
  EXPECT_LT(last, 10.5) << profile;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evigrid::testing
