// evigrid eval on a hand-built truth and map whose scores are computed by hand.
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "tools/eval/eval.hpp"
#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::eval {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

class EvalFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("evigrid_eval_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(root_ / "sim" / "ground_truth");
    fs::create_directories(root_ / "out" / "map");
    // Truth: 0.2 m cells, 50 along northing (x) × 20 along easting (y), all free but for
    // a wall (id 1, hit by the laser), a raised obstacle no laser point hit (id 2), and a
    // moving object's footprint (id 3).
    const fs::path gt = root_ / "sim" / "ground_truth";
    output::write_geometry_json(gt / "truth_geometry.json", {0.2, 1000.0, 2000.0, 50, 20});
    cv::Mat labels(20, 50, CV_8U, cv::Scalar(1));
    cv::Mat ids(20, 50, CV_16U, cv::Scalar(0));
    labels(cv::Rect(30, 5, 2, 10)) = 2;  // x 30..31, y 5..14
    ids(cv::Rect(30, 5, 2, 10)) = 1;
    labels(cv::Rect(40, 5, 2, 5)) = 2;   // x 40..41, y 5..9
    ids(cv::Rect(40, 5, 2, 5)) = 2;
    labels(cv::Rect(10, 8, 4, 4)) = 3;   // x 10..13, y 8..11
    ids(cv::Rect(10, 8, 4, 4)) = 3;
    cv::imwrite((gt / "truth_labels.png").string(), labels);
    cv::imwrite((gt / "truth_obstacle_ids.png").string(), ids);
    seen_ = cv::Mat(20, 50, CV_16U, cv::Scalar(100));  // every cell observed in 100 frames
    seen_moving_ms_ = cv::Mat(20, 50, CV_16U, cv::Scalar(4000));  // for 4 s while moving
    write_seen();
    std::ofstream(gt / "obstacles.csv") << "id,class,dynamic,height_band,laser_hits\n1,wall,0,2,120\n"
                                           "2,gate,0,4,0\n3,pedestrian,1,2,40\n";
    // Map: 0.4 m cells over the same area, everything observed free-ish.
    map_geometry_ = {0.4, 1000.0, 2000.0, 25, 10};
    output::write_geometry_json(root_ / "out" / "map" / "geometry.json", map_geometry_);
    fused_ = laser_ = stereo_ = masses(0.0F);
    states_ = cv::Mat(10, 25, CV_8U, cv::Scalar(1));  // CF
  }
  void TearDown() override { fs::remove_all(root_); }
  void write_seen() {
    cv::imwrite((root_ / "sim" / "ground_truth" / "truth_seen_frames.png").string(), seen_);
    cv::imwrite((root_ / "sim" / "ground_truth" / "truth_seen_moving_ms.png").string(), seen_moving_ms_);
  }

  std::vector<float> masses(float occ) const {
    std::vector<float> m(static_cast<std::size_t>(map_geometry_.width * map_geometry_.height) * 4);
    for (std::size_t i = 0; i < m.size() / 4; ++i) {
      m[4 * i + 0] = 0.0F;
      m[4 * i + 1] = 0.5F - occ;
      m[4 * i + 2] = occ;
      m[4 * i + 3] = 0.5F;
    }
    return m;
  }
  /// The wall (truth x 30..31, y 5..14 = map x 15, rows 2..7) held occupied in the fused map, FO in
  /// map rows 2..last_fo_row and CO below.
  void hold_wall(int last_fo_row) {
    for (int iy = 2; iy <= 7; ++iy) {
      occupy(fused_, 15, iy);
      states_.at<std::uint8_t>(iy, 15) = iy <= last_fo_row ? 4 : 3;
    }
  }
  static void expect_sa(const EvalResult& r, std::uint64_t cells, std::uint64_t fo, std::uint64_t short_cells) {
    EXPECT_EQ(r.lifelong.static_cells, cells);
    EXPECT_EQ(r.lifelong.static_fo, fo);
    EXPECT_EQ(r.lifelong.static_cells_short, short_cells);
    EXPECT_DOUBLE_EQ(r.lifelong.sa, static_cast<double>(fo) / static_cast<double>(cells));
  }
  static void occupy(std::vector<float>& m, int ix, int iy) {
    const std::size_t i = static_cast<std::size_t>(iy) * 25 + static_cast<std::size_t>(ix);
    m[4 * i + 1] = 0.0F;
    m[4 * i + 2] = 0.8F;
    m[4 * i + 3] = 0.2F;
  }
  void write_map() {
    const fs::path map = root_ / "out" / "map";
    const std::vector<std::size_t> shape{10, 25, 4};
    output::write_npy(map / "fused.npy", std::span<const float>(fused_), shape);
    output::write_npy(map / "laser.npy", std::span<const float>(laser_), shape);
    output::write_npy(map / "stereo.npy", std::span<const float>(stereo_), shape);
    cv::imwrite((map / "lifelong.png").string(), states_);
  }

  fs::path root_;
  output::RasterGeometry map_geometry_;
  std::vector<float> fused_, laser_, stereo_;
  cv::Mat states_;
  cv::Mat seen_;
  cv::Mat seen_moving_ms_;
};

