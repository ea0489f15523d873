// `evigrid sim`'s output read back: determinism for a seed (hash of every written file), the wall
// at its distance in the LD-MRS points the replay reader returns, the INS on the UTM grid, and the
// ground-truth files decoding and agreeing with the scene.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "drivers/replay/robotcar_reader.hpp"
#include "tools/output/raster_geometry.hpp"
#include "tools/sim/simulate.hpp"
#include "tools/sim/truth.hpp"
#include "tests/support/files.hpp"

namespace evigrid::sim {
namespace {

namespace fs = std::filesystem;
using test::file_bytes;
using test::read_csv;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evigrid_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

/// FNV-1a over every file's relative path and bytes, in path order.
std::uint64_t hash_tree(const fs::path& root) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), root));
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  };
  for (const fs::path& f : files) {
    mix(f.string());
    mix(file_bytes(root / f));
  }
  return h;
}

SimOptions small(const std::string& scenario, std::uint64_t seed, double duration_s) {
  SimOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.duration_s = duration_s;
  o.image_width = 320;
  o.image_height = 240;
  return o;
}

TEST(SimLog, SameSeedGivesIdenticalFilesOtherSeedDiffers) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
  write_simulation(scene_from_options(small("wall", 5, 0.3)), a);
  write_simulation(scene_from_options(small("wall", 5, 0.3)), b);
  write_simulation(scene_from_options(small("wall", 6, 0.3)), c);
  EXPECT_EQ(hash_tree(a), hash_tree(b));
  EXPECT_NE(hash_tree(a), hash_tree(c));
  for (const fs::path& d : {a, b, c}) fs::remove_all(d);
}

TEST(SimLog, ReaderSeesTheWallAtItsDistanceAndInsOnTheUtmGrid) {
  const fs::path dir = fresh_dir("wall");
  SimOptions o = small("wall", 2, 0.5);
  Scene scene = scene_from_options(o);
  const double wall_x = scene.objects.front().pose.x_m - 0.25 - scene.ego.x_m.front();  // front face ahead of camera
  const SimSummary sum = write_simulation(scene, dir);
  EXPECT_EQ(sum.stereo_pairs, 8U);   // 16 Hz over 0.5 s (first at +1 ms)
  EXPECT_EQ(sum.ldmrs_scans, 7U);    // 12.5 Hz (first at +3 ms)
  EXPECT_EQ(sum.ins_rows, 26U);      // 50 Hz, both ends

  drivers::replay::RobotcarLog::Options ro;
  ro.image_size = cv::Size(320, 240);
  auto log = drivers::replay::RobotcarLog::open(dir, ro);
  ASSERT_EQ(log.ldmrs_stamps().size(), 7U);
  ASSERT_EQ(log.stereo_stamps().size(), 8U);
  ASSERT_EQ(log.ins().size(), 26U);
  const auto& cal = log.calibration();
  EXPECT_NEAR(cal.baseline_m, 0.239983, 1e-6);
  EXPECT_NEAR(cal.left.fx_px, 983.044006 * 320.0 / 1280.0, 1e-6);
  LaserScan scan;
  ASSERT_EQ(log.read_ldmrs(3, scan), drivers::replay::ReadStatus::kOk);
  ASSERT_GT(scan.points.size(), 500U);
  int per_layer[4] = {0, 0, 0, 0};
  std::vector<double> xs;
  for (const LaserPoint& p : scan.points) {
    const Eigen::Vector3d v = cal.T_vehicle_ldmrs * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
    EXPECT_NEAR(v.x(), wall_x, 0.15);  // 3 σ of 3 cm range noise, plus float32 storage
    xs.push_back(v.x());
    ASSERT_GE(p.layer, 0) << "layer recovered from the elevation";
    ++per_layer[p.layer];
  }
  std::nth_element(xs.begin(), xs.begin() + static_cast<long>(xs.size() / 2), xs.end());
  EXPECT_NEAR(xs[xs.size() / 2], wall_x, 0.01);
  for (int n : per_layer) EXPECT_GT(n, 100);

  const InsPose& ins0 = log.ins().front();
  EXPECT_NEAR(ins0.northing_m, 5735250.0, 5.0);
  EXPECT_NEAR(ins0.easting_m, 620350.0, 5.0);
  EXPECT_LT(std::abs(ins0.roll_rad), 0.05);
  EXPECT_LT(std::abs(ins0.pitch_rad), 0.05);
  StereoPair pair;
  ASSERT_EQ(log.read_stereo(0, pair), drivers::replay::ReadStatus::kOk);
  EXPECT_EQ(pair.left.cols, 320);
  EXPECT_EQ(pair.left.rows, 240);
  EXPECT_EQ(pair.format, PixelFormat::kBayerGB8);
  fs::remove_all(dir);
}

