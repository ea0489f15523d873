// The run's output sinks on a literal drive: a vehicle going north at 5 m/s past a static wall,
// merged by the real map stage. The written images are decoded and looked at (sizes, colours where
// the wall and the trajectory are), metrics.csv is parsed and checked against a direct computation,
// and the periodic map save is loaded back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "evigrid/local_grid.hpp"
#include "evigrid/map_store.hpp"
#include "evigrid/quality.hpp"
#include "pipeline/core_stages.hpp"
#include "tools/output/map_writer.hpp"
#include "tools/output/plot.hpp"
#include "tools/output/render.hpp"
#include "tools/output/run_outputs.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/files.hpp"

namespace evigrid::output {
namespace {

namespace fs = std::filesystem;
using test::read_csv;

constexpr int kFrames = 40;
constexpr double kSpeedMps = 5.0;
constexpr double kWallXm = 38.0;  // world x (north) of the wall's near face [m]
constexpr double kWallHalfWidthM = 5.0;

// The vehicle drives north at 5 m/s, stands still over units 18–22 (around the cut of the
// save/load test, see there), then drives on.
double vehicle_x_m(int k) {
  const double dt_s = 0.1;
  return kSpeedMps * dt_s * (std::min(k, 18) + std::max(0, k - 22));
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evigrid_test_frame_outputs_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// LG of the vehicle at world x = vx (heading north, y = 0): the wall occupied, the corridor up to
// it free, the rest unknown.
void fill_laser_grid(EvidenceGrid& lg, double vx) {
  const GridGeometry& g = lg.geometry();
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const double wx = vx + g.centre_x(ix), wy = g.centre_y(iy);
      const std::size_t i = g.index({ix, iy});
      Bba m = kVacuous;
      if (std::abs(wy) < kWallHalfWidthM && wx >= kWallXm && wx < kWallXm + 1.0) m = Bba{0.0F, 0.0F, 0.8F, 0.2F};
      else if (std::abs(wy) < kWallHalfWidthM && wx > vx && wx < kWallXm) m = Bba{0.0F, 0.7F, 0.0F, 0.3F};
      lg.empty()[i] = m.empty, lg.free()[i] = m.free, lg.occ()[i] = m.occ, lg.omega()[i] = m.omega;
    }
  }
}

struct Drive {
  fs::path out;
  OutputConfig config;
  pipeline::CoreMapStage map{pipeline::MapStageParams{}};
  std::unique_ptr<RunOutputs> outputs;

  /// Frames [first, last) of the drive; with `continue_from`, on top of that saved map (as
  /// MappingSession::continue_from() does it).
  Drive(const std::string& name, OutputConfig c, int first = 0, int last = kFrames,
        const fs::path* continue_from = nullptr)
      : out(fresh_dir(name)), config(c) {
    if (continue_from != nullptr) {
      StoredMap stored = load_map(*continue_from, map.params().global);
      map.map() = std::move(stored.map);
      map.lifelong_layer() = std::move(stored.lifelong);
    }
    outputs = std::make_unique<RunOutputs>(map, config, out);
    pipeline::FrameUnit unit(local_grid_geometry(LocalGridParams{}));
    std::fill_n(unit.conflict.get(), unit.fused_grid.cells(), 0.0F);
    unit.origin = LocalOrigin{5'735'000.0, 620'000.0};
    unit.has_laser = true;
    for (int k = first; k < last; ++k) {
      const double vx = vehicle_x_m(k);
      unit.seq = static_cast<std::uint64_t>(k);
      unit.reference_stamp = Timestamp{Micros{1'600'000'000'000'000LL + 100'000LL * k}};
      unit.reference_pose = Pose3::Identity();
      unit.reference_pose.translation() = Eigen::Vector3d(vx, 0.0, 0.0);
      fill_laser_grid(unit.laser_grid, vx);
      unit.fused_grid = unit.laser_grid;
      map.merge(unit);
      map.lifelong(unit);
      for (pipeline::FrameSink* s : outputs->sinks()) s->on_frame(unit);
    }
    for (pipeline::FrameSink* s : outputs->sinks()) s->on_finish();
  }
  [[nodiscard]] bool saver_failed() const { return outputs->saver().final_state_unsaved(); }
};

OutputConfig test_config() {
  OutputConfig c;
  c.every_n_frames = 10;
  c.side_by_side = true;
  c.video = true;
  c.panel_px = 240;
  c.map_save_interval_s = 1.0;
  return c;
}

// Pixel of world cell (gx, gy) in a north-up image of window w (render.hpp).
cv::Point pixel_of(const WorldWindow& w, std::int64_t gx, std::int64_t gy) {
  return cv::Point(static_cast<int>(gy - w.min_cell.gy), static_cast<int>(w.cells_x - 1 - (gx - w.min_cell.gx)));
}

std::size_t count_colour(const cv::Mat& image, const cv::Vec3b& colour) {
  std::size_t n = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) n += image.at<cv::Vec3b>(r, c) == colour ? 1U : 0U;
  }
  return n;
}