TEST_F(EvalFixture, UnhitObstaclesCountTheSurfaceASensorSawWhileMoving) {
  // The raised obstacle (id 2, truth x 40..41, y 5..9): only its cells y 5..6 were seen while
  // moving (a camera pixel or laser point on them); y 7..9 count as surface only by their free
  // neighbours. Fused predicts truth y 4..5 (map row 2): it recalls y 5..7 (within 0.5 m), of which
  // the seen y 5..6; stereo predicts y 8..9 (map row 4): it recalls y 6..9, of which the seen y 6.
  seen_moving_ms_(cv::Rect(40, 7, 2, 3)) = 0;
  write_seen();
  occupy(fused_, 20, 2);
  occupy(stereo_, 20, 4);
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  ASSERT_EQ(r.unhit_obstacles.size(), 1U);
  const UnhitObstacleScore& o = r.unhit_obstacles[0];
  EXPECT_EQ(o.surface_cells, 10U);
  EXPECT_TRUE(o.seen_known);
  EXPECT_EQ(o.seen_surface_cells, 4U);
  EXPECT_EQ(o.fused_recalled, 6U);
  EXPECT_EQ(o.fused_recalled_seen, 4U);
  EXPECT_EQ(o.stereo_recalled, 8U);
  EXPECT_EQ(o.stereo_recalled_seen, 2U);
  EXPECT_EQ(o.laser_recalled_seen, 0U);
  EXPECT_NE(to_table(r, EvalParams{}).find("seen while moving 4: laser 0 stereo 2 fused 4"), std::string::npos)
      << to_table(r, EvalParams{});
  // Without the speed condition the raster is not read: the counts are unknown, null in the JSON.
  EvalParams no_speed;
  no_speed.min_seen_moving_s = 0.0;
  const EvalResult u = evaluate(root_ / "out", root_ / "sim", no_speed);
  ASSERT_EQ(u.unhit_obstacles.size(), 1U);
  EXPECT_FALSE(u.unhit_obstacles[0].seen_known);
  EXPECT_NE(to_json(u, no_speed).find("\"seen_surface_cells\": null"), std::string::npos);
  EXPECT_EQ(to_table(u, no_speed).find("seen while moving"), std::string::npos);
}