/// The drive's LD-MRS scans (12.5 Hz, no images) simulated with `seed` and added to `truth`.
void add_laser_pass(const Scene& scene, std::uint64_t seed, TruthAccumulator& truth) {
  Rng rng(seed);
  LaserScan scan;
  LaserTruth lt;
  for (std::int64_t t = 3000; t <= static_cast<std::int64_t>(scene.duration_s * 1e6); t += 80000) {
    simulate_ldmrs(scene, scene.start + Micros{t}, rng, scan, &lt);
    truth.add_scan(scene.start + Micros{t}, scan, lt);
  }
}

TEST(SimTruth, FilesDecodeAndAgreeWithTheScene) {
  const fs::path dir = fresh_dir("truth");
  const Scene scene = scene_from_options(small("urban", 1, 1.0));
  write_simulation(scene, dir);
  const fs::path gt = dir / "ground_truth";
  for (const char* f : {"truth_geometry.json", "truth_labels.png", "truth_obstacle_ids.png", "truth_seen_frames.png",
                        "truth_seen_moving_ms.png", "truth_seen_vacated_frames.png", "obstacles.csv", "objects.csv", "vehicle.csv", "README.txt"}) {
    EXPECT_TRUE(fs::exists(gt / f)) << f;
  }
  const output::RasterGeometry g = output::read_geometry_json(gt / "truth_geometry.json");
  EXPECT_DOUBLE_EQ(g.resolution_m, 0.2);
  const cv::Mat labels = cv::imread((gt / "truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat ids = cv::imread((gt / "truth_obstacle_ids.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.type(), CV_8UC1);
  ASSERT_EQ(ids.type(), CV_16UC1);
  ASSERT_EQ(labels.rows, g.height);
  ASSERT_EQ(labels.cols, g.width);
  ASSERT_EQ(ids.size(), labels.size());
  std::map<int, int> count;
  for (int iy = 0; iy < labels.rows; ++iy) {
    for (int ix = 0; ix < labels.cols; ++ix) {
      const int l = labels.at<std::uint8_t>(iy, ix);
      const int id = ids.at<std::uint16_t>(iy, ix);
      ++count[l];
      ASSERT_LE(l, 3);
      if (l == 2) {
        EXPECT_GT(id, 0) << "static occupied cell without an obstacle id";
      }
      if (l == 1) {
        EXPECT_EQ(id, 0) << "free cell with an obstacle id";
      }
    }
  }
  EXPECT_GT(count[1], 1000);
  EXPECT_GT(count[2], 100);
  // A known obstacle: the truck's open door. Its cells carry its id, at its scene position.
  const SceneObject* door = nullptr;
  for (const SceneObject& o : scene.objects) {
    if (o.cls == ObjectClass::kDoor) door = &o;
  }
  ASSERT_NE(door, nullptr);
  int door_cells = 0;
  for (int iy = 0; iy < ids.rows; ++iy) {
    for (int ix = 0; ix < ids.cols; ++ix) {
      if (ids.at<std::uint16_t>(iy, ix) != door->id) continue;
      ++door_cells;
      const double n = g.centre_northing(ix) - scene.origin_northing_m;
      const double e = g.centre_easting(iy) - scene.origin_easting_m;
      EXPECT_LT(std::hypot(n - door->pose.x_m, e - door->pose.y_m), 2.2);
      EXPECT_EQ(labels.at<std::uint8_t>(iy, ix), 2) << "the door is in view from the start";
    }
  }
  EXPECT_GE(door_cells, 5);
  const auto obstacles = read_csv(gt / "obstacles.csv");
  ASSERT_EQ(obstacles.front(), (std::vector<std::string>{"id", "class", "dynamic", "height_band", "laser_hits"}));
  EXPECT_EQ(obstacles.size(), scene.objects.size() + 1);
  const auto objects = read_csv(gt / "objects.csv");
  int moving = 0;
  for (const SceneObject& o : scene.objects) moving += o.dynamic ? 1 : 0;
  EXPECT_EQ(objects.size(), 1U + 11U * static_cast<std::size_t>(moving));  // 10 Hz over 1 s, both ends
  const auto vehicle = read_csv(gt / "vehicle.csv");
  ASSERT_EQ(vehicle.size(), 1U + 51U);
  EXPECT_NEAR(std::stod(vehicle[1][1]), scene.origin_northing_m + scene.ego.x_m.front(), 1e-3);
  // The urban drive stands still for its first 3 s: every cell seen, none for any speed-scaled time.
  const cv::Mat seen = cv::imread((gt / "truth_seen_frames.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat seen_moving = cv::imread((gt / "truth_seen_moving_ms.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(seen_moving.type(), CV_16UC1);
  ASSERT_EQ(seen_moving.size(), labels.size());
  EXPECT_GT(cv::countNonZero(seen), 1000);
  EXPECT_EQ(cv::countNonZero(seen_moving), 0);
  fs::remove_all(dir);
}

TEST(SimTruth, SeenMovingTimeCountsTheTimeInViewAtSpeed) {
  // Scenario "empty": the ego drives at 3 m/s (speed factor 1) for 1 s. A cell in view from the
  // first frame to the last counts 0.25 s for its first observation plus the time to its last
  // (≤ 1 s); every cell seen counts at least the 0.25 s of its first observation.
  const fs::path dir = fresh_dir("truth_moving");
  write_simulation(scene_from_options(small("empty", 1, 1.0)), dir);
  const fs::path gt = dir / "ground_truth";
  const cv::Mat seen = cv::imread((gt / "truth_seen_frames.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat moving = cv::imread((gt / "truth_seen_moving_ms.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(moving.type(), CV_16UC1);
  double max_ms = 0;
  cv::minMaxLoc(moving, nullptr, &max_ms);
  EXPECT_GE(max_ms, 1100.0);
  EXPECT_LE(max_ms, 1250.0);
  int seen_cells = 0;
  for (int iy = 0; iy < seen.rows; ++iy) {
    for (int ix = 0; ix < seen.cols; ++ix) {
      if (seen.at<std::uint16_t>(iy, ix) == 0) continue;
      ++seen_cells;
      ASSERT_GE(moving.at<std::uint16_t>(iy, ix), 249) << "cell " << ix << "," << iy;
    }
  }
  EXPECT_GT(seen_cells, 1000);
  fs::remove_all(dir);
}

TEST(SimTruth, SeenVacatedFramesCountOnlyObservationsAfterTheObjectLeftForGood) {
  // Scenario "empty" (the ego drives north at 3 m/s) with a 1 m box that crosses 12 m ahead of
  // the start from 3.5 m left to the lane in the first second, then stays there, and a wall 8 m
  // behind it. The laser rays to the wall cross the box's start cells after it left; the cells it
  // ends in (its face towards the scanner, hit in every scan) never emptied: 0.
  Scene scene = scene_from_options(small("empty", 1, 2.0));
  SceneObject box;
  box.id = static_cast<int>(scene.objects.size()) + 1;
  box.cls = ObjectClass::kBox;
  box.dynamic = true;
  Primitive part;
  part.centre_m = Eigen::Vector3d(0.0, 0.0, -0.9);
  part.half_m = Eigen::Vector3d(0.5, 0.5, 0.9);
  box.parts = {part};
  const double x = scene.ego.x_m.front() + 12.0;
  const double y0 = scene.ego.y_m.front() - 3.5;
  const double y1 = scene.ego.y_m.front();
  box.trajectory = {{0.0, {x, y0, 0.0}}, {1.0, {x, y1, 0.0}}};
  box.pose = box.trajectory.front().pose;
  box.length_m = box.width_m = 1.0;
  box.height_m = 1.8;
  scene.objects.push_back(box);
  SceneObject wall;
  wall.id = box.id + 1;
  wall.cls = ObjectClass::kWall;
  Primitive slab;
  slab.centre_m = Eigen::Vector3d(0.0, 0.0, -2.0);
  slab.half_m = Eigen::Vector3d(0.25, 15.0, 2.0);
  wall.parts = {slab};
  wall.pose = {x + 8.0, y1, 0.0};
  scene.objects.push_back(wall);
  TruthAccumulator truth(scene);
  add_laser_pass(scene, 3, truth);
  const auto cell = [&](double cx, double cy) {
    const auto ix = static_cast<std::size_t>(std::floor((cx - scene.truth_min_x_m) / scene.truth_resolution_m));
    const auto iy = static_cast<std::size_t>(std::floor((cy - scene.truth_min_y_m) / scene.truth_resolution_m));
    return iy * static_cast<std::size_t>(truth.width()) + ix;
  };
  const std::vector<std::uint8_t> labels = truth.labels();
  const std::vector<std::uint16_t>& vacated = truth.seen_vacated_frames();
  ASSERT_EQ(vacated.size(), labels.size());
  const std::size_t start = cell(x - 0.45, y0 - 0.3);
  const std::size_t end = cell(x - 0.45, y1);
  EXPECT_EQ(labels[start], 3);
  EXPECT_EQ(labels[end], 3);
  EXPECT_GT(vacated[start], 5) << "the start cells are in the fan for the whole drive after the box left";
  EXPECT_LT(vacated[start], truth.seen_frames()[start]) << "frames that saw the box there do not count";
  EXPECT_EQ(vacated[end], 0) << "the box never left its last cells";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != 3) {
      ASSERT_EQ(vacated[i], 0) << "cell " << i << " never held a moving object";
    }
  }
}

TEST(SimTruth, EchoesBeyondTheMappingLaserRangeObserveOnlyTheirRayUpToIt) {
  // A wall 30 m ahead of the standing vehicle (28.5 m from the scanner). Counted to the default 50 m
  // its face is seen and hit; counted to 20 m (laser.max_range_m 20: the mapping makes no occupied
  // cell there and clears only up to 20 m) neither, and the road is seen up to 20 m only.
  ScenarioParams p;
  p.distance_m = 30.0;
  p.duration_s = 0.5;
  const Scene full = make_scenario("wall", 1, p);
  Scene short_range = full;
  short_range.truth_ranges.laser_m = 20.0;
  TruthAccumulator a(full), b(short_range);
  add_laser_pass(full, 3, a);
  add_laser_pass(short_range, 3, b);
  const auto cell = [&](double cx, double cy) {
    const auto ix = static_cast<std::size_t>(std::floor((cx - full.truth_min_x_m) / full.truth_resolution_m));
    const auto iy = static_cast<std::size_t>(std::floor((cy - full.truth_min_y_m) / full.truth_resolution_m));
    return iy * static_cast<std::size_t>(a.width()) + ix;
  };
  const std::size_t face = cell(280.05, 351.0);
  ASSERT_NE(a.static_ids()[face], 0);
  EXPECT_GT(a.seen_frames()[face], 0);
  EXPECT_EQ(b.seen_frames()[face], 0) << "an echo the mapping discards observes nothing at its end";
  EXPECT_GT(a.obstacles().back().laser_hits, 0U);
  EXPECT_EQ(b.obstacles().back().laser_hits, 0U) << "nor counts as a hit";
  const std::size_t road_near = cell(265.0, 350.0);  // 13.5 m from the scanner
  const std::size_t road_far = cell(275.0, 350.0);   // 23.5 m
  EXPECT_GT(a.seen_frames()[road_near], 0);
  EXPECT_GT(b.seen_frames()[road_near], 0) << "the ray up to the range is observed";
  EXPECT_GT(a.seen_frames()[road_far], 0);
  EXPECT_EQ(b.seen_frames()[road_far], 0);
}

TEST(SimTruth, TheTruthRangesReachTheWrittenLabels) {
  // The wall 15 m ahead: seen by both sensors at the default ranges (50 m, 0-40 m deep), by neither
  // when the options give 10 m for both, as `evigrid sim` passes laser.max_range_m and the stereo
  // model's depth range. A road cell 5 m ahead is observed either way.
  SimOptions near = small("wall", 1, 0.3);
  near.truth_ranges.laser_m = 10.0;
  near.truth_ranges.stereo_far_m = 10.0;
  const fs::path full_dir = fresh_dir("ranges_full"), near_dir = fresh_dir("ranges_near");
  const Scene full_scene = scene_from_options(small("wall", 1, 0.3));
  write_simulation(full_scene, full_dir);
  write_simulation(scene_from_options(near), near_dir);
  const cv::Mat full = cv::imread((full_dir / "ground_truth/truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat short_range = cv::imread((near_dir / "ground_truth/truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(full.type(), CV_8UC1);
  ASSERT_EQ(full.size(), short_range.size());
  const auto label = [&](const cv::Mat& m, double cx, double cy) {
    const int ix = static_cast<int>(std::floor((cx - full_scene.truth_min_x_m) / full_scene.truth_resolution_m));
    const int iy = static_cast<int>(std::floor((cy - full_scene.truth_min_y_m) / full_scene.truth_resolution_m));
    return static_cast<int>(m.at<std::uint8_t>(iy, ix));
  };
  EXPECT_EQ(label(full, 265.05, 350.4), 2) << "the wall's face, observed";
  EXPECT_EQ(label(short_range, 265.05, 350.4), 0) << "beyond both truth ranges";
  EXPECT_EQ(label(full, 255.0, 350.0), 1);
  EXPECT_EQ(label(short_range, 255.0, 350.0), 1);
}

/// One camera frame of a wall 10 m ahead of the standing vehicle (320 x 240 images, no laser),
/// put into truths of variants of the scene (each with other TruthRanges).
struct WallFrame {
  WallFrame() {
    ScenarioParams p;
    p.distance_m = 10.0;
    p.duration_s = 0.2;
    p.image_width = 320;
    p.image_height = 240;
    scene = make_scenario("wall", 1, p);
    Rng rng(5);
    StereoPair pair;
    render_stereo(scene, scene.start, rng, pair, &truth);
    cam = left_camera_in_scene(scene, scene.start);
    width = TruthAccumulator(scene).width();
  }
  /// The truth of `variant` (the scene with other ranges) after the frame.
  [[nodiscard]] TruthAccumulator observed(const Scene& variant) const {
    TruthAccumulator t(variant);
    t.add_stereo(scene.start, truth);
    return t;
  }
  /// The truth cell `ahead_m` in front of the camera, 0.1 m to its right.
  [[nodiscard]] std::size_t cell(double ahead_m) const {
    const Eigen::Vector3d q = cam * Eigen::Vector3d(ahead_m, 0.1, 0.0);
    const auto ix = static_cast<std::size_t>(std::floor((q.x() - scene.truth_min_x_m) / scene.truth_resolution_m));
    const auto iy = static_cast<std::size_t>(std::floor((q.y() - scene.truth_min_y_m) / scene.truth_resolution_m));
    return iy * static_cast<std::size_t>(width) + ix;
  }
  /// How many of the road's cells 5-7 m ahead (nearer is below the view) `t` saw.
  [[nodiscard]] int road_seen(const TruthAccumulator& t) const {
    int n = 0;
    for (double x = 5.1; x < 7.0; x += 0.2) n += t.seen_frames()[cell(x)] > 0 ? 1 : 0;
    return n;
  }
  [[nodiscard]] std::size_t face() const { return cell(10.05); }

  Scene scene;
  StereoTruth truth;
  Pose3 cam = Pose3::Identity();
  int width = 0;
};

TEST(SimTruth, CameraPixelsOutsideTheStereoDepthRangeObserveNothing) {
  // At the default range (0 to 40 m deep) the camera sees the wall's face and the road before it;
  // with the depths the stereo model counts starting at 12 m, nothing (the matcher gives no
  // evidence nearer); ending at 8 m, the road up to 8 m but not the wall.
  const WallFrame w;
  Scene from_12 = w.scene, to_8 = w.scene;
  from_12.truth_ranges.stereo_near_m = 12.0;
  to_8.truth_ranges.stereo_far_m = 8.0;
  const TruthAccumulator a = w.observed(w.scene), b = w.observed(from_12), c = w.observed(to_8);
  ASSERT_NE(a.static_ids()[w.face()], 0) << "the wall's face";
  EXPECT_GT(a.seen_frames()[w.face()], 0);
  EXPECT_GT(w.road_seen(a), 0);
  EXPECT_EQ(b.seen_frames()[w.face()], 0) << "nearer than the depths counted";
  EXPECT_EQ(std::count_if(b.seen_frames().begin(), b.seen_frames().end(), [](auto n) { return n > 0; }), 0);
  EXPECT_EQ(c.seen_frames()[w.face()], 0) << "deeper than the depths counted";
  EXPECT_EQ(w.road_seen(c), w.road_seen(a));
}

TEST(SimTruth, CameraRowsOutsideTheStereoRegionObserveNothing) {
  // The stereo model's region of interest cut to the upper half of the image
  // (stereo.model.roi_bottom_frac 0.5): the road in front lies in the rows below it and is not
  // observed; the wall's face, above the horizon too, is. Cut to the lower half (roi_top_frac
  // 0.5), the road is observed as with every row.
  const WallFrame w;
  Scene upper = w.scene, lower = w.scene;
  upper.truth_ranges.stereo_roi_bottom_frac = 0.5;
  lower.truth_ranges.stereo_roi_top_frac = 0.5;
  const TruthAccumulator a = w.observed(w.scene), b = w.observed(upper), c = w.observed(lower);
  ASSERT_GT(w.road_seen(a), 0);
  EXPECT_EQ(w.road_seen(b), 0) << "the road is in the rows below the region";
  EXPECT_GT(b.seen_frames()[w.face()], 0) << "the wall above the horizon";
  EXPECT_EQ(w.road_seen(c), w.road_seen(a));
}

TEST(SimTruth, UrbanDoorAndGateArmAreNeverHitBicyclesRarely) {
  // The whole default drive's laser pass (no images): the claims the evaluation relies on.
  const Scene scene = make_scenario("urban", 1);
  TruthAccumulator truth(scene);
  add_laser_pass(scene, 11, truth);
  std::uint64_t car_hits = 0;
  for (const ObstacleTruth& o : truth.obstacles()) {
    if (o.cls == ObjectClass::kParkedCar) car_hits = std::max(car_hits, o.laser_hits);
  }
  int bikes = 0;
  for (const ObstacleTruth& o : truth.obstacles()) {
    if (o.cls == ObjectClass::kDoor || o.cls == ObjectClass::kGateArm) {
      EXPECT_EQ(o.laser_hits, 0U) << class_name(o.cls);
      EXPECT_EQ(o.height_band, kBandAbove) << class_name(o.cls);
    }
    if (o.cls == ObjectClass::kBicycle) {
      ++bikes;
      EXPECT_GT(o.laser_hits, 0U) << "a bicycle must have some returns";
      EXPECT_LT(o.laser_hits * 5, car_hits) << "few returns compared with a car";
    }
    if (o.cls == ObjectClass::kPole && o.height_band != 0) {
      EXPECT_GT(o.laser_hits, 0U) << "pole " << o.id;
    }
  }
  EXPECT_EQ(bikes, 2);
  // The laser's rays pass under the door while the car drives past: its cells are crossed (seen
  // in frames) but no sensor saw the door, so no speed-scaled time in view; a parked car the laser
  // hit has some.
  int door_crossed = 0;
  double door_moving = 0.0, hit_car_moving = 0.0;
  for (std::size_t i = 0; i < truth.static_ids().size(); ++i) {
    const int id = truth.static_ids()[i];
    if (id == 0) continue;
    const SceneObject& o = scene.objects[static_cast<std::size_t>(id - 1)];
    if (o.cls == ObjectClass::kDoor) {
      door_crossed += truth.seen_frames()[i] > 0 ? 1 : 0;
      door_moving = std::max(door_moving, static_cast<double>(truth.seen_moving_s()[i]));
    }
    if (o.cls == ObjectClass::kParkedCar && truth.obstacles()[static_cast<std::size_t>(id - 1)].laser_hits > 0) {
      hit_car_moving = std::max(hit_car_moving, static_cast<double>(truth.seen_moving_s()[i]));
    }
  }
  EXPECT_GT(door_crossed, 0);
  EXPECT_EQ(door_moving, 0.0);
  EXPECT_GT(hit_car_moving, 0.5);
}

}  // namespace
}  // namespace evigrid::sim