TEST(FrameImages, FrameImagesHavePanelsOfTheRightSizeAndTheWallInTheLifelongPanel) {
  Drive d("frames", test_config());
  // Local grid 150 x 125 cells drawn 240 px high: 200 px wide; camera 320 px; life-long 240 px.
  const int grid_w = 200;
  for (const int seq : {0, 10, 20, 30}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", seq);
    const cv::Mat img = cv::imread((d.out / "frames" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.rows, 240 + 18);
    EXPECT_EQ(img.cols, 320 + 3 * grid_w + 240);
  }
  EXPECT_FALSE(fs::exists(d.out / "frames" / "frame_000005.png"));
  const cv::Mat last = cv::imread((d.out / "frames" / "frame_000030.png").string(), cv::IMREAD_COLOR);
  const cv::Mat lifelong = last(cv::Rect(320 + 3 * grid_w, 18, 240, 240));
  const cv::Mat fused = last(cv::Rect(320 + 2 * grid_w, 18, grid_w, 240));
  const cv::Mat camera = last(cv::Rect(0, 18, 320, 240));
  // After 3 s of seeing it at full speed factor the wall is FO: blue in the life-long window.
  EXPECT_GT(count_colour(lifelong, kStateColours[4]), 100U);
  EXPECT_GT(count_colour(lifelong, kTrajectoryColour), 20U);
  // The fused panel shows the wall as red-dominant mass colour, ahead (upper half): forward up.
  int red_upper = 0, red_lower = 0;
  for (int r = 0; r < fused.rows; ++r) {
    for (int c = 0; c < fused.cols; ++c) {
      const cv::Vec3b p = fused.at<cv::Vec3b>(r, c);
      if (p[2] > 200 && p[1] < 100) (r < fused.rows / 2 ? red_upper : red_lower)++;
    }
  }
  EXPECT_GT(red_upper, 50);
  EXPECT_EQ(red_lower, 0);
  // No stereo in this drive: the camera panel is black.
  EXPECT_EQ(count_colour(camera, cv::Vec3b(0, 0, 0)), static_cast<std::size_t>(camera.total()));

  cv::VideoCapture video((d.out / "drive.avi").string());
  ASSERT_TRUE(video.isOpened());
  cv::Mat vf;
  int frames = 0;
  while (video.read(vf) && frames < 100) {
    EXPECT_EQ(vf.size(), last.size());
    ++frames;
  }
  EXPECT_EQ(frames, 4);
}

// A raw GBRG image (rows G B / R G) whose top half is one colour and bottom half another.
cv::Mat two_colour_bayer(int width, int height, cv::Vec3b top_bgr, cv::Vec3b bottom_bgr) {
  cv::Mat raw(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r) {
    const cv::Vec3b c = r < height / 2 ? top_bgr : bottom_bgr;
    for (int col = 0; col < width; ++col) {
      const bool even_row = r % 2 == 0, even_col = col % 2 == 0;
      raw.at<std::uint8_t>(r, col) = even_row == even_col ? c[1] : (even_row ? c[0] : c[2]);
    }
  }
  return raw;
}

cv::Mat camera_panel_of(const std::string& name, const cv::Mat& raw) {
  OutputConfig c = test_config();
  c.every_n_frames = 1;
  c.video = false;
  c.metrics = false;
  const fs::path out = fresh_dir(name);
  pipeline::CoreMapStage map{pipeline::MapStageParams{}};
  RunOutputs outputs(map, c, out);
  StereoPair pair;
  pair.format = PixelFormat::kBayerGB8;
  pair.left = raw;
  pair.right = raw;
  pipeline::FrameUnit unit(local_grid_geometry(LocalGridParams{}));
  std::fill_n(unit.conflict.get(), unit.fused_grid.cells(), 0.0F);
  unit.origin = LocalOrigin{5'735'000.0, 620'000.0};
  unit.has_stereo = true;
  unit.stereo = &pair;
  unit.reference_stamp = Timestamp{Micros{1'600'000'000'000'000LL}};
  map.merge(unit);
  map.lifelong(unit);
  for (pipeline::FrameSink* s : outputs.sinks()) s->on_frame(unit);
  for (pipeline::FrameSink* s : outputs.sinks()) s->on_finish();
  const cv::Mat image = cv::imread((out / "frames" / "frame_000000.png").string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty());
  return image.empty() ? cv::Mat() : image(cv::Rect(0, 18, 320, 240)).clone();
}

TEST(FrameImages, CameraPanelShowsTheRawBayerImageInItsColours) {
  const cv::Vec3b orange(50, 100, 200), teal(180, 140, 20);  // BGR
  // 1280 × 960 (RobotCar): 4 × 4 Bayer cells per panel pixel, averaged per colour.
  const cv::Mat fast = camera_panel_of("camera_fast", two_colour_bayer(1280, 960, orange, teal));
  ASSERT_FALSE(fast.empty());
  EXPECT_EQ(count_colour(fast(cv::Rect(0, 0, 320, 120)), orange), 320U * 120U);
  EXPECT_EQ(count_colour(fast(cv::Rect(0, 120, 320, 120)), teal), 320U * 120U);
  // 1000 × 750 and 1920 × 1200: no integer factor, blocks of 3-4 (6 × 5) samples, still exact
  // colours away from the border between the halves (a block straddling it mixes them).
  for (const auto& [w, hgt] : {std::pair{1000, 750}, std::pair{1920, 1200}}) {
    const cv::Mat odd = camera_panel_of("camera_" + std::to_string(w), two_colour_bayer(w, hgt, orange, teal));
    ASSERT_FALSE(odd.empty());
    EXPECT_EQ(count_colour(odd(cv::Rect(0, 0, 320, 119)), orange), 320U * 119U) << w;
    EXPECT_EQ(count_colour(odd(cv::Rect(0, 121, 320, 119)), teal), 320U * 119U) << w;
  }
  // 400 × 300: smaller than twice the panel, so OpenCV's demosaic and an enlarging resize; colours
  // near the truth away from the border between the halves and the image edges.
  const cv::Mat slow = camera_panel_of("camera_fallback", two_colour_bayer(400, 300, orange, teal));
  ASSERT_FALSE(slow.empty());
  for (const auto& [row, colour] : {std::pair{40, orange}, std::pair{200, teal}}) {
    const cv::Vec3b p = slow.at<cv::Vec3b>(row, 160);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(p[ch], colour[ch], 3) << "row " << row << " channel " << ch;
  }
}

TEST(FrameImages, CameraPanelFromRawTakesAnyImageAtLeastThePanelsSize) {
  const cv::Vec3b orange(50, 100, 200), teal(180, 140, 20);  // BGR
  cv::Mat panel(240, 320, CV_8UC3);
  // Bayer at 1920 × 1200 (blocks of 6 × 5 samples): exact colours in each half.
  ASSERT_TRUE(camera_panel_from_raw(two_colour_bayer(1920, 1200, orange, teal), PixelFormat::kBayerGB8, panel));
  EXPECT_EQ(count_colour(panel(cv::Rect(0, 0, 320, 120)), orange), 320U * 120U);
  EXPECT_EQ(count_colour(panel(cv::Rect(0, 120, 320, 120)), teal), 320U * 120U);
  // The same GBRG samples read as GRBG (red and blue sites exchanged) swap red and blue.
  ASSERT_TRUE(camera_panel_from_raw(two_colour_bayer(1920, 1200, orange, teal), PixelFormat::kBayerGR8, panel));
  EXPECT_EQ(panel.at<cv::Vec3b>(10, 10), cv::Vec3b(orange[2], orange[1], orange[0]));
  // Mono 512 × 512 (the fake camera): grey means, from the panel's size up.
  cv::Mat mono(512, 512, CV_8UC1, cv::Scalar(77));
  ASSERT_TRUE(camera_panel_from_raw(mono, PixelFormat::kMono8, panel));
  EXPECT_EQ(count_colour(panel, cv::Vec3b(77, 77, 77)), 320U * 240U);
  // Smaller than twice the panel for Bayer, smaller than it for mono: not this path.
  EXPECT_FALSE(camera_panel_from_raw(two_colour_bayer(400, 300, orange, teal), PixelFormat::kBayerGB8, panel));
  EXPECT_FALSE(camera_panel_from_raw(cv::Mat(200, 300, CV_8UC1, cv::Scalar(0)), PixelFormat::kMono8, panel));
}

TEST(FrameImages, FinalLifelongMapShowsTheWallBlueWhereItIsAndTheTrajectoryYellow) {
  Drive d("final", test_config());
  const WorldWindow w = window_of_map(d.map.map());
  const cv::Mat img = cv::imread((d.out / "map_lifelong.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(img.rows, w.cells_x);
  ASSERT_EQ(img.cols, w.cells_y);
  const GlobalMapParams& t = d.map.map().params();
  // A cell in the middle of the wall, one in the free corridor, one on the trajectory.
  const WorldCell wall = world_cell_of(kWallXm + 0.5, 1.0, t);
  const WorldCell corridor = world_cell_of(30.0, 3.0, t);
  const WorldCell track = world_cell_of(10.0, 0.1, t);
  EXPECT_EQ(img.at<cv::Vec3b>(pixel_of(w, wall.gx, wall.gy)), kStateColours[4]);
  EXPECT_EQ(img.at<cv::Vec3b>(pixel_of(w, corridor.gx, corridor.gy)), kStateColours[1]);
  EXPECT_EQ(img.at<cv::Vec3b>(pixel_of(w, track.gx, track.gy)), kTrajectoryColour);
  // Nothing but the wall is FO: the blue pixels are the FO cells of the layer.
  std::size_t fo = 0;
  d.map.lifelong_layer().for_each_tile([&](const LifelongTile& tile) {
    for (std::size_t i = 0; i < tile.state.size(); ++i) {
      fo += d.map.lifelong_layer().effective_state(tile, i, d.map.params().lifelong) == LifelongState::kFO ? 1U : 0U;
    }
  });
  EXPECT_GT(fo, 0U);
  EXPECT_EQ(count_colour(img, kStateColours[4]), fo);

  const cv::Mat fused = cv::imread((d.out / "map_fused.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(fused.size(), img.size());
  const cv::Vec3b wall_px = fused.at<cv::Vec3b>(pixel_of(w, wall.gx, wall.gy));
  EXPECT_GT(wall_px[2], 200);
  EXPECT_LT(wall_px[1], 100);
  const cv::Vec3b free_px = fused.at<cv::Vec3b>(pixel_of(w, corridor.gx, corridor.gy));
  EXPECT_GT(free_px[1], 200);
  EXPECT_LT(free_px[2], 100);
}

TEST(FrameImages, EveryNFramesZeroAndNoVideoWriteNoFrames) {
  OutputConfig c = test_config();
  c.every_n_frames = 0;
  c.video = false;
  Drive d("none", c);
  EXPECT_FALSE(fs::exists(d.out / "frames"));
  EXPECT_FALSE(fs::exists(d.out / "drive.avi"));
  EXPECT_FALSE(fs::exists(d.out / "map_lifelong.png"));
}

TEST(FrameImages, SideBySideOffDropsTheCameraPanel) {
  OutputConfig c = test_config();
  c.side_by_side = false;
  c.video = false;
  Drive d("nocamera", c);
  const cv::Mat img = cv::imread((d.out / "frames" / "frame_000000.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 3 * 200 + 240);
  EXPECT_FALSE(fs::exists(d.out / "drive.avi"));
}

TEST(OutputFailures, ADiskThatFillsUpIsCountedAndSaidNamingTheFilesAndLeavesNoBrokenImage) {
  const OutputConfig c = test_config();
  {
    Drive whole("whole", c);
    EXPECT_TRUE(whole.outputs->write_failures().empty());
  }
  // Room for some files, not all: metrics.csv (8 KB here), the frame images (11 KB), the plots
  // and the map file outgrow it; the final map images (1 KB) fit.
  std::unique_ptr<Drive> d;
  {
    const test::FileSizeLimit limit(6000);
    ASSERT_TRUE(limit.ok());
    d = std::make_unique<Drive>("full_disk", c);
  }
  const std::vector<std::string> failed = d->outputs->write_failures();
  ASSERT_FALSE(failed.empty());
  std::string all;
  for (const std::string& f : failed) all += f + "\n";
  EXPECT_NE(all.find("metrics.csv: write failed: File too large"), std::string::npos) << all;
  EXPECT_NE(all.find("metrics and plots:"), std::string::npos) << all;
  EXPECT_TRUE(d->saver_failed()) << all;
  // Every image left in frames/ is whole (a failed one is removed, not left truncated), and the
  // count of written images is what is there.
  std::size_t frames = 0;
  if (fs::exists(d->out / "frames")) {
    for (const auto& e : fs::directory_iterator(d->out / "frames")) {
      EXPECT_FALSE(cv::imread(e.path().string(), cv::IMREAD_COLOR).empty()) << e.path();
      ++frames;
    }
  }
  EXPECT_LT(frames, static_cast<std::size_t>(kFrames / c.every_n_frames));
  // The 4 frame images and the video, whose frames cannot all be read back (the whole drive above
  // had no failure: a complete video passes the read-back).
  EXPECT_NE(all.find("frame and map images: 5 not written"), std::string::npos) << all;
  EXPECT_FALSE(cv::imread((d->out / "map_lifelong.png").string(), cv::IMREAD_COLOR).empty());
}

TEST(OutputFailures, ATrajectoryTheDiskCannotHoldIsCountedNotThrownAndStopsWhereItFailed) {
  // The trajectory writer is the first sink: a throw from it kept the later ones (the map save)
  // from finishing cleanly. Now a failed row is counted, named with its line, and said at the run's
  // end; and nothing is written after it, even when there is room again (a file with rows missing
  // in its middle would pass for whole).
  const fs::path dir = fresh_dir("trajectory_full");
  pipeline::FrameUnit unit(local_grid_geometry(LocalGridParams{}));
  unit.origin = LocalOrigin{5'735'000.0, 620'000.0};
  unit.has_laser = true;
  auto stamp = [&](int k) { unit.laser_stamp = Timestamp{Micros{1'600'000'000'000'000LL + 80'000LL * k}}; };
  std::unique_ptr<TrajectoryWriter> w;
  {
    const test::FileSizeLimit limit(4096);  // about 60 rows
    ASSERT_TRUE(limit.ok());
    w = std::make_unique<TrajectoryWriter>(dir / "trajectory.csv");
    for (int k = 0; k < 400; ++k) {
      stamp(k);
      w->on_frame(unit);
    }
  }
  for (int k = 400; k < 500; ++k) {  // room again
    stamp(k);
    w->on_frame(unit);
  }
  EXPECT_NO_THROW(w->on_finish());
  EXPECT_EQ(w->failures().count(), 1U);
  const std::string& said = w->failures().first();
  EXPECT_NE(said.find("trajectory.csv: write failed: File too large"), std::string::npos) << said;
  // What is there: the limit's bytes, every row whole but perhaps the last, in time order from the
  // first; the failure names the line after the last whole one.
  EXPECT_EQ(fs::file_size(dir / "trajectory.csv"), 4096U);
  std::ifstream in(dir / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t_us,", 0), 0U);
  std::size_t whole = 1;
  long long last_us = 0;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_GT(lines.size(), 10U);
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const long long us = std::stoll(lines[i].substr(0, lines[i].find(',')));
    EXPECT_EQ(us, 1'600'000'000'000'000LL + 80'000LL * static_cast<long long>(i)) << "row " << i;
    last_us = us;
    ++whole;
  }
  EXPECT_GT(last_us, 0);
  EXPECT_NE(said.find("incomplete from line " + std::to_string(whole + 1) + ";"), std::string::npos)
      << said << " (" << whole << " whole lines)";
  // With room, the same rows go through.
  TrajectoryWriter ok(dir / "trajectory_ok.csv");
  for (int k = 0; k < 400; ++k) ok.on_frame(unit);
  ok.on_finish();
  EXPECT_EQ(ok.failures().count(), 0U);
  // A writer the run never finished (an exception ended it) still leaves every row it was given.
  {
    TrajectoryWriter unfinished(dir / "trajectory_unfinished.csv");
    for (int k = 0; k < 7; ++k) unfinished.on_frame(unit);
  }
  std::ifstream rows(dir / "trajectory_unfinished.csv");
  std::size_t n = 0;
  for (std::string row; std::getline(rows, row);) ++n;
  EXPECT_EQ(n, 8U);  // the header and 7 rows
}

TEST(Metrics, OneRowPerFrameWithValuesOfTheWholeGlobalGrids) {
  Drive d("metrics", test_config());
  const auto rows = read_csv(d.out / "metrics.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames + 1));
  const auto& header = rows[0];
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), header.size());
    EXPECT_EQ(std::stoull(rows[r][col("frame")]), r - 1);
    for (const char* g : {"laser", "stereo", "fused"}) {
      const double s = std::stod(rows[r][col(std::string(g) + "_specificity")]);
      EXPECT_GE(s, 0.5 - 1e-9);
      EXPECT_LE(s, 1.0 + 1e-9);
      EXPECT_GE(std::stod(rows[r][col(std::string(g) + "_entropy")]), 0.0);
    }
    // No stereo: the stereo global grid is vacuous, specificity 1/2, nothing observed.
    EXPECT_DOUBLE_EQ(std::stod(rows[r][col("stereo_specificity")]), 0.5);
    EXPECT_EQ(rows[r][col("stereo_observed_cells")], "0");
    // Fused = laser in this drive.
    EXPECT_EQ(rows[r][col("fused_specificity")], rows[r][col("laser_specificity")]);
    // Evidence makes the fused grid more specific than the vacuous stereo one.
    EXPECT_GT(std::stod(rows[r][col("fused_specificity")]), 0.5);
  }
  // The last row equals a direct computation over every tile of the final map.
  QualitySums fused;
  d.map.map().for_each_tile([&](const MapTile& t) { fused.add(grid_quality(t.fused)); });
  const GridQuality q = fused.mean();
  const auto& last = rows.back();
  EXPECT_NEAR(std::stod(last[col("fused_entropy")]), q.mean_entropy, 2e-6);
  EXPECT_NEAR(std::stod(last[col("fused_specificity")]), q.mean_specificity, 2e-6);
  EXPECT_NEAR(std::stod(last[col("fused_obs_specificity")]), q.observed_mean_specificity, 2e-6);
  EXPECT_EQ(std::stoull(last[col("fused_observed_cells")]), q.observed_cells);
  EXPECT_EQ(std::stoull(last[col("cells")]), q.cells);
  // Life-long counts add up to the layer's cells, and the wall is FO by the end.
  std::uint64_t total = 0;
  for (const char* s : {"U", "CF", "CU", "CO", "FO"}) total += std::stoull(last[col(s)]);
  EXPECT_EQ(total, d.map.lifelong_layer().tile_count() * 128U * 128U);
  EXPECT_GT(std::stoull(last[col("FO")]), 0U);
  EXPECT_EQ(std::stoull(rows[1][col("FO")]), 0U);
}

TEST(Metrics, PlotsAreWrittenWithTheSeriesColours) {
  Drive d("plots", test_config());
  for (const char* name : {"entropy.png", "specificity.png"}) {
    const cv::Mat img = cv::imread((d.out / "plots" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, 720);
    EXPECT_EQ(img.rows, 600);
    EXPECT_GT(count_colour(img, cv::Vec3b(0, 0, 220)), 100U) << name;  // fused, red
    EXPECT_GT(count_colour(img, cv::Vec3b(0, 150, 0)), 100U) << name;  // stereo, green
  }
}

TEST(Metrics, PlotRowsStayBoundedOnALongDrive) {
  // A drive of days must not grow the process: the rows kept for the plots thin out (every other
  // one dropped at kMaxPlotRows, the step doubled) while metrics.csv keeps every frame.
  const fs::path out = fresh_dir("metrics-long");
  pipeline::CoreMapStage map{pipeline::MapStageParams{}};
  MetricsSink sink(map, out);
  pipeline::FrameUnit unit(local_grid_geometry(LocalGridParams{}));
  std::fill_n(unit.conflict.get(), unit.fused_grid.cells(), 0.0F);
  unit.origin = LocalOrigin{5'735'000.0, 620'000.0};
  unit.has_laser = true;
  unit.reference_pose = Pose3::Identity();
  fill_laser_grid(unit.laser_grid, 0.0);
  unit.fused_grid = unit.laser_grid;
  map.merge(unit);
  constexpr std::size_t kMax = MetricsSink::kMaxPlotRows;
  const std::size_t n = 2 * kMax + 8;  // two compactions: at frame kMax and at frame 2 kMax
  for (std::size_t k = 0; k < n; ++k) {
    unit.seq = k;
    unit.reference_stamp = Timestamp{Micros{1'600'000'000'000'000LL + 100'000LL * static_cast<long long>(k)}};
    sink.on_frame(unit);
    ASSERT_LE(sink.rows().size(), kMax) << "frame " << k;
    if (k + 1 == kMax) {
      EXPECT_EQ(sink.rows_step(), 1U);
    }
  }
  EXPECT_EQ(sink.rows_step(), 4U);
  // Frames 0, 4, …, n − 4 (n is a multiple of 4).
  EXPECT_EQ(sink.rows().size(), n / 4);
  sink.on_finish();
  EXPECT_EQ(read_csv(out / "metrics.csv").size(), n + 1);
  const cv::Mat img = cv::imread((out / "plots" / "specificity.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(count_colour(img, cv::Vec3b(0, 0, 220)), 100U);  // the fused series spans the plot
}

TEST(Plot, NiceTicksCoverTheRangeInRoundSteps) {
  const auto t = nice_ticks(0.48, 0.93, 5);
  ASSERT_GE(t.size(), 3U);
  EXPECT_LE(t.front(), 0.48);
  EXPECT_GE(t.back(), 0.93 - 1e-12);
  EXPECT_NEAR(t[1] - t[0], 0.1, 1e-12);
}

TEST(WholeMapRasters, AMapSpanningThousandsOfKmIsRefusedWithAMessageNotABadAlloc) {
  // Two drives 7000 km apart along the diagonal (0.4 m cells, 128-cell tiles): every tile within
  // load_map's 4000 km, but a dense raster of 4e14 cells. OUT/map/ is refused with an error naming
  // the folder and the extent; the whole-map images are skipped with an error (a sink does not throw).
  const fs::path out = fresh_dir("huge");
  pipeline::CoreMapStage map{pipeline::MapStageParams{}};
  map.map().insert_tile(TileCoord{-78'000, -78'000});
  map.map().insert_tile(TileCoord{78'000, 78'000});
  map.lifelong_layer().insert_tile(TileCoord{78'000, 78'000});
  const std::string why = raster_too_large(map.map(), &map.lifelong_layer());
  EXPECT_NE(why.find("19968128 x 19968128 cells (7987.3 km x 7987.3 km)"), std::string::npos) << why;
  try {
    write_map(out / "map", map.map(), map.lifelong_layer(), LifelongParams{}, LocalOrigin{});
    ADD_FAILURE() << "write_map wrote a raster of 4e14 cells";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((out / "map").string() + ": not written: the map spans"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out / "map" / "fused.npy"));
  FrameImageSink images(map, test_config(), out);
  EXPECT_NO_THROW(images.on_finish());
  EXPECT_FALSE(fs::exists(out / "map_lifelong.png"));
  // A map within the limit is still written.
  pipeline::CoreMapStage small{pipeline::MapStageParams{}};
  small.map().insert_tile(TileCoord{0, 0});
  small.map().insert_tile(TileCoord{3, 5});
  EXPECT_EQ(raster_too_large(small.map(), nullptr), "");
  write_map(out / "small", small.map(), small.lifelong_layer(), LifelongParams{}, LocalOrigin{});
  EXPECT_TRUE(fs::exists(out / "small" / "fused.npy"));
}

TEST(MapSave, PeriodicAndFinalSavesLoadBackAsTheMap) {
  Drive d("save", test_config());
  const fs::path file = d.out / "map.evigmap";
  ASSERT_TRUE(fs::exists(file));
  const StoredMap stored = load_map(file, d.map.map().params());
  EXPECT_EQ(stored.origin, (MapOrigin{5'735'000.0, 620'000.0}));
  ASSERT_EQ(stored.map.tile_count(), d.map.map().tile_count());
  const WorldCell wall = world_cell_of(kWallXm + 0.5, 1.0, d.map.map().params());
  EXPECT_EQ(stored.map.at(wall), d.map.map().at(wall));
  EXPECT_EQ(stored.lifelong.state_at(wall, d.map.params().lifelong), LifelongState::kFO);
}

// Save at the end of the first half, load, drive the second half: the same map as one drive.
// What crosses the cut outside the map file: CoreMapStage's previous pose, from which the speed of
// the next unit is taken (the life-long timeout clock and accumulator scale with it). A continued
// run has none, so its first unit counts as standing still; cut anywhere else, 25 cells here would
// go CF -> CU one unit late. The cut is therefore placed where the vehicle does stand still
// (units 18–22), where the continued run is exact: masses, life-long states and metrics.
TEST(MapSave, SaveLoadContinueEqualsOneDriveBitIdentically) {
  OutputConfig c = test_config();
  c.every_n_frames = 0;
  c.video = false;
  c.map_save_interval_s = 0.0;
  const Drive whole("whole", c);
  const Drive first("first_half", c, 0, kFrames / 2);
  const fs::path saved = first.out / "map.evigmap";
  const Drive second("second_half", c, kFrames / 2, kFrames, &saved);
  ASSERT_EQ(second.map.map().tile_coords(), whole.map.map().tile_coords());
  whole.map.map().for_each_tile([&](const MapTile& t) {
    const MapTile* u = second.map.map().find_tile(t.coord);
    ASSERT_NE(u, nullptr);
    for (const MapLayer l : {MapLayer::kFused, MapLayer::kLaser, MapLayer::kStereo}) {
      const EvidenceGrid& a = t.layer(l);
      const EvidenceGrid& b = u->layer(l);
      EXPECT_EQ(std::memcmp(a.occ().data(), b.occ().data(), a.cells() * sizeof(float)), 0);
      EXPECT_EQ(std::memcmp(a.free().data(), b.free().data(), a.cells() * sizeof(float)), 0);
      EXPECT_EQ(std::memcmp(a.omega().data(), b.omega().data(), a.cells() * sizeof(float)), 0);
      EXPECT_EQ(std::memcmp(a.empty().data(), b.empty().data(), a.cells() * sizeof(float)), 0);
    }
  });
  const LifelongParams& lp = whole.map.params().lifelong;
  whole.map.lifelong_layer().for_each_tile([&](const LifelongTile& t) {
    const LifelongTile* u = second.map.lifelong_layer().find_tile(t.coord);
    ASSERT_NE(u, nullptr);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < t.state.size(); ++i) {
      differ += whole.map.lifelong_layer().effective_state(t, i, lp) !=
                        second.map.lifelong_layer().effective_state(*u, i, lp)
                    ? 1U
                    : 0U;
    }
    EXPECT_EQ(differ, 0U);
  });
  // The images and metrics of the continued drive carry on the same map.
  const auto rows = read_csv(second.out / "metrics.csv");
  const auto rows_whole = read_csv(whole.out / "metrics.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames / 2 + 1));
  EXPECT_EQ(std::vector<std::string>(rows.back().begin() + 3, rows.back().end()),
            std::vector<std::string>(rows_whole.back().begin() + 3, rows_whole.back().end()));
}

TEST(MapSave, AContinuedRunsMetricsCoverTheLoadedTilesOutsideItsFootprint) {
  // The saved map gains a tile 500 m east that the second half never comes near (half its cells
  // free): every row of the continued run counts it, as the U…FO columns count every tile.
  OutputConfig c = test_config();
  c.every_n_frames = 0;
  c.video = false;
  c.map_save_interval_s = 0.0;
  const Drive first("far_first", c, 0, kFrames / 2);
  StoredMap stored = load_map(first.out / "map.evigmap", first.map.map().params());
  MapTile& far = stored.map.insert_tile(TileCoord{0, 10});
  for (std::size_t i = 0; i < far.fused.cells(); i += 2) far.fused.set(i, Bba{0.0F, 0.6F, 0.0F, 0.4F});
  const fs::path saved = first.out / "with_far_tile.evigmap";
  save_map(saved, stored.map, stored.lifelong, stored.origin);
  const Drive second("far_second", c, kFrames / 2, kFrames, &saved);
  ASSERT_NE(second.map.map().find_tile(TileCoord{0, 10}), nullptr);

  const auto rows = read_csv(second.out / "metrics.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames / 2 + 1));
  const auto& header = rows[0];
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  QualitySums fused;
  second.map.map().for_each_tile([&](const MapTile& t) { fused.add(grid_quality(t.fused)); });
  const GridQuality q = fused.mean();
  // From the first row on: every loaded tile (and any the run adds).
  EXPECT_GE(std::stoull(rows[1][col("cells")]), stored.map.tile_count() * 128U * 128U);
  const auto& last = rows.back();
  EXPECT_EQ(std::stoull(last[col("cells")]), q.cells);
  EXPECT_EQ(std::stoull(last[col("fused_observed_cells")]), q.observed_cells);
  EXPECT_NEAR(std::stod(last[col("fused_specificity")]), q.mean_specificity, 2e-6);
  EXPECT_NEAR(std::stod(last[col("fused_obs_entropy")]), q.observed_mean_entropy, 2e-6);
}

}  // namespace
}  // namespace evigrid::output