TEST_F(EvalFixture, ScoresMatchHandCount) {
  for (int iy = 2; iy <= 7; ++iy) {  // the wall: map x 15 covers truth x 30..31
    occupy(fused_, 15, iy);
    occupy(laser_, 15, iy);
    states_.at<std::uint8_t>(iy, 15) = 4;
  }
  for (int iy = 2; iy <= 4; ++iy) {  // the raised obstacle: only stereo sees it
    occupy(fused_, 20, iy);
    occupy(stereo_, 20, iy);
    states_.at<std::uint8_t>(iy, 20) = 4;
  }
  occupy(fused_, 5, 8);  // a false positive in free space: 4 truth cells
  occupy(fused_, 6, 5);  // the moving object's trail: 4 truth cells
  states_.at<std::uint8_t>(5, 6) = 4;
  write_map();

  const fs::path errors = root_ / "out" / "errors.png";
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{}, errors);
  EXPECT_EQ(r.region_cells, 1000U);
  // The error picture: north up (truth x 49 at the top row), east right; truth (y, x) at
  // pixel (49 − x, y). The wall green (true positive), the false positive red, the trail in the
  // moving object's footprint orange-blue, free region dark grey.
  const cv::Mat pic = cv::imread(errors.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(pic.rows, 50);
  ASSERT_EQ(pic.cols, 20);
  const auto colour = [&](int x, int y) { return pic.at<cv::Vec3b>(49 - x, y); };
  const auto as_vec = [](ErrorColour k) { return cv::Vec3b(k.b, k.g, k.r); };
  EXPECT_EQ(colour(30, 5), as_vec(kErrorTruePositive));
  EXPECT_EQ(colour(10, 16), as_vec(kErrorFalsePositive));
  EXPECT_EQ(colour(12, 10), as_vec(kErrorTrail));
  EXPECT_EQ(colour(45, 2), as_vec(kErrorRegion));
  EXPECT_EQ(r.fused.surface_cells, 30U);
  EXPECT_EQ(r.fused.recalled, 30U);
  EXPECT_EQ(r.fused.predicted, 44U);
  EXPECT_EQ(r.fused.true_positive, 36U);
  EXPECT_EQ(r.fused.false_positive, 4U);
  EXPECT_EQ(r.fused.trail, 4U);
  EXPECT_DOUBLE_EQ(r.fused.precision, 0.9);
  EXPECT_DOUBLE_EQ(r.fused.unhit_recall, 1.0);
  EXPECT_EQ(r.laser.recalled, 20U);
  EXPECT_DOUBLE_EQ(r.laser.unhit_recall, 0.0);
  EXPECT_DOUBLE_EQ(r.laser.precision, 1.0);
  EXPECT_EQ(r.stereo.recalled, 10U);
  EXPECT_DOUBLE_EQ(r.stereo.unhit_recall, 1.0);
  EXPECT_EQ(r.lifelong.static_cells, 30U);
  EXPECT_DOUBLE_EQ(r.lifelong.sa, 1.0);
  EXPECT_EQ(r.lifelong.dynamic_cells, 16U);
  EXPECT_EQ(r.lifelong.dynamic_fo, 4U);
  EXPECT_DOUBLE_EQ(r.lifelong.da, 0.75);
  EXPECT_NEAR(r.lifelong.aa, std::sqrt(0.75), 1e-12);
  // The raised obstacle (id 2) one by one: stereo and fused see all of it, the laser none; no
  // vehicle.csv, so no closest distance.
  ASSERT_EQ(r.unhit_obstacles.size(), 1U);
  EXPECT_EQ(r.unhit_obstacles[0].id, 2);
  EXPECT_EQ(r.unhit_obstacles[0].cls, "gate");
  EXPECT_EQ(r.unhit_obstacles[0].surface_cells, 10U);
  EXPECT_EQ(r.unhit_obstacles[0].laser_recalled, 0U);
  EXPECT_EQ(r.unhit_obstacles[0].stereo_recalled, 10U);
  EXPECT_EQ(r.unhit_obstacles[0].fused_recalled, 10U);
  EXPECT_DOUBLE_EQ(r.unhit_obstacles[0].closest_m, -1.0);
  const std::string json = to_json(r, EvalParams{});
  EXPECT_NE(json.find("\"unhit_recall\": 1.000000"), std::string::npos) << json;
  EXPECT_NE(json.find("{\"id\": 2, \"class\": \"gate\", \"surface_cells\": 10, \"laser_recalled\": 0, "
                      "\"stereo_recalled\": 10, \"fused_recalled\": 10, \"closest_m\": -1.00, "
                      "\"seen_surface_cells\": 10, \"laser_recalled_seen\": 0, \"stereo_recalled_seen\": 10, "
                      "\"fused_recalled_seen\": 10, \"near_hit_cells\": 0}"),
            std::string::npos)
      << json;
  EXPECT_NE(to_table(r, EvalParams{}).find("fused"), std::string::npos);
  EXPECT_NE(to_table(r, EvalParams{}).find("unhit obstacle 2 (gate)"), std::string::npos) << to_table(r, EvalParams{});

  // With the vehicle track: the nearest of the obstacle's cells (truth x 40, y 7: northing 1008.1,
  // easting 2001.5) lies 8.1 m from the vehicle's one position.
  std::ofstream(root_ / "sim" / "ground_truth" / "vehicle.csv")
      << "t_us,northing_m,easting_m,down_m,roll_rad,pitch_rad,yaw_rad,speed_mps\n0,1000.0,2001.5,0,0,0,0,0\n"
         "20000,990.0,2001.5,0,0,0,0,0\n";
  const EvalResult with_track = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  ASSERT_EQ(with_track.unhit_obstacles.size(), 1U);
  EXPECT_NEAR(with_track.unhit_obstacles[0].closest_m, 8.1, 1e-9);
  // Without the track no obstacle counts as near; with it the obstacle (8.1 m) is within the
  // default 20 m, and the near recall is the obstacle's; within 8 m it is not near.
  EXPECT_EQ(r.fused.unhit_near_surface_cells, 0U);
  EXPECT_NE(to_table(r, EvalParams{}).find("100.0%              -"), std::string::npos) << to_table(r, EvalParams{});
  EXPECT_EQ(with_track.fused.unhit_near_surface_cells, 10U);
  EXPECT_EQ(with_track.fused.unhit_near_recalled, 10U);
  EXPECT_EQ(with_track.laser.unhit_near_recalled, 0U);
  EXPECT_DOUBLE_EQ(with_track.stereo.unhit_near_recall, 1.0);
  EXPECT_DOUBLE_EQ(with_track.laser.unhit_near_recall, 0.0);
  EXPECT_NE(to_json(with_track, EvalParams{}).find("\"unhit_near_recall\": 1.000000, \"unhit_near_surface_cells\": 10"),
            std::string::npos);
  EvalParams within_8m;
  within_8m.unhit_near_m = 8.0;
  const EvalResult too_far = evaluate(root_ / "out", root_ / "sim", within_8m);
  EXPECT_EQ(too_far.fused.unhit_near_surface_cells, 0U);
  EXPECT_EQ(too_far.fused.unhit_surface_cells, 10U);
  EXPECT_NE(to_table(too_far, within_8m).find("unhit<=8m"), std::string::npos) << to_table(too_far, within_8m);
  EXPECT_NE(to_table(with_track, EvalParams{}).find("unhit<=20m"), std::string::npos);
}

