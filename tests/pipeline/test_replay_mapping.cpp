// A whole `evigrid replay` run in process over a small RobotCar-format log written with the
// record driver: the real models, the real pipeline, the outputs on disk. Determinism: the output
// bytes are identical for 1 and 2 threads.
#include "tools/run/replay_mapping.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/global_control.h>

#include "small_log.hpp"
#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"
#include "tests/support/files.hpp"

namespace evigrid::cli {
namespace {

using namespace test;
using ::evigrid::test::file_bytes;

fs::path run(const fs::path& log, const fs::path& out, int threads) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  fs::remove_all(out);
  ReplayMapOptions o;
  o.log_dir = log;
  o.out_dir = out;
  EXPECT_EQ(map_replay(small_config(), o), 0);
  return out;
}

class ReplayMapping : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { log_ = write_log((fs::temp_directory_path() / ("evigrid_test_replay_mapping_log_" + std::to_string(::getpid())))); }
  static fs::path log_;
};
fs::path ReplayMapping::log_;

TEST_F(ReplayMapping, WritesTheMapGeometryAndTrajectory) {
  const fs::path out = run(log_, (fs::temp_directory_path() / ("evigrid_test_replay_mapping_a_" + std::to_string(::getpid()))), 2);
  const output::RasterGeometry g = output::read_geometry_json(out / "map" / "geometry.json");
  ASSERT_GT(g.width, 0);
  ASSERT_GT(g.height, 0);
  // The origin rule: floor to 1000 m of the first fix; rasters start on a tile corner around it.
  EXPECT_LE(g.origin_northing_m, kN0);
  EXPECT_LE(g.origin_easting_m, kE0);
  const output::NpyArray fused = output::read_npy(out / "map" / "fused.npy");
  ASSERT_EQ(fused.shape, (std::vector<std::size_t>{static_cast<std::size_t>(g.height), static_cast<std::size_t>(g.width), 4}));
  // The wall ~31.8 m north of the start (28.5 m ahead of the scanner, which sits 1.5 m ahead of
  // the vehicle origin, 1.8 m ahead of the INS) is occupied in the fused and laser layers.
  const auto cell = g.cell_of(kN0 + 28.0, kE0);
  ASSERT_TRUE(cell);
  const output::NpyArray laser = output::read_npy(out / "map" / "laser.npy");
  auto occ = [&](const output::NpyArray& a, int ix, int iy) {
    return a.data[(static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(ix)) * 4 + 2];
  };
  float best_fused = 0.0F, best_laser = 0.0F;
  for (int dx = 0; dx <= 20; ++dx) {
    best_fused = std::max(best_fused, occ(fused, cell->ix + dx, cell->iy));
    best_laser = std::max(best_laser, occ(laser, cell->ix + dx, cell->iy));
  }
  EXPECT_GT(best_fused, 0.5F);
  EXPECT_GT(best_laser, 0.5F);
  // Free space between the start and the wall.
  const auto mid = g.cell_of(kN0 + 15.0, kE0);
  ASSERT_TRUE(mid);
  EXPECT_GT(fused.data[(static_cast<std::size_t>(mid->iy) * static_cast<std::size_t>(g.width) + static_cast<std::size_t>(mid->ix)) * 4 + 1], 0.5F);
  const cv::Mat states = cv::imread((out / "map" / "lifelong.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(states.type(), CV_8UC1);
  EXPECT_EQ(states.cols, g.width);
  EXPECT_EQ(states.rows, g.height);
  EXPECT_GT(cv::countNonZero(states), 0);

  std::ifstream traj(out / "trajectory.csv");
  std::string header, row;
  std::getline(traj, header);
  EXPECT_EQ(header, "t_us,stream,northing,easting,down,roll,pitch,yaw");
  std::size_t rows = 0, lasers = 0;
  std::int64_t prev_t = 0;
  while (std::getline(traj, row)) {
    ++rows;
    const std::int64_t t = std::stoll(row.substr(0, row.find(',')));
    if (row.find(",laser,") != std::string::npos) ++lasers;
    if (rows > 1) {
      EXPECT_GE(t, prev_t - 40'000) << "rows follow the map's time order (pairs within the tolerance)";
    }
    prev_t = t;
    // The pose is the INS position at the frame's own time.
    const double north = std::stod(row.substr(row.find(',', row.find(',') + 1) + 1));
    EXPECT_NEAR(north, kN0 + kSpeed * static_cast<double>(t - kT0) * 1e-6 + 1.7132, 0.1) << row;
  }
  EXPECT_EQ(lasers, 25U);   // 12.5 Hz over 2 s, the first at 5 ms
  EXPECT_EQ(rows, 25U + 32U);  // + 16 Hz stereo
}

TEST_F(ReplayMapping, OutputIsBitIdenticalForOneAndTwoThreads) {
  const fs::path a = run(log_, (fs::temp_directory_path() / ("evigrid_test_replay_mapping_t1_" + std::to_string(::getpid()))), 1);
  const fs::path b = run(log_, (fs::temp_directory_path() / ("evigrid_test_replay_mapping_t2_" + std::to_string(::getpid()))), 2);
  for (const char* f : {"map/geometry.json", "map/fused.npy", "map/laser.npy", "map/stereo.npy", "map/lifelong.png",
                        "trajectory.csv"}) {
    const std::string x = file_bytes(a / f), y = file_bytes(b / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs between --threads 1 and 2";
  }
}

/// A sink that fails at the end, as drawing a whole-map image that cannot be allocated did.
struct ThrowingSink final : pipeline::FrameSink {
  void on_frame(const pipeline::FrameUnit&) override {}
  void on_finish() override { throw std::runtime_error("sink failed at the end"); }
};

/// A sink that records that its end ran.
struct FinishFlagSink final : pipeline::FrameSink {
  void on_frame(const pipeline::FrameUnit&) override {}
  void on_finish() override { finished = true; }
  bool finished = false;
};

TEST_F(ReplayMapping, AnExceptionAtTheEndIsAnErrorNotATerminate) {
  // wait() throwing used to leave the feeder thread unjoined: std::terminate, exit 134.
  const fs::path out = fs::temp_directory_path() / ("evigrid_test_replay_mapping_throw_" + std::to_string(::getpid()));
  fs::remove_all(out);
  ThrowingSink sink;
  FinishFlagSink after;
  ReplayMapOptions o;
  o.log_dir = log_;
  o.out_dir = out;
  o.extra_sinks = {&sink, &after};
  EXPECT_THROW(
      {
        try {
          (void)map_replay(small_config(), o);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "sink failed at the end");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_TRUE(fs::exists(out / "map.evigmap")) << "the other sinks finished: the map was saved";
  EXPECT_TRUE(after.finished) << "a sink after the throwing one still finishes";
  fs::remove_all(out);
}

}  // namespace
}  // namespace evigrid::cli