TEST_F(EvalFixture, ScoresByDistanceFromTheVehiclesPathPutEachCellInItsBand) {
  // ScoresMatchHandCount's map; the vehicle drives along truth row y 0 (easting 2000.1), so a
  // cell's distance is 0.2 m × y. Bands 0.75 m wide, 4 of them: y 0..3, 4..7, 8..11, 12+ (no cell
  // centre on a boundary).
  for (int iy = 2; iy <= 7; ++iy) occupy(fused_, 15, iy);  // the wall: truth x 30..31, y 4..15
  for (int iy = 2; iy <= 4; ++iy) occupy(fused_, 20, iy);  // the raised obstacle: y 4..9
  occupy(fused_, 5, 8);  // a false positive: truth x 10..11, y 16..17
  occupy(fused_, 6, 5);  // the moving object's trail: y 10..11
  write_map();
  EvalParams p;
  p.distance_band_m = 0.75;
  p.distance_bands = 4;
  EXPECT_TRUE(evaluate(root_ / "out", root_ / "sim", p).fused.by_distance.empty()) << "no vehicle.csv, no bands";
  EXPECT_NE(to_json(evaluate(root_ / "out", root_ / "sim", p), p).find("\"by_distance\": null"), std::string::npos);
  std::ofstream(root_ / "sim" / "ground_truth" / "vehicle.csv")
      << "t_us,northing_m,easting_m,down_m,roll_rad,pitch_rad,yaw_rad,speed_mps\n0,1000.1,2000.1,0,0,0,0,0\n"
         "1000000,1005.0,2000.1,0,0,0,0,5\n2000000,1009.9,2000.1,0,0,0,0,5\n";
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", p);
  ASSERT_EQ(r.fused.by_distance.size(), 4U);
  struct Want {
    double from, to;
    std::uint64_t surface, recalled, tp, fp, trail;
  };
  const Want want[] = {{0.0, 0.75, 0, 0, 0, 0, 0},
                       {0.75, 1.5, 12, 12, 16, 0, 0},  // wall y 4..7 (surface 5..7), obstacle y 4..7
                       {1.5, 2.25, 12, 12, 12, 0, 4},  // wall and obstacle y 8..11 (obstacle to 9), the trail
                       {2.25, -1.0, 6, 6, 8, 4, 0}};   // wall y 12..15 (surface to 14), the false positive
  for (std::size_t b = 0; b < 4; ++b) {
    const DistanceBand& got = r.fused.by_distance[b];
    EXPECT_DOUBLE_EQ(got.from_m, want[b].from) << b;
    EXPECT_DOUBLE_EQ(got.to_m, want[b].to) << b;
    EXPECT_EQ(got.surface_cells, want[b].surface) << b;
    EXPECT_EQ(got.recalled, want[b].recalled) << b;
    EXPECT_EQ(got.true_positive, want[b].tp) << b;
    EXPECT_EQ(got.false_positive, want[b].fp) << b;
    EXPECT_EQ(got.trail, want[b].trail) << b;
  }
  // The bands add up to the whole.
  std::uint64_t tp = 0, fp = 0, surface = 0;
  for (const DistanceBand& b : r.fused.by_distance) {
    tp += b.true_positive;
    fp += b.false_positive;
    surface += b.surface_cells;
  }
  EXPECT_EQ(tp, r.fused.true_positive);
  EXPECT_EQ(fp, r.fused.false_positive);
  EXPECT_EQ(surface, r.fused.surface_cells);
  EXPECT_EQ(r.laser.by_distance.size(), 4U);
  const std::string json = to_json(r, p);
  EXPECT_NE(json.find("\"by_distance\": [{\"from_m\": 0, \"to_m\": 0.75, \"surface_cells\": 0, "), std::string::npos) << json;
  EXPECT_NE(json.find("{\"from_m\": 2.25, \"to_m\": null, \"surface_cells\": 6, \"recalled\": 6, \"true_positive\": 8, "
                      "\"false_positive\": 4, \"trail\": 0}]"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"distance_band_m\": 0.75, \"distance_bands\": 4"), std::string::npos) << json;
  const std::string table = to_table(r, p);
  EXPECT_THAT(table, HasSubstr("fused grid by distance from the vehicle's path [m]:\n"
                               "  band               0-0.75 0.75-1.5 1.5-2.25    2.25+\n"
                               "  precision               -   100.0%   100.0%    66.7%\n"
                               "  false positives         0        0        0        4\n"
                               "  recall                  -   100.0%   100.0%   100.0%\n"
                               "  surface cells           0       12       12        6\n"))
      << table;
}

TEST_F(EvalFixture, UnhitCellsBesideWhatTheLaserHitAreNotScoredAsUnhit) {
  // Two more obstacles no laser point hit: id 4 (truth x 32..35, y 5..6) against the wall the laser
  // hit (x 30..31), id 5 (x 14..15, y 8..9) against the pedestrian's footprint (x 10..13, the laser
  // hit it). Their cells within 0.5 m (2.5 truth cells) of either, id 4's x 32..33 and all of
  // id 5, are left out of the unhit recall: a prediction there matches the wall or the pedestrian
  // as well. Id 4's x 34..35 (0.6 and 0.8 m from the wall) stay scored.
  const fs::path gt = root_ / "sim" / "ground_truth";
  cv::Mat labels = cv::imread((gt / "truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  cv::Mat ids = cv::imread((gt / "truth_obstacle_ids.png").string(), cv::IMREAD_UNCHANGED);
  labels(cv::Rect(32, 5, 4, 2)) = 2;
  ids(cv::Rect(32, 5, 4, 2)) = 4;
  labels(cv::Rect(14, 8, 2, 2)) = 2;
  ids(cv::Rect(14, 8, 2, 2)) = 5;
  cv::imwrite((gt / "truth_labels.png").string(), labels);
  cv::imwrite((gt / "truth_obstacle_ids.png").string(), ids);
  std::ofstream(gt / "obstacles.csv") << "id,class,dynamic,height_band,laser_hits\n1,wall,0,2,120\n2,gate,0,4,0\n"
                                         "3,pedestrian,1,2,40\n4,arm,0,4,0\n5,sign,0,4,0\n";
  for (int iy = 2; iy <= 7; ++iy) occupy(laser_, 15, iy);  // the wall, as the laser saw it
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.unhit_near_hit, 8U);
  EXPECT_EQ(r.laser.unhit_surface_cells, 14U);  // the gate's 10 and id 4's x 34..35
  EXPECT_EQ(r.laser.unhit_recalled, 0U);        // x 34 lies 0.6 m from the laser's wall
  ASSERT_EQ(r.unhit_obstacles.size(), 3U);
  EXPECT_EQ(r.unhit_obstacles[1].id, 4);
  EXPECT_EQ(r.unhit_obstacles[1].surface_cells, 4U);
  EXPECT_EQ(r.unhit_obstacles[1].near_hit_cells, 4U);
  EXPECT_EQ(r.unhit_obstacles[2].id, 5);
  EXPECT_EQ(r.unhit_obstacles[2].surface_cells, 0U);
  EXPECT_EQ(r.unhit_obstacles[2].near_hit_cells, 4U);
  const std::string json = to_json(r, EvalParams{});
  EXPECT_NE(json.find("\"fused_observed_cells\": 1000, \"unhit_near_hit\": 8,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"fused_recalled_seen\": 0, \"near_hit_cells\": 4}"), std::string::npos) << json;
  EXPECT_NE(to_table(r, EvalParams{}).find("unhit obstacle 4 (arm): 4 surface cells"), std::string::npos)
      << to_table(r, EvalParams{});
  EXPECT_NE(to_table(r, EvalParams{}).find("4 more cells beside what the laser hit, not scored"), std::string::npos);
}

TEST_F(EvalFixture, ToleranceChangesTheMatch) {
  occupy(fused_, 17, 4);  // 2 map cells (0.8 m) beyond the wall
  write_map();
  EvalParams tight;
  tight.tolerance_m = 0.2;
  const fs::path errors = root_ / "out" / "errors.png";
  EXPECT_EQ(evaluate(root_ / "out", root_ / "sim", tight, errors).fused.true_positive, 0U);
  // The wall's surface is then recalled nowhere: magenta in the error picture (truth y 5, x 30).
  const cv::Mat pic = cv::imread(errors.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(pic.empty());
  EXPECT_EQ(pic.at<cv::Vec3b>(49 - 30, 5), cv::Vec3b(kErrorMissed.b, kErrorMissed.g, kErrorMissed.r));
  EvalParams loose;
  loose.tolerance_m = 1.5;
  EXPECT_GT(evaluate(root_ / "out", root_ / "sim", loose).fused.true_positive, 0U);
}

TEST_F(EvalFixture, TheOccupiedAndObservedThresholdsDecideWhatCountsAsPredictedAndObserved) {
  // One wall cell at m(O) 0.8 (m(Ω) 0.2), everything else m(O) 0 with m(Ω) 0.5.
  occupy(fused_, 15, 4);
  write_map();
  const EvalResult base = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(base.fused.predicted, 4U);  // the map cell's 2 x 2 truth cells
  EvalParams strict;
  strict.occupied_threshold = 0.85;  // 0.8 is no longer occupied
  EXPECT_EQ(evaluate(root_ / "out", root_ / "sim", strict).fused.predicted, 0U);
  // Observed: m(Ω) below eval.observed_threshold. At 0.4 only the wall cell (m(Ω) 0.2) is.
  EXPECT_EQ(base.fused_observed_cells, base.region_cells);  // default 0.99: all of them
  EvalParams sure;
  sure.observed_threshold = 0.4;
  EXPECT_EQ(evaluate(root_ / "out", root_ / "sim", sure).fused_observed_cells, 4U);
}

TEST_F(EvalFixture, SaScoresOnlyStaticCellsSeenLongEnough) {
  // The wall (truth x 30..31, y 5..14) held occupied in the fused map; its rows y 5..7 end FO,
  // rows y 8..14 end CO. The truth saw rows y 8..14 in only 10 frames: with min_seen_frames 43
  // they are not scored and SA is 6/6; with min_seen_frames 0 every wall cell is and SA is 6/20.
  hold_wall(3);  // map rows 2..3 = truth y 4..7
  seen_(cv::Rect(30, 8, 2, 7)) = 10;
  write_seen();
  write_map();
  expect_sa(evaluate(root_ / "out", root_ / "sim", EvalParams{}), 6, 6, 14);  // truth y 5..7, both columns
  EvalParams all;
  all.min_seen_frames = 0;
  expect_sa(evaluate(root_ / "out", root_ / "sim", all), 20, 6, 0);
}

TEST_F(EvalFixture, SaSeenAlsoScoresStaticCellsTheFusedMapDoesNotHoldOccupied) {
  // The wall (truth x 30..31, y 5..14), seen long enough throughout: the fused map holds y 5..9
  // occupied (map rows 2..4, FO); y 10..11 (row 5) are FO though the map ends them free; y 12..14
  // (rows 6..7) end free and CF. SA scores the held cells only, 10 of 10; sa_seen, issue 7's
  // wording, all 20, of which 14 FO, and the raised obstacle's 10 surface cells (seen long enough,
  // never held, CF): 14 of 30.
  for (int iy = 2; iy <= 4; ++iy) {
    occupy(fused_, 15, iy);
    states_.at<std::uint8_t>(iy, 15) = 4;
  }
  states_.at<std::uint8_t>(5, 15) = 4;
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  expect_sa(r, 10, 10, 0);
  EXPECT_EQ(r.lifelong.static_seen_cells, 30U);
  EXPECT_EQ(r.lifelong.static_seen_fo, 14U);
  EXPECT_DOUBLE_EQ(r.lifelong.sa_seen, 14.0 / 30.0);
  EXPECT_NE(to_json(r, EvalParams{}).find("\"sa_seen\": 0.466667, \"static_seen_cells\": 30, \"static_seen_fo\": 14,"),
            std::string::npos)
      << to_json(r, EvalParams{});
  EXPECT_NE(to_table(r, EvalParams{}).find("held occupied by the fused map or not: 46.7% (14 of 30 FO)"), std::string::npos)
      << to_table(r, EvalParams{});
}

TEST_F(EvalFixture, SaDoesNotScoreStaticCellsSeenOnlyFromAStandingCar) {
  // The whole wall (truth x 30..31, y 5..14) held occupied, seen in 100 frames; rows y 5..9 end FO,
  // rows y 10..14 CO. Rows y 10..14 were in view for 4 s but only 1.4 speed-scaled seconds (the car
  // stood still most of the time): below min_seen_moving_s 1.5 they are not scored, SA 10/10. With
  // 1.4 s in view they are (SA 10/20); with min_seen_moving_s 0 the raster is not even read.
  hold_wall(4);  // map rows 2..4 = truth y 4..9
  seen_moving_ms_(cv::Rect(30, 10, 2, 5)) = 1400;
  write_seen();
  write_map();
  expect_sa(evaluate(root_ / "out", root_ / "sim", EvalParams{}), 10, 10, 10);
  EvalParams shorter;
  shorter.min_seen_moving_s = 1.4;
  EXPECT_DOUBLE_EQ(evaluate(root_ / "out", root_ / "sim", shorter).lifelong.sa, 0.5);
  fs::remove(root_ / "sim" / "ground_truth" / "truth_seen_moving_ms.png");
  try {
    evaluate(root_ / "out", root_ / "sim", EvalParams{});
    FAIL() << "a missing truth_seen_moving_ms.png must be an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truth_seen_moving_ms.png: missing"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("eval.min_seen_moving_s: 0"), std::string::npos) << e.what();
  }
  EvalParams frames_only;
  frames_only.min_seen_moving_s = 0.0;
  EXPECT_DOUBLE_EQ(evaluate(root_ / "out", root_ / "sim", frames_only).lifelong.sa, 0.5);
}

TEST_F(EvalFixture, MovingObjectCellsBesideStaticStructureAreNotScoredForDa) {
  // A pedestrian's footprint touching the wall's side (truth x 32..33, y 8..9, the wall at x 31):
  // the map cell x 16 that covers it ends FO. All four cells lie within tolerance (0.5 m) of the
  // wall: not scored. With a 0.2 m tolerance only x 32 (0.2 m from the wall) is; x 33 (0.4 m) is
  // scored, and it is FO.
  cv::Mat labels = cv::imread((root_ / "sim" / "ground_truth" / "truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  labels(cv::Rect(32, 8, 2, 2)) = 3;
  cv::imwrite((root_ / "sim" / "ground_truth" / "truth_labels.png").string(), labels);
  occupy(fused_, 16, 4);  // map x 16 = truth x 32..33, map y 4 = truth y 8..9
  states_.at<std::uint8_t>(4, 16) = 4;
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.lifelong.dynamic_near_static, 4U);
  EXPECT_EQ(r.lifelong.dynamic_cells, 16U);  // the other moving object's footprint
  EXPECT_EQ(r.lifelong.dynamic_fo, 0U);
  EvalParams tight;
  tight.tolerance_m = 0.2;
  const EvalResult t = evaluate(root_ / "out", root_ / "sim", tight);
  EXPECT_EQ(t.lifelong.dynamic_near_static, 2U);  // x 32 only (0.2 m from x 31)
  EXPECT_EQ(t.lifelong.dynamic_fo, 2U);           // x 33 (0.4 m away) is scored and FO
}

TEST_F(EvalFixture, FoMovingObjectCellsNoSensorSawEmptyAreCountedApart) {
  // The moving object's footprint (truth x 10..13, y 8..11 = map x 5..6, y 4..5) ends FO in map
  // cells (5, 4) and (6, 5): 8 truth cells. Without truth_seen_vacated_frames.png the split is
  // unknown. With it, the truth cells of map cell (5, 4) seen empty in 20 frames after the object
  // left and those of (6, 5) in 3: with min_seen_vacated_frames 9 the 4 of (6, 5) are counted
  // apart, with 2 none, with 21 all 8. DA counts all 8 either way.
  for (auto [x, y] : {std::pair{5, 4}, std::pair{6, 5}}) {
    occupy(fused_, x, y);
    states_.at<std::uint8_t>(y, x) = 4;
  }
  write_map();
  const EvalResult before = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_FALSE(before.lifelong.vacated_known);
  EXPECT_EQ(before.lifelong.dynamic_fo, 8U);
  EXPECT_EQ(before.lifelong.dynamic_fo_unseen, 0U);
  EXPECT_NE(to_json(before, EvalParams{}).find("\"dynamic_fo_unseen\": null"), std::string::npos);

  cv::Mat vacated(20, 50, CV_16U, cv::Scalar(0));
  vacated(cv::Rect(10, 8, 2, 2)) = 20;
  vacated(cv::Rect(12, 10, 2, 2)) = 3;
  cv::imwrite((root_ / "sim" / "ground_truth" / "truth_seen_vacated_frames.png").string(), vacated);
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_TRUE(r.lifelong.vacated_known);
  EXPECT_EQ(r.lifelong.dynamic_fo, 8U);
  EXPECT_EQ(r.lifelong.dynamic_fo_unseen, 4U);
  EXPECT_DOUBLE_EQ(r.lifelong.da, before.lifelong.da);
  EXPECT_NE(to_json(r, EvalParams{}).find("\"dynamic_fo_unseen\": 4,"), std::string::npos);
  EXPECT_NE(to_table(r, EvalParams{}).find("of the 8 moving-object cells FO, 4 were seen in fewer than 9"),
            std::string::npos)
      << to_table(r, EvalParams{});
  EvalParams low;
  low.min_seen_vacated_frames = 2;
  EXPECT_EQ(evaluate(root_ / "out", root_ / "sim", low).lifelong.dynamic_fo_unseen, 0U);
  EvalParams high;
  high.min_seen_vacated_frames = 21;
  EXPECT_EQ(evaluate(root_ / "out", root_ / "sim", high).lifelong.dynamic_fo_unseen, 8U);
}

TEST_F(EvalFixture, CellsTheMapLeftVacuousAreScoredAsMisses) {
  // A fused map that observed nothing: every cell a simulated sensor observed is still scored, so
  // the wall's and the raised obstacle's 30 surface cells are all missed (recall 0 %, not "nothing
  // to score"). Scoring only what the map observed would let a map that observes less score better.
  fused_ = masses(0.0F);
  for (std::size_t i = 0; i < fused_.size() / 4; ++i) {
    fused_[4 * i + 1] = 0.0F;
    fused_[4 * i + 3] = 1.0F;  // vacuous: never observed
  }
  states_ = cv::Mat(10, 25, CV_8U, cv::Scalar(0));  // U
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.region_cells, 1000U);
  EXPECT_EQ(r.fused_observed_cells, 0U);
  EXPECT_EQ(r.fused.surface_cells, 30U);
  EXPECT_EQ(r.fused.recalled, 0U);
  EXPECT_DOUBLE_EQ(r.fused.recall, 0.0);
  EXPECT_EQ(r.fused.unhit_surface_cells, 10U);
  EXPECT_EQ(r.lifelong.dynamic_cells, 16U);  // the pedestrian's footprint, none of it FO
  EXPECT_DOUBLE_EQ(r.lifelong.da, 1.0);
  const std::string json = to_json(r, EvalParams{});
  EXPECT_NE(json.find("\"region_cells\": 1000, \"fused_observed_cells\": 0,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"fused\": {\"recall\": 0.000000, \"precision\": null, \"unhit_recall\": 0.000000"),
            std::string::npos)
      << json;
  EXPECT_NE(to_table(r, EvalParams{}).find("the fused map observed 0 of them"), std::string::npos)
      << to_table(r, EvalParams{});
}

TEST_F(EvalFixture, CellsBeyondTheMapsRasterAreScoredAsVacuous) {
  // A map whose raster ends at truth x 39 (20 map columns): the raised obstacle (x 40..41) lies
  // beyond it. Its 10 surface cells are still scored, missed by every grid, and read as U.
  const output::RasterGeometry short_map{0.4, 1000.0, 2000.0, 20, 10};
  const fs::path map = root_ / "out" / "map";
  output::write_geometry_json(map / "geometry.json", short_map);
  std::vector<float> m(static_cast<std::size_t>(20 * 10) * 4);
  for (std::size_t i = 0; i < m.size() / 4; ++i) {
    m[4 * i + 1] = 0.5F;
    m[4 * i + 3] = 0.5F;
  }
  for (int iy = 2; iy <= 7; ++iy) {  // the wall (map x 15), occupied in every grid
    const std::size_t i = static_cast<std::size_t>(iy) * 20 + 15;
    m[4 * i + 1] = 0.0F;
    m[4 * i + 2] = 0.8F;
    m[4 * i + 3] = 0.2F;
  }
  const std::vector<std::size_t> shape{10, 20, 4};
  for (const char* f : {"fused.npy", "laser.npy", "stereo.npy"}) output::write_npy(map / f, std::span<const float>(m), shape);
  cv::imwrite((map / "lifelong.png").string(), cv::Mat(10, 20, CV_8U, cv::Scalar(1)));
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.region_cells, 1000U);
  EXPECT_EQ(r.fused_observed_cells, 800U);  // truth x 0..39
  EXPECT_EQ(r.fused.surface_cells, 30U);
  EXPECT_EQ(r.fused.recalled, 20U);  // the wall's
  EXPECT_EQ(r.fused.unhit_surface_cells, 10U);
  EXPECT_EQ(r.fused.unhit_recalled, 0U);
  EXPECT_EQ(r.lifelong.state_counts[0], 200U);  // the 200 cells beyond the raster read U
}

TEST_F(EvalFixture, CellsNoSensorObservedAreNotScored) {
  // Truth label 0 everywhere (no simulated sensor observed anything): even where the maps predict
  // occupied, nothing is scored, and nothing to score is not a score of 0 (nor a DA of 100 %):
  // null in the JSON, "-" in the table.
  cv::imwrite((root_ / "sim" / "ground_truth" / "truth_labels.png").string(), cv::Mat(20, 50, CV_8U, cv::Scalar(0)));
  hold_wall(7);
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.region_cells, 0U);
  EXPECT_EQ(r.fused.predicted, 0U);
  const std::string json = to_json(r, EvalParams{});
  EXPECT_NE(json.find("\"fused\": {\"recall\": null, \"precision\": null, \"unhit_recall\": null"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"sa\": null, \"da\": null, \"aa\": null"), std::string::npos) << json;
  const std::string table = to_table(r, EvalParams{});
  EXPECT_NE(table.find("life-long: SA - (0 of 0"), std::string::npos) << table;
  EXPECT_EQ(table.find("0.0%"), std::string::npos) << table;
}

TEST_F(EvalFixture, MissingOrMismatchedFilesAreNamed) {
  write_map();
  // The folders swapped: each error names the folder and says what it lacks.
  for (const auto& [out, truth, words] :
       {std::tuple{root_ / "out", root_ / "out", std::string(": no ground truth here")},
        std::tuple{root_ / "sim", root_ / "sim", std::string(": no map here (map/geometry.json)")}}) {
    try {
      evaluate(out, truth, EvalParams{});
      FAIL() << out << " " << truth;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(words), std::string::npos) << m;
      EXPECT_EQ(m.rfind(words.find("truth") != std::string::npos ? truth.string() : out.string(), 0), 0U) << m;
    }
  }
  fs::remove(root_ / "out" / "map" / "stereo.npy");
  try {
    evaluate(root_ / "out", root_ / "sim", EvalParams{});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("stereo.npy"), std::string::npos) << e.what();
  }
  std::vector<float> wrong(10 * 24 * 4, 0.0F);
  output::write_npy(root_ / "out" / "map" / "stereo.npy", std::span<const float>(wrong), {10, 24, 4});
  try {
    evaluate(root_ / "out", root_ / "sim", EvalParams{});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("shape"), std::string::npos) << e.what();
  }
}

TEST_F(EvalFixture, SpecificityComparesTheFusedGridWithBothSingleSensorGridsInEveryFrame) {
  const fs::path csv = root_ / "out" / "metrics.csv";
  EXPECT_FALSE(score_specificity(csv).present);  // no metrics.csv: nothing claimed
  // Columns as metrics.cpp writes them (others ignored); frame 7 has the stereo grid above fused.
  std::ofstream(csv) << "frame,seq,laser_specificity,stereo_specificity,fused_specificity,cells\n"
                        "0,0,0.50,0.51,0.52,10\n"
                        "7,9,0.60,0.63,0.62,10\n"
                        "8,10,0.70,0.60,0.75,10\n";
  const SpecificityScore s = score_specificity(csv);
  EXPECT_TRUE(s.present);
  EXPECT_EQ(s.frames, 3U);
  EXPECT_EQ(s.fused_above_both, 2U);
  EXPECT_NEAR(s.min_margin, -0.01, 1e-12);
  EXPECT_EQ(s.min_margin_frame, 7);
  // evaluate() reports it and the JSON carries it.
  write_map();
  const EvalResult r = evaluate(root_ / "out", root_ / "sim", EvalParams{});
  EXPECT_EQ(r.specificity.fused_above_both, 2U);
  EXPECT_NE(to_json(r, EvalParams{}).find("\"specificity\": {\"frames\": 3, \"fused_above_both\": 2"),
            std::string::npos);
  EXPECT_NE(to_table(r, EvalParams{}).find("in 2 of 3 frames"), std::string::npos) << to_table(r, EvalParams{});
  // A malformed row is named by file and line.
  std::ofstream(csv, std::ios::app) << "9,11,0.7,oops,0.8,10\n";
  try {
    (void)score_specificity(csv);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.csv:5"), std::string::npos) << e.what();
  }
}

TEST(EvalCompare, EachHeadlineFigureBesideTheBaselinesWithItsChange) {
  EvalResult base;
  base.fused.true_positive = 3;
  base.fused.false_positive = 1;
  base.fused.precision = 0.75;
  base.fused.surface_cells = 10;
  base.fused.recall = 0.5;
  base.lifelong.dynamic_cells = 100;
  base.lifelong.dynamic_fo = 13;
  base.lifelong.da = 0.87;
  EvalResult run = base;
  run.fused.true_positive = 9;
  run.fused.false_positive = 1;
  run.fused.precision = 0.9;
  run.fused.recall = 0.4;
  run.lifelong.dynamic_fo = 5;
  run.lifelong.da = 0.95;
  run.lifelong.static_cells = 20;  // the baseline scored no SA cell
  run.lifelong.sa = 0.5;
  EvalParams p;
  p.unhit_near_m = 15.0;
  const std::string t = compare_table(base, run, p);
  const auto line = [&t](const std::string& start) {
    const std::size_t at = t.find("\n" + start);
    return at == std::string::npos ? std::string("(no line '" + start + "')") : t.substr(at + 1, t.find('\n', at + 1) - at - 1);
  };
  EXPECT_THAT(line("fused precision"), MatchesRegex("fused precision +75\\.0% +90\\.0% +\\+15\\.0")) << t;
  EXPECT_THAT(line("fused false positives"), MatchesRegex("fused false positives +1 +1 +\\+0")) << t;
  EXPECT_THAT(line("fused recall "), MatchesRegex("fused recall +50\\.0% +40\\.0% +-10\\.0")) << t;
  EXPECT_THAT(line("moving-object cells FO"), MatchesRegex("moving-object cells FO +13 +5 +-8")) << t;
  EXPECT_THAT(line("DA"), MatchesRegex("DA +87\\.0% +95\\.0% +\\+8\\.0")) << t;
  // Nothing to score on one side: no change to give.
  EXPECT_THAT(line("SA (static"), MatchesRegex("SA \\(static cells held occupied, seen long enough\\) +- +50\\.0% +-")) << t;
  EXPECT_THAT(line("fused recall, unhit obstacles within 15 m"), MatchesRegex(".* +- +- +-")) << t;
  EXPECT_EQ(t.find("specificity"), std::string::npos) << "no metrics.csv on either side: no specificity line\n" << t;
  base.specificity = {true, 10, 10, 0.1, 3};
  run.specificity = {true, 10, 7, -0.1, 4};
  const std::string with = compare_table(base, run, p);
  EXPECT_THAT(with, HasSubstr("\nframes with fused specificity above both ")) << with;
  EXPECT_THAT(with.substr(with.find("\nframes with fused")), MatchesRegex("\nframes with fused specificity above both +10/10 +7/10 *\n(.|\n)*"))
      << with;
}

}  // namespace
}  // namespace evigrid::eval
