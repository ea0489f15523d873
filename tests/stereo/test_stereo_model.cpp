// Stereo model on rendered pairs of known geometry: ground line ↔ camera height and pitch, a box
// in the right cells, obstacles above the laser planes occupied in SG, flat road empty, and bad
// input skipped with a status. Images from tests/stereo/stereo_test_scene.hpp (exact ray casting).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "evigrid/ldmrs_geometry.hpp"
#include "evigrid/sensor_fusion.hpp"
#include "evigrid/stereo_disparity.hpp"
#include "evigrid/stereo_model.hpp"
#include "evigrid/stereo_processor.hpp"
#include "tests/stereo/stereo_test_scene.hpp"

namespace evigrid {
namespace {

using test::render_test_pair;
using test::TestBox;
using test::TestScene;

GridGeometry local_geometry() { return test::test_local_geometry(); }

StereoParams params_for(const StereoCamera& cam) {
  StereoParams p;
  p.camera = cam;
  return p;
}

struct SgRun {
  StereoFrameStats stats;
  EvidenceGrid sg;
  std::vector<float> c_total;
};

const std::vector<float>& proc_c_total(const SgRun& r) { return r.c_total; }

SgRun run(const TestScene& sc, bool bayer = true, StereoParams p = {}, bool use_given = false) {
  if (!use_given) p = params_for(sc.camera);
  StereoProcessor proc(p);
  SgRun r{{}, EvidenceGrid(local_geometry()), {}};
  r.stats = proc.process(render_test_pair(sc, bayer), r.sg);
  r.c_total.assign(proc.c_total().begin(), proc.c_total().end());
  return r;
}

double max_occ(const EvidenceGrid& sg) {
  const auto o = sg.occ();
  return *std::max_element(o.begin(), o.end());
}

double occ_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1) {
  return test::occ_sum_in(sg, x0, x1, y0, y1);
}

TEST(StereoGround, FittedLineGivesTrueCameraHeightAndPitch) {
  for (const double pitch : {0.0, 0.04}) {
    TestScene sc;
    sc.camera = test::test_camera(1280, 1.8, pitch);
    const SgRun r = run(sc);
    ASSERT_EQ(r.stats.status, StereoStatus::kOk);
    EXPECT_EQ(r.stats.ground.source, GroundSource::kFitted);
    EXPECT_NEAR(r.stats.ground.height_m, 1.8, 0.08) << "pitch " << pitch;
    EXPECT_NEAR(r.stats.ground.pitch_rad, pitch, 0.01) << "pitch " << pitch;
  }
}

TEST(StereoGround, FitFindsTheTrueMountingWhenTheNominalOneIsOff) {
  // The truth is 1.6 m / 0.03 rad; the configured nominal mounting is 1.9 m / 0: the fit must
  // follow the image, not the configuration.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.6, 0.03);
  StereoParams p = params_for(sc.camera);
  p.camera.nominal_height_m = 1.9;
  p.camera.nominal_pitch_rad = 0.0;
  const SgRun r = run(sc, true, p, true);
  ASSERT_EQ(r.stats.ground.source, GroundSource::kFitted);
  EXPECT_NEAR(r.stats.ground.height_m, 1.6, 0.08);
  EXPECT_NEAR(r.stats.ground.pitch_rad, 0.03, 0.01);
}

TEST(StereoGround, NoGroundFallsBackToTheNominalLine) {
  // Untextured road: no ground disparities, the nominal mounting line is used and reported.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.textured_ground = false;
  sc.boxes.push_back(TestBox{15.0, 16.0, -4.0, 4.0, 0.0, 3.0});
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_EQ(r.stats.ground.source, GroundSource::kNominal);
  EXPECT_DOUBLE_EQ(r.stats.ground.height_m, 1.8);
}

TEST(StereoGround, LineFromMountingRoundTrips) {
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  const GroundLine g = ground_line_from_mounting(cam, 1.7, 0.05);
  double h = 0, pitch = 0;
  ASSERT_TRUE(mounting_from_line(cam, g.slope, g.intercept, h, pitch));
  EXPECT_NEAR(h, 1.7, 1e-9);
  EXPECT_NEAR(pitch, 0.05, 1e-9);
  EXPECT_FALSE(mounting_from_line(cam, 0.0, 3.0, h, pitch));  // a vertical obstacle's line
}

TEST(StereoModel, DepthRangeIsWhereTheUDisparityCountsPixels) {
  // The U-disparity counts obstacle pixels with disparity in [udisp_min, udisp_max] (3..25 at the
  // shipped half resolution), below the matcher's num_disparities, and none deeper than max_range_m.
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  const double fb = cam.f_px * cam.baseline_m;
  StereoModelParams p;
  p.udisp_min_disparity = 3;
  p.udisp_max_disparity = 25;
  p.max_range_m = 40.0;
  DepthRange r = u_disparity_depth_range(cam, p);
  EXPECT_DOUBLE_EQ(r.near_m, fb / 25.0);
  EXPECT_DOUBLE_EQ(r.far_m, fb / 3.0) << "fb / 3 = " << fb / 3.0 << " m is nearer than max_range_m";
  EXPECT_DOUBLE_EQ(u_disparity_depth_range(cam, p, 32).near_m, fb / 25.0) << "the matcher reaches d 31";
  EXPECT_DOUBLE_EQ(u_disparity_depth_range(cam, p, 16).near_m, fb / 15.0) << "the matcher stops at d 15";
  p.max_range_m = 20.0;
  r = u_disparity_depth_range(cam, p);
  EXPECT_DOUBLE_EQ(r.far_m, 20.0);
  // The bins behind the range: bin 0 (infinite depth) never counts, the matcher's range caps the top.
  EXPECT_EQ(u_disparity_bins(p).lo, 3);
  EXPECT_EQ(u_disparity_bins(p).hi, 25);
  EXPECT_EQ(u_disparity_bins(p, 16).hi, 15);
  p.udisp_min_disparity = 0;
  EXPECT_EQ(u_disparity_bins(p).lo, 1);
}

TEST(StereoModel, BoxAt20mLandsInTheRightCells) {
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{20.0, 21.5, -1.0, 1.0, 0.0, 1.5});
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  const GridGeometry& g = r.sg.geometry();
  // Along the box's lateral extent, the cell of largest C_total, and the m(O)-weighted centre of
  // each row, are within 2 cells of the front face (x = 20 m). (m(O) saturates at the camera
  // confidence over the Gaussian's width, so the accumulation locates the peak.)
  const int ix_face = g.cell_of(20.0, 0.0)->ix;
  const auto c = proc_c_total(r);
  int rows_checked = 0;
  for (double y = -0.8; y <= 0.8; y += 0.4) {
    const int iy = g.cell_of(0.0, y)->iy;
    int best_ix = -1;
    float best = 0.0F;
    double wsum = 0, wx = 0;
    for (int ix = 0; ix < g.width; ++ix) {
      const std::size_t i = g.index(CellIndex{ix, iy});
      if (c[i] > best) {
        best = c[i];
        best_ix = ix;
      }
      wsum += r.sg.occ()[i];
      wx += r.sg.occ()[i] * ix;
    }
    ASSERT_GT(r.sg.occ()[g.index(CellIndex{best_ix, iy})], 0.5F) << "y " << y;
    EXPECT_LE(std::abs(best_ix - ix_face), 2) << "y " << y;
    EXPECT_LE(std::abs(wx / wsum - ix_face), 2.0) << "y " << y;
    ++rows_checked;
  }
  EXPECT_EQ(rows_checked, 5);
  // Nothing occupied away from the box (beyond the Gaussian window around it).
  EXPECT_LT(occ_in(r.sg, -10, 15, -25, 25), 0.05);
  EXPECT_LT(occ_in(r.sg, 15, 30, 3.5, 25) + occ_in(r.sg, 15, 30, -25, -3.5), 0.05);
}

TEST(StereoModel, BoxAtTheSideLandsAtItsLateralOffset) {
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{10.0, 11.0, 2.0, 3.0, 0.0, 1.2});  // 2–3 m to the right
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_GT(occ_in(r.sg, 9.0, 11.5, 1.6, 3.4), 1.0);
  EXPECT_LT(occ_in(r.sg, 5.0, 15.0, -25.0, 1.0), 0.05);  // not on the left, not in the middle
}

TEST(StereoModel, RaisedGateArmAboveTheLaserPlanesIsOccupied) {
  // A barrier arm across the road 8 m ahead, 2.0–2.3 m above the road: the LD-MRS planes (the
  // scanner 1.38 m below the camera, pitched 4.4° up) pass under it at that range.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{8.0, 8.3, -3.0, 3.0, 2.0, 2.3});
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_GT(occ_in(r.sg, 7.0, 9.5, -2.5, 2.5), 2.0);
  EXPECT_GT(max_occ(r.sg), 0.5);
}

TEST(StereoModel, OpenDoorAboveTheLaserPlanesIsOccupied) {
  // A van's open door: a thin panel 12 m ahead, 2–3 m to the right, 1.9–2.7 m above the road.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{12.0, 12.05, 2.0, 3.0, 1.9, 2.7});
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_GT(occ_in(r.sg, 10.5, 13.5, 1.6, 3.4), 0.5);
  // Nothing beyond the Gaussian window (±2 cells) around the door's edge at y = 2 m.
  EXPECT_LT(occ_in(r.sg, 5.0, 30.0, -25.0, 0.6), 0.05);
}

TEST(StereoModel, FlatEmptyRoadGivesNoOccupiedCell) {
  for (const double pitch : {0.0, 0.04}) {
    TestScene sc;
    sc.camera = test::test_camera(1280, 1.8, pitch);
    const SgRun r = run(sc);
    ASSERT_EQ(r.stats.status, StereoStatus::kOk);
    EXPECT_EQ(r.stats.occupied_cells, 0) << "pitch " << pitch;
    EXPECT_EQ(max_occ(r.sg), 0.0F);
    EXPECT_GT(r.stats.valid_disparities, 10000);  // the road was matched, not ignored
  }
}

TEST(StereoModel, OverheadStructureAboveMaxHeightIsIgnored) {
  // A bridge deck 4.5–5 m above the road is above max_height_m (3.5 m): no evidence.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{12.0, 14.0, -6.0, 6.0, 4.5, 5.0});
  const SgRun r = run(sc);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_EQ(r.stats.occupied_cells, 0);
}

TEST(StereoModel, MassesFollowTheSeedsActivation) {
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{10.0, 11.0, -1.0, 1.0, 0.0, 1.5});
  StereoParams p = params_for(sc.camera);
  StereoProcessor proc(p);
  EvidenceGrid sg(local_geometry());
  ASSERT_EQ(proc.process(render_test_pair(sc), sg).status, StereoStatus::kOk);
  const auto c = proc.c_total();
  for (std::size_t i = 0; i < sg.cells(); ++i) {
    const Bba m = sg.at(i);
    EXPECT_EQ(m.free, 0.0F);
    EXPECT_EQ(m.empty, 0.0F);
    EXPECT_NEAR(m.occ, 0.7 * std::tanh(0.3 * c[i]), 1e-6);
    EXPECT_NEAR(m.occ + m.omega, 1.0F, 1e-6);
    EXPECT_LT(m.occ, 0.7F + 1e-6F);  // never above the camera confidence
  }
}

// --- bad input --------------------------------------------------------------------------------

TEST(StereoBadInput, WrongImageSizeIsSkippedWithAStatus) {
  TestScene sc;
  sc.camera = test::test_camera(640, 1.8, 0.0);
  StereoPair pair = render_test_pair(sc, true);
  StereoProcessor proc(params_for(test::test_camera(1280, 1.8, 0.0)));
  EvidenceGrid sg(local_geometry());
  sg.set(std::size_t{0}, Bba{0.0F, 0.0F, 0.5F, 0.5F});
  const StereoFrameStats st = proc.process(pair, sg);
  EXPECT_EQ(st.status, StereoStatus::kWrongImageSize);
  EXPECT_EQ(max_occ(sg), 0.0F);  // SG left vacuous
  EXPECT_EQ(to_string(st.status), "wrong image size");
}

TEST(StereoBadInput, EmptyAndWrongTypeImagesAreSkipped) {
  StereoProcessor proc(params_for(test::test_camera(1280, 1.8, 0.0)));
  EvidenceGrid sg(local_geometry());
  StereoPair pair;
  EXPECT_EQ(proc.process(pair, sg).status, StereoStatus::kEmptyImage);
  pair.left = cv::Mat(960, 1280, CV_16UC1, cv::Scalar(0));
  pair.right = pair.left.clone();
  EXPECT_EQ(proc.process(pair, sg).status, StereoStatus::kWrongPixelType);
}

TEST(StereoBadInput, FrameWithoutTextureIsSkipped) {
  StereoProcessor proc(params_for(test::test_camera(1280, 1.8, 0.0)));
  EvidenceGrid sg(local_geometry());
  StereoPair pair;
  pair.format = PixelFormat::kBayerGB8;
  pair.left = cv::Mat(960, 1280, CV_8UC1, cv::Scalar(128));
  pair.right = pair.left.clone();
  EXPECT_EQ(proc.process(pair, sg).status, StereoStatus::kNoTexture);
  EXPECT_EQ(max_occ(sg), 0.0F);
}

TEST(StereoBadInput, AllInvalidDisparityIsSkipped) {
  // Texture only in the left border strip that block matching cannot match (x < numDisparities):
  // the image passes the texture check, every disparity is invalid.
  StereoProcessor proc(params_for(test::test_camera(1280, 1.8, 0.0)));
  EvidenceGrid sg(local_geometry());
  StereoPair pair;
  pair.format = PixelFormat::kMono8;
  pair.left = cv::Mat(960, 1280, CV_8UC1, cv::Scalar(128));
  cv::Mat strip = pair.left(cv::Rect(0, 0, 40, 960));
  cv::randu(strip, 0, 255);
  pair.right = pair.left.clone();
  const StereoFrameStats st = proc.process(pair, sg);
  EXPECT_EQ(st.status, StereoStatus::kNoValidDisparity);
  EXPECT_EQ(max_occ(sg), 0.0F);
}

TEST(StereoBadInput, AllInvalidDisparityImageFeedsNothingToTheModel) {
  // The model steps alone on an all-invalid disparity (OpenCV's −16) and on d = 0 (infinity):
  // no V-disparity count, the nominal ground, no obstacle pixel, no U-disparity cell.
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  for (const std::int16_t raw : {std::int16_t{-16}, std::int16_t{0}}) {
    cv::Mat disp(cam.height, cam.width, CV_16SC1, cv::Scalar(raw));
    cv::Mat vdisp;
    EXPECT_EQ(compute_v_disparity(disp, 32, vdisp), 0);
    EXPECT_EQ(cv::countNonZero(vdisp), 0);
    StereoModelParams mp;
    const GroundLine g = fit_ground_line(vdisp, cam, test::test_camera(1280, 1.8, 0.0), mp, 0, cam.height);
    EXPECT_EQ(g.source, GroundSource::kNominal);
    cv::Mat gm, om, uc, us;
    EXPECT_EQ(classify_and_u_disparity(disp, g, mp, 32, 0, cam.height, gm, om, uc, us), 0);
    EXPECT_EQ(cv::countNonZero(uc), 0);
    EXPECT_EQ(cv::countNonZero(gm), 0);
  }
}


TEST(StereoDebug, ImagesShowTheSeedsFigure3Parts) {
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{10.0, 11.0, -1.0, 1.0, 0.0, 1.5});
  StereoProcessor proc(params_for(sc.camera));
  EvidenceGrid sg(local_geometry());
  ASSERT_EQ(proc.process(render_test_pair(sc), sg).status, StereoStatus::kOk);
  const StereoDebugImages im = proc.debug_images();
  EXPECT_EQ(im.left.size(), cv::Size(640, 480));
  EXPECT_EQ(im.disparity.size(), cv::Size(640, 480));
  EXPECT_EQ(im.v_disparity.rows, 480);
  EXPECT_EQ(im.u_disparity.cols, 640);
  EXPECT_EQ(im.figure.cols, 640 + im.v_disparity.cols);
  EXPECT_EQ(im.figure.rows, 3 * 480 + im.u_disparity.rows);
  // The ground and obstacle images are disjoint parts of the disparity image; both non-empty.
  cv::Mat g, o;
  cv::cvtColor(im.ground, g, cv::COLOR_BGR2GRAY);
  cv::cvtColor(im.obstacles, o, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(g), 10000);
  EXPECT_GT(cv::countNonZero(o), 1000);
  EXPECT_EQ(cv::countNonZero((g > 0) & (o > 0)), 0);
  // The box (10 m ahead, 0.3–1.8 m below the camera: rows ≈ 261–334, columns ≈ 272–371 at half
  // resolution) is obstacle; the road below it is not.
  EXPECT_GT(cv::countNonZero(o(cv::Rect(300, 270, 40, 50))), 1000);
  EXPECT_LT(cv::countNonZero(o(cv::Rect(300, 345, 40, 20))), 50);
  // The fitted ground line is drawn in red on the V-disparity image.
  cv::Mat red;
  cv::inRange(im.v_disparity, cv::Scalar(0, 0, 250), cv::Scalar(0, 0, 255), red);
  EXPECT_GT(cv::countNonZero(red), 100);
}

// --- the laser band and the hidden plane (sensor_fusion.hpp) ----------------------------------

// The RobotCar-like LD-MRS of these scenes: 1.38 m below the camera, pitched 4.4° up.
Pose3 test_scanner() {
  Pose3 t = Pose3::Identity();
  t.translation() = Eigen::Vector3d(0.0, 0.0, 1.38);  // z down
  t.linear() = Eigen::AngleAxisd(4.4 * kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();  // nose up
  return t;
}

TEST(LaserBand, LinesOfTheLowestAndHighestPlanesAboveTheGround) {
  const StereoCamera cam = test::test_camera(1280, 1.8, 0.0);
  const LaserBand b = laser_band_from_mounting(test_scanner(), 0x0F, cam, 0.4 * kDegToRad);
  ASSERT_TRUE(b.enabled);
  // Planes at −1.6° … +1.6° about the scanner's 4.4° pitch: 2.8° and 6.0° above the horizon, from
  // 1.8 − 1.38 = 0.42 m above the road.
  EXPECT_NEAR(b.low_m, 0.42, 1e-9);
  EXPECT_NEAR(b.low_slope, std::tan(2.8 * kDegToRad), 1e-9);
  EXPECT_NEAR(b.high_m, 0.42, 1e-9);
  EXPECT_NEAR(b.high_slope, std::tan(6.0 * kDegToRad), 1e-9);
  EXPECT_TRUE(b.contains(1.0, 10.0));    // 0.91 … 1.47 m at 10 m
  EXPECT_FALSE(b.contains(0.8, 10.0));   // a car's bonnet under the planes
  EXPECT_FALSE(b.contains(2.0, 10.0));   // a raised barrier over them
  // One layer (the lowest): −1.6° … −0.8° about the pitch.
  const LaserBand one = laser_band_from_mounting(test_scanner(), 0x01, cam, 0.4 * kDegToRad);
  EXPECT_NEAR(one.high_slope, std::tan(3.6 * kDegToRad), 1e-9);
  // The vehicle frame is the camera's: a camera pitched down 0.05 rad pitches the scanner down with
  // it, and its lowest plane (2.8° in the camera frame) is then sin(2.8° − 0.05)/cos(2.8°) per metre
  // of forward distance above the road: nearly level.
  const LaserBand pitched = laser_band_from_mounting(test_scanner(), 0x0F, test::test_camera(1280, 1.8, 0.05),
                                                     0.4 * kDegToRad);
  EXPECT_NEAR(pitched.low_slope, std::sin(2.8 * kDegToRad - 0.05) / std::cos(2.8 * kDegToRad), 1e-9);
  EXPECT_FALSE(laser_band_from_mounting(test_scanner(), 0x00, cam, 0.0).enabled);
}

struct HiddenRun {
  EvidenceGrid sg{local_geometry()};
  std::vector<float> hidden;
};

HiddenRun run_hidden(const TestScene& sc, bool band, bool below_band = true) {
  StereoParams p = params_for(sc.camera);
  p.model.hidden_below_band = below_band;
  if (band) p.model.laser_band = laser_band_from_mounting(test_scanner(), 0x0F, sc.camera, 0.4 * kDegToRad);
  StereoProcessor proc(p);
  HiddenRun r;
  EXPECT_EQ(proc.process(render_test_pair(sc), r.sg).status, StereoStatus::kOk);
  r.hidden.assign(proc.hidden().begin(), proc.hidden().end());
  return r;
}

TEST(StereoHidden, OpenDoorAboveThePlanesIsHiddenABoxInThemIsNot) {
  TestScene door;
  door.camera = test::test_camera(1280, 1.8, 0.0);
  door.boxes.push_back(TestBox{12.0, 12.05, 2.0, 3.0, 1.9, 2.7});
  TestScene box;
  box.camera = door.camera;
  box.boxes.push_back(TestBox{10.0, 11.0, -1.0, 1.0, 0.0, 1.5});
  const GridGeometry g = local_geometry();
  const auto sum_in = [&](const HiddenRun& r, bool hidden_only) {
    double occ = 0.0, hid = 0.0;
    for (std::size_t i = 0; i < r.sg.cells(); ++i) {
      occ += r.sg.at(i).occ;
      hid += std::max(r.hidden[i], 0.0F);
      if (r.hidden[i] > 0.0F) {
        EXPECT_FLOAT_EQ(r.hidden[i], r.sg.at(i).occ) << "hidden is the cell's m(O)";
      }
    }
    return hidden_only ? hid : occ;
  };
  const HiddenRun d = run_hidden(door, true);
  EXPECT_GT(sum_in(d, false), 0.5);
  EXPECT_GT(sum_in(d, true), 0.9 * sum_in(d, false)) << "the door's evidence is hidden from the laser";
  const HiddenRun b = run_hidden(box, true);
  EXPECT_GT(sum_in(b, false), 1.0);
  EXPECT_LT(sum_in(b, true), 0.1 * sum_in(b, false)) << "the box is in the planes: the laser sees it";
  // Without a band nothing is hidden, and the SG itself does not change.
  const HiddenRun d0 = run_hidden(door, false);
  EXPECT_EQ(sum_in(d0, true), 0.0);
  for (std::size_t i = 0; i < d.sg.cells(); ++i) ASSERT_EQ(d.sg.at(i), d0.sg.at(i));
  // Out of the camera's view (behind it, beside it, nearer than the U-disparity range): marked so.
  const auto at = [&](double x, double y) { return d.hidden[g.index(*g.cell_of(x, y))]; };
  EXPECT_EQ(at(-5.0, 0.0), kOutOfStereoView);
  EXPECT_EQ(at(2.0, 0.0), kOutOfStereoView);
  EXPECT_EQ(at(10.0, 20.0), kOutOfStereoView);
  EXPECT_EQ(at(15.0, -2.0), 0.0F);  // in view, nothing there
}

TEST(StereoHidden, ALowObstacleUnderTheRisingPlanesIsHiddenUnlessTurnedOff) {
  // At 20 m the lowest plane is 0.42 + 20·tan 2.8° ≈ 1.40 m above the road: a 0.8 m box there is
  // under every plane. Hidden by default; with hidden_below_band off it counts as seen by the laser.
  TestScene low;
  low.camera = test::test_camera(1280, 1.8, 0.0);
  low.boxes.push_back(TestBox{20.0, 21.0, -1.5, 1.5, 0.0, 0.8});
  const auto sums = [](const HiddenRun& r) {
    double occ = 0.0, hid = 0.0;
    for (std::size_t i = 0; i < r.sg.cells(); ++i) {
      occ += r.sg.at(i).occ;
      hid += std::max(r.hidden[i], 0.0F);
    }
    return std::pair{occ, hid};
  };
  const auto [occ_on, hid_on] = sums(run_hidden(low, true, true));
  const auto [occ_off, hid_off] = sums(run_hidden(low, true, false));
  EXPECT_GT(occ_on, 0.5);
  EXPECT_DOUBLE_EQ(occ_on, occ_off) << "the switch changes the hidden plane only";
  EXPECT_GT(hid_on, 0.9 * occ_on);
  EXPECT_LT(hid_off, 0.1 * occ_off);
}

// --- camera free space (stereo.model.free_space) ---------------------------------------------

SgRun run_free(const TestScene& sc, bool free_space) {
  StereoParams p = params_for(sc.camera);
  p.model.free_space = free_space;
  return run(sc, true, p, true);
}

/// Mean and largest m(F) over the cells whose centres lie in the box (vehicle frame).
double mean_free_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1) {
  double sum = 0.0;
  int n = 0;
  test::for_cells_in(sg, x0, x1, y0, y1, [&](const Bba& m) {
    sum += m.free;
    ++n;
  });
  return n > 0 ? sum / n : -1.0;
}

double max_free_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1) {
  double best = 0.0;
  test::for_cells_in(sg, x0, x1, y0, y1, [&](const Bba& m) { best = std::max<double>(best, m.free); });
  return best;
}

void expect_normalised(const EvidenceGrid& sg) {
  for (std::size_t i = 0; i < sg.cells(); ++i) {
    const Bba m = sg.at(i);
    ASSERT_NEAR(m.empty + m.free + m.occ + m.omega, 1.0, 1e-5) << "cell " << i;
    ASSERT_GE(m.free, 0.0F);
    ASSERT_GE(m.omega, 0.0F);
  }
}

TEST(StereoFreeSpace, TheRoadInFrontOfAWallIsFreeWhatLiesBehindItIsNot) {
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{20.0, 20.5, -6.0, 6.0, 0.0, 3.4});
  const SgRun seed = run_free(sc, false);
  const SgRun r = run_free(sc, true);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  // The seed's model gives no free evidence anywhere.
  EXPECT_EQ(max_free_in(seed.sg, -10, 50, -25, 25), 0.0);
  // Seen through at every obstacle height: m(F) = free_confidence (0.7), up to the wall's own
  // occupied evidence near it.
  EXPECT_GT(mean_free_in(r.sg, 7.0, 16.0, -1.0, 1.0), 0.65);
  // No ray passes the wall: nothing behind it is freed.
  EXPECT_EQ(max_free_in(r.sg, 21.5, 50.0, -5.0, 5.0), 0.0);
  // The wall stays occupied: the column's obstacle bin frees nothing there.
  EXPECT_GT(occ_in(r.sg, 19.0, 22.0, -3.0, 3.0), 0.9 * occ_in(seed.sg, 19.0, 22.0, -3.0, 3.0));
  EXPECT_GT(max_occ(r.sg), 0.5);
  expect_normalised(r.sg);
}

TEST(StereoFreeSpace, BehindACarOnlyTheHeightsAboveItsRoofAreVouchedFor) {
  // A car 10–12 m ahead, 1.5 m tall, in front of a wall at 25 m. Between them the lowest ray
  // that passes is the one grazing the car's far roof edge (x = 12 m, 1.5 m): from the camera at
  // 1.8 m it is 1.8 − 0.3·x/12 m above the road at x, 1.43 m at 15 m and 1.28 m at 21 m, so the
  // share of the obstacle heights [0.25, 3.5] m seen empty there is 0.64–0.68: m(F) ≈ 0.45–0.48.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{10.0, 12.0, -1.0, 1.0, 0.0, 1.5});
  sc.boxes.push_back(TestBox{25.0, 25.5, -8.0, 8.0, 0.0, 3.4});
  const SgRun r = run_free(sc, true);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  const double in_front = mean_free_in(r.sg, 6.0, 8.5, -0.6, 0.6);
  const double behind = mean_free_in(r.sg, 15.0, 21.0, -0.4, 0.4);
  EXPECT_GT(in_front, 0.65);
  EXPECT_GT(behind, 0.42);  // measured 0.465
  EXPECT_LT(behind, 0.52);
  // Beside the car the road is seen through again.
  EXPECT_GT(mean_free_in(r.sg, 15.0, 21.0, 2.0, 3.0), 0.65);
  // The car keeps its occupied evidence.
  EXPECT_GT(occ_in(r.sg, 9.5, 12.5, -1.0, 1.0), 1.0);
  expect_normalised(r.sg);
}

/// stereo_free_space() by its definition, the slow way: every sample of every column counts the
/// rows whose ray passes there within the obstacle heights, and those of them whose pixel lies
/// beyond by the margin.
std::vector<float> free_space_by_definition(const cv::Mat& disparity16, const GroundLine& ground, const cv::Mat& ucount,
                                            const ScaledCamera& cam, const StereoModelParams& p, const GridGeometry& g) {
  std::vector<float> out(g.cells(), 0.0F);
  const double fb = cam.f_px * cam.baseline_m;
  const double near_m = fb / p.udisp_max_disparity;
  const double far_m = std::min(fb / p.udisp_min_disparity, p.max_range_m);
  const double step = 0.5 * g.resolution_m;
  const double k_top = 1.0 - p.max_height_m / ground.height_m;
  const double k_bottom = 1.0 - p.min_height_m / ground.height_m;
  for (int u = 0; u < disparity16.cols; ++u) {
    for (int k = 0; near_m + k * step <= far_m; ++k) {
      const double z = near_m + k * step;
      const double d = fb / z;
      const int bin = static_cast<int>(d + 0.5);
      if (bin < ucount.rows && ucount.at<std::int32_t>(bin, u) >= p.udisp_min_count) continue;
      int measured = 0, crossed = 0;
      for (int v = 0; v < disparity16.rows; ++v) {
        const std::int16_t raw = disparity16.at<std::int16_t>(v, u);
        const double dg = ground.disparity_at(v);
        if (!disparity_valid(raw) || !(dg >= d * k_top) || !(dg <= d * k_bottom)) continue;
        ++measured;
        crossed += static_cast<double>(raw) / kDisparityScale <= d - p.free_margin_px ? 1 : 0;
      }
      if (crossed < p.free_min_rays) continue;
      const auto c = g.cell_of(z, (u - cam.cx_px) / cam.f_px * z);
      if (!c) continue;
      float& m = out[g.index(*c)];
      m = std::max(m, static_cast<float>(p.free_confidence * crossed / measured));
    }
  }
  return out;
}

TEST(StereoFreeSpace, OccupiedAndFreeEvidenceCombineByDempsterAndTheHiddenPlaneHoldsTheResult) {
  // Three cells: occupied only, free only, both; all their evidence out of the laser band.
  StereoModelParams p;
  p.laser_band.enabled = true;
  EvidenceGrid sg(GridGeometry{1.0, 0.0, 0.0, 3, 1, Frame::kVehicle});
  const std::vector<float> c_total{5.0F, 0.0F, 5.0F};
  const std::vector<float> c_band(3, 0.0F);
  const std::vector<float> free_mass{0.0F, 0.6F, 0.6F};
  std::vector<float> hidden(3, -1.0F);
  fill_stereo_grid(c_total, p, sg, c_band, hidden, free_mass);
  const float o = static_cast<float>(p.confidence * std::tanh(p.alpha_a * 5.0));
  EXPECT_FLOAT_EQ(sg.at(std::size_t{0}).occ, o);
  EXPECT_FLOAT_EQ(sg.at(std::size_t{1}).free, 0.6F);
  EXPECT_FLOAT_EQ(sg.at(std::size_t{1}).omega, 0.4F);
  const float k = o * 0.6F;  // the conflict, normalised away
  EXPECT_NEAR(sg.at(std::size_t{2}).occ, o * 0.4F / (1.0F - k), 1e-6F);
  EXPECT_NEAR(sg.at(std::size_t{2}).free, 0.6F * (1.0F - o) / (1.0F - k), 1e-6F);
  expect_normalised(sg);
  // The hidden plane is the cell's occupied mass after the camera's own free evidence.
  EXPECT_FLOAT_EQ(hidden[0], sg.at(std::size_t{0}).occ);
  EXPECT_EQ(hidden[1], 0.0F);
  EXPECT_FLOAT_EQ(hidden[2], sg.at(std::size_t{2}).occ);
}

TEST(StereoHidden, TheShareOfEvidenceInTheBandAHiddenCellMayHoldIsTheConfiguredOne) {
  // Four cells of 10 pixels, 0, 1, 3 and 6 of them in the laser band. A cell is hidden (the laser
  // cannot see what the camera saw there) when at most hidden_max_in_band_frac of its evidence
  // is in the band.
  StereoModelParams p;
  p.laser_band.enabled = true;
  const std::vector<float> c_total(4, 10.0F);
  const std::vector<float> c_band{0.0F, 1.0F, 3.0F, 6.0F};
  const auto hidden_cells = [&](double frac) {
    p.hidden_max_in_band_frac = frac;
    EvidenceGrid sg(GridGeometry{1.0, 0.0, 0.0, 4, 1, Frame::kVehicle});
    std::vector<float> hidden(4, -1.0F);
    fill_stereo_grid(c_total, p, sg, c_band, hidden);
    std::vector<bool> out;
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_TRUE(hidden[i] == 0.0F || hidden[i] == sg.at(i).occ) << i;
      out.push_back(hidden[i] > 0.0F);
    }
    return out;
  };
  EXPECT_EQ(hidden_cells(0.0), (std::vector<bool>{true, false, false, false}));
  EXPECT_EQ(hidden_cells(0.2), (std::vector<bool>{true, true, false, false}));  // the default
  EXPECT_EQ(hidden_cells(0.5), (std::vector<bool>{true, true, true, false}));
  EXPECT_EQ(hidden_cells(1.0), (std::vector<bool>{true, true, true, true}));
}

TEST(StereoFreeSpace, TheFastCountEqualsTheDefinition) {
  // The difference-array count (O(pixels + samples) per frame) against the direct count.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{10.0, 12.0, -1.0, 1.0, 0.0, 1.5});
  sc.boxes.push_back(TestBox{12.0, 12.05, 2.0, 3.0, 1.9, 2.7});
  sc.boxes.push_back(TestBox{25.0, 25.5, -8.0, 8.0, 0.0, 3.4});
  StereoParams p = params_for(sc.camera);
  p.model.free_space = true;
  StereoProcessor proc(p);
  const StereoPair pair = render_test_pair(sc, true);
  ASSERT_EQ(proc.prepare(pair.left, pair.right, pair.format), StereoStatus::kOk);
  ASSERT_EQ(proc.compute_disparity(), StereoStatus::kOk);
  const GroundLine ground = proc.estimate_ground();
  proc.detect_obstacles();
  const GridGeometry g = local_geometry();
  std::vector<float> fast(g.cells());
  cv::Mat scratch;
  const cv::Mat& disp = proc.disparity16();
  const int freed = stereo_free_space(disp, ground, proc.u_count(), proc.processing_camera(), Pose3::Identity(), p.model,
                                      g, 0, disp.rows, scratch, fast);
  const std::vector<float> slow = free_space_by_definition(disp, ground, proc.u_count(), proc.processing_camera(), p.model, g);
  EXPECT_GT(freed, 500);
  int differ = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < fast.size(); ++i) {
    differ += std::abs(fast[i] - slow[i]) > 1e-6F ? 1 : 0;  // float rounding of conf·share aside
    worst = std::max(worst, static_cast<double>(std::abs(fast[i] - slow[i])));
  }
  // Equal but for samples exactly on an interval's end (rounding of z = f·b/D); measured: none.
  EXPECT_LE(differ, freed / 200) << "worst " << worst;
  EXPECT_LT(worst, 0.05);
}

TEST(StereoFreeSpace, RaysUnderAnOpenDoorDoNotClearIt) {
  // The van door of OpenDoorAboveTheLaserPlanesIsOccupied: the rows under it see the road beyond,
  // but its own rows are not crossed and its bin holds obstacle pixels, so it stays occupied.
  TestScene sc;
  sc.camera = test::test_camera(1280, 1.8, 0.0);
  sc.boxes.push_back(TestBox{12.0, 12.05, 2.0, 3.0, 1.9, 2.7});
  const SgRun seed = run_free(sc, false);
  const SgRun r = run_free(sc, true);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  const double door = occ_in(r.sg, 10.5, 13.5, 1.6, 3.4);
  EXPECT_GT(door, 0.5);
  // The Gaussian's cells beside the door are partly freed (measured: 70 % of the seed's sum left),
  // the door's own cell not.
  EXPECT_GT(door, 0.6 * occ_in(seed.sg, 10.5, 13.5, 1.6, 3.4));
  EXPECT_GE(max_occ(r.sg), 0.95 * max_occ(seed.sg));
  // The road beside the door is freed.
  EXPECT_GT(mean_free_in(r.sg, 7.0, 11.0, -1.0, 1.0), 0.6);
  expect_normalised(r.sg);
}

// --- see-through and peak spread (stereo.model.see_through_slices, peak_spread) ---------------

/// The model's steps on a hand-made disparity image (half-resolution XB3 camera, nominal ground).
struct SlicedRun {
  EvidenceGrid sg{local_geometry()};
  std::vector<float> c_total, share;
};

SlicedRun run_model_on(const cv::Mat& disp, const ScaledCamera& cam, const GroundLine& ground,
                       const StereoModelParams& mp) {
  SlicedRun r;
  const GridGeometry g = local_geometry();
  const int nd = 32;
  const auto slices = static_cast<std::size_t>(std::max(mp.see_through_slices, 0));
  cv::Mat gm, om, uc, us, ub;
  std::vector<std::int32_t> uslice(static_cast<std::size_t>(nd) * static_cast<std::size_t>(cam.width) * slices);
  classify_and_u_disparity(disp, ground, mp, nd, 0, disp.rows, gm, om, uc, us, &ub, cam.f_px * cam.baseline_m, uslice);
  r.c_total.assign(g.cells(), 0.0F);
  std::vector<float> c_band(g.cells(), 0.0F), c_slice(slices * g.cells()), hidden(g.cells());
  project_u_disparity(uc, us, cam, Pose3::Identity(), mp, g, r.c_total, &ub, c_band, uslice, c_slice);
  if (slices > 0) {
    r.share.assign(slices * g.cells(), 0.0F);
    std::vector<std::int32_t> columns;
    stereo_see_through(disp, ground, cam, Pose3::Identity(), mp, g, 0, disp.rows, columns, r.share);
    discount_seen_through(c_slice, r.share, mp, r.c_total, c_band);
  }
  fill_stereo_grid(r.c_total, mp, r.sg, c_band, hidden);
  return r;
}

/// A textured wall 20.2 m ahead (the middle of a grid cell; columns ±60 px about the centre,
/// obstacle heights 0.3–3.4 m) with, in its middle 41 columns, every third row of 0.5–3.0 m
/// matched 3 m too near (17.2 m): the depth error's tail a facade leaves in front of itself.
cv::Mat wall_with_smear(const ScaledCamera& cam, const GroundLine& ground, bool smear) {
  cv::Mat disp(cam.height, cam.width, CV_16SC1, cv::Scalar(-16));
  const double fb = cam.f_px * cam.baseline_m;
  const double d_wall = fb / 20.2, d_smear = fb / 17.2;
  const double h = ground.height_m;
  const int uc = static_cast<int>(cam.cx_px);
  for (int v = 0; v < cam.height; ++v) {
    const double height = h * (d_wall - ground.disparity_at(v)) / d_wall;
    if (height < 0.3 || height > 3.4) continue;
    for (int u = uc - 60; u <= uc + 60; ++u) {
      const bool ghost = smear && std::abs(u - uc) <= 20 && v % 3 == 0 && height >= 0.5 && height <= 3.0;
      disp.at<std::int16_t>(v, u) = static_cast<std::int16_t>(std::lround((ghost ? d_smear : d_wall) * 16.0));
    }
  }
  return disp;
}

TEST(StereoSeeThrough, AGhostInFrontOfAWallIsSeenThroughTheWallIsNot) {
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  const GroundLine ground = ground_line_from_mounting(cam, 1.8, 0.0);
  StereoModelParams mp;
  const SlicedRun seed = run_model_on(wall_with_smear(cam, ground, true), cam, ground, mp);
  mp.see_through_slices = 7;
  const SlicedRun r = run_model_on(wall_with_smear(cam, ground, true), cam, ground, mp);
  const auto max_occ_in = [](const EvidenceGrid& sg, double x0, double x1) {
    double best = 0.0;
    test::for_cells_in(sg, x0, x1, -1.0, 1.0, [&](const Bba& m) { best = std::max<double>(best, m.occ); });
    return best;
  };
  // The seed's model takes the ghost for an obstacle at 17.2 m.
  EXPECT_GT(max_occ_in(seed.sg, 16.4, 18.0), 0.5);
  // Two of every three rows at the ghost's heights pass through it to the wall: its m(O) keeps
  // about a third.
  EXPECT_LT(max_occ_in(r.sg, 16.4, 18.0), 0.5 * max_occ_in(seed.sg, 16.4, 18.0));
  EXPECT_GT(max_occ_in(r.sg, 16.4, 18.0), 0.05) << "only what was seen through is taken away";
  // The wall's own cells (its rows end in them) and those behind it (no row passes the wall)
  // keep their evidence.
  EXPECT_GT(occ_in(r.sg, 20.0, 20.4, -1.5, 1.5), 0.95 * occ_in(seed.sg, 20.0, 20.4, -1.5, 1.5));
  EXPECT_GT(occ_in(r.sg, 20.4, 22.0, -1.5, 1.5), 0.95 * occ_in(seed.sg, 20.4, 22.0, -1.5, 1.5));
  EXPECT_GT(max_occ_in(r.sg, 20.0, 20.4), 0.5);
  // Even with no disparity margin: a ray passes only what lies a whole cell short of its pixel, so
  // the wall's rows never see through the wall's own cell (the points of it in front of the wall).
  StereoModelParams no_margin = mp;
  no_margin.see_through_margin_px = 0.0;
  const SlicedRun r0 = run_model_on(wall_with_smear(cam, ground, true), cam, ground, no_margin);
  EXPECT_GT(occ_in(r0.sg, 20.0, 20.4, -1.5, 1.5), 0.95 * occ_in(seed.sg, 20.0, 20.4, -1.5, 1.5));
  EXPECT_LT(max_occ_in(r0.sg, 16.4, 18.0), 0.5 * max_occ_in(seed.sg, 16.4, 18.0));
  // Without the ghost: the wall keeps its cells, and the spread of its evidence more than a cell
  // in front of it, which every row at those heights passed, is taken away too.
  StereoModelParams off;
  const SlicedRun clean_seed = run_model_on(wall_with_smear(cam, ground, false), cam, ground, off);
  const SlicedRun clean = run_model_on(wall_with_smear(cam, ground, false), cam, ground, mp);
  EXPECT_GT(occ_in(clean.sg, 20.0, 20.4, -3.0, 3.0), 0.95 * occ_in(clean_seed.sg, 20.0, 20.4, -3.0, 3.0));
  EXPECT_GT(occ_in(clean_seed.sg, 18.4, 19.6, -3.0, 3.0), 1.0) << "the seed's spread in front of the wall";
  EXPECT_LT(occ_in(clean.sg, 18.4, 19.6, -3.0, 3.0), 0.5 * occ_in(clean_seed.sg, 18.4, 19.6, -3.0, 3.0));
  // Shares are shares, the masses stay a BBA.
  for (const float sh : r.share) ASSERT_TRUE(sh >= 0.0F && sh <= 1.0F);
  expect_normalised(r.sg);
  expect_normalised(clean.sg);
  // alpha_a 0 (allowed: no camera evidence) stays finite: the seed's counts are there, the
  // activation of any of them is 0.
  StereoModelParams none = mp;
  none.alpha_a = 0.0;
  const SlicedRun z = run_model_on(wall_with_smear(cam, ground, true), cam, ground, none);
  EXPECT_EQ(max_occ(z.sg), 0.0);
  for (const float c : z.c_total) ASSERT_TRUE(std::isfinite(c));
  expect_normalised(z.sg);
}

TEST(StereoPeakSpread, ThePeakCellGetsTheSeedsActivationOfTheLandingsPixels) {
  // One U-disparity cell of n pixels: with peak_spread the peak cell's m(O) is conf·tanh(α_a·n)
  // whatever the window, and the other cells follow the Gaussian's ratio to the peak, so a cell
  // the seed's spread saturates (n·w/Σw large) stays small when w is small.
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  const GridGeometry g = local_geometry();
  StereoModelParams mp;  // config/sim.yaml's errors and window: the tail of a 20 m landing is short
  mp.udisp_min_count = 1;
  mp.sigma_u_px = 2.0;
  mp.sigma_d_px = 0.25;
  mp.window_forward_cells = 7;
  mp.window_lateral_cells = 3;
  for (const int n : {3, 60}) {
    cv::Mat uc(32, cam.width, CV_32SC1, cv::Scalar(0)), us(32, cam.width, CV_32FC1, cv::Scalar(0));
    const int u = static_cast<int>(cam.cx_px) + 40;
    uc.at<std::int32_t>(6, u) = n;
    us.at<float>(6, u) = 6.0F * static_cast<float>(n);
    cv::Mat ub = uc.clone();  // every pixel in band
    const auto sg_of = [&](bool peak, std::vector<float>& c_band) {
      StereoModelParams q = mp;
      q.peak_spread = peak;
      std::vector<float> c(g.cells(), 0.0F), hidden(g.cells());
      c_band.assign(g.cells(), 0.0F);
      project_u_disparity(uc, us, cam, Pose3::Identity(), q, g, c, &ub, c_band);
      EvidenceGrid sg(g);
      fill_stereo_grid(c, q, sg, c_band, hidden);
      int off_band = 0;  // all pixels in band: c_band equals C_total cell by cell
      for (std::size_t i = 0; i < c.size(); ++i) off_band += std::abs(c_band[i] - c[i]) > 1e-4F * std::max(1.0F, c[i]);
      EXPECT_EQ(off_band, 0) << (peak ? "peak" : "seed");
      return sg;
    };
    std::vector<float> band_seed, band_peak;
    const EvidenceGrid seed = sg_of(false, band_seed);
    const EvidenceGrid peak = sg_of(true, band_peak);
    const double expected = mp.confidence * std::tanh(mp.alpha_a * n);
    EXPECT_NEAR(max_occ(peak), expected, 2e-4) << n << " pixels";
    int seed_strong = 0, peak_strong = 0;
    for (std::size_t i = 0; i < g.cells(); ++i) {
      ASSERT_LE(peak.at(i).occ, expected + 2e-4);
      seed_strong += seed.at(i).occ > 0.5 * expected ? 1 : 0;
      peak_strong += peak.at(i).occ > 0.5 * expected ? 1 : 0;
    }
    if (n == 60) {
      // The seed's spread of 60 pixels (a facade column at 20 m is ~70 rows) puts more than half
      // its peak in more cells than the Gaussian's half-peak area.
      EXPECT_GT(seed_strong, peak_strong + 3) << seed_strong << " vs " << peak_strong;
    }
    EXPECT_GE(peak_strong, 1);
  }
}

// --- adjacent U-disparity bins of one surface (stereo.model.udisp_merge_px) ------------------

TEST(StereoUDisparityMerge, ASurfaceStraddlingABinBoundaryLandsAtItsJointMean) {
  // A surface at disparity 3.5 (33.7 m at half resolution) whose pixels the integer bins split:
  // bin 3 holds the 30 matched at 3.30, bin 4 the 30 at 3.70. The seed's projection puts two cells,
  // at 35.7 m and 31.9 m, each ~2 m from the surface and outside the other's window: the surface's
  // own cell gets nothing. Merged (means 0.4 px apart, closer than 0.5 px) one cell at 3.5 holds it.
  const ScaledCamera cam = scale_camera(test::test_camera(1280, 1.8, 0.0), 0.5);
  const GridGeometry g = local_geometry();
  StereoModelParams mp;  // config/sim.yaml's errors and window
  mp.udisp_min_disparity = 3;
  mp.sigma_u_px = 2.0;
  mp.sigma_d_px = 0.25;
  mp.window_forward_cells = 7;
  mp.window_lateral_cells = 3;
  const int u = static_cast<int>(cam.cx_px) + 40;
  const auto column = [&](int n3, double d3, int n4, double d4) {
    std::pair<cv::Mat, cv::Mat> h{cv::Mat(32, cam.width, CV_32SC1, cv::Scalar(0)),
                                  cv::Mat(32, cam.width, CV_32FC1, cv::Scalar(0))};
    h.first.at<std::int32_t>(3, u) = n3;
    h.second.at<float>(3, u) = static_cast<float>(n3 * d3);
    h.first.at<std::int32_t>(4, u) = n4;
    h.second.at<float>(4, u) = static_cast<float>(n4 * d4);
    return h;
  };
  const auto run = [&](const std::pair<cv::Mat, cv::Mat>& h, double merge_px, std::vector<float>& c) {
    StereoModelParams q = mp;
    q.udisp_merge_px = merge_px;
    c.assign(g.cells(), 0.0F);
    return project_u_disparity(h.first, h.second, cam, Pose3::Identity(), q, g, c);
  };
  const ProjectedCell truth = project_gd(cam, u, 3.5);
  const auto cell = g.cell_of(truth.forward_m, truth.lateral_m);
  ASSERT_TRUE(cell.has_value());
  const std::size_t at = g.index(*cell);

  const auto split = column(30, 3.30, 30, 3.70);
  std::vector<float> seed, merged;
  EXPECT_EQ(run(split, 0.0, seed), 2);
  EXPECT_EQ(run(split, 0.5, merged), 1);
  EXPECT_EQ(seed[at], 0.0F) << "the two biased cells' windows miss the surface";
  EXPECT_GT(merged[at], 0.0F);
  // The merged cell's evidence is centred on the surface (the window is nearly flat this far: the
  // depth error there is 2.4 m).
  double sum = 0.0, forward = 0.0;
  for (std::size_t i = 0; i < merged.size(); ++i) {
    sum += merged[i];
    forward += merged[i] * g.centre_x(static_cast<int>(i % static_cast<std::size_t>(g.width)));
  }
  EXPECT_NEAR(forward / sum, truth.forward_m, 0.2);
  EXPECT_NEAR(std::accumulate(merged.begin(), merged.end(), 0.0), 60.0, 1e-3) << "all 60 pixels, once";

  // Two surfaces a pixel apart (39 m and 30 m): their means 0.9 px apart are not merged.
  std::vector<float> two;
  EXPECT_EQ(run(column(30, 3.05, 30, 3.95), 0.5, two), 2);
  // A surface split 6 + 6 (each under the 11-pixel threshold) is kept by its joint count.
  std::vector<float> small;
  EXPECT_EQ(run(column(6, 3.40, 6, 3.60), 0.0, small), 0);
  EXPECT_EQ(run(column(6, 3.40, 6, 3.60), 0.5, small), 1);
}

TEST(StereoUDisparityMerge, RunCountsGiveEveryBinOfARunItsJointCount) {
  // What stereo_free_space() is given with merged bins: a bin of a kept run is an obstacle bin even
  // when its own count is under udisp_min_count.
  cv::Mat uc(32, 4, CV_32SC1, cv::Scalar(0)), us(32, 4, CV_32FC1, cv::Scalar(0));
  const auto put = [&](int bin, int u, int n, double mean) {
    uc.at<std::int32_t>(bin, u) = n;
    us.at<float>(bin, u) = static_cast<float>(n * mean);
  };
  put(3, 1, 6, 3.4);   // one surface split 6 + 6 ...
  put(4, 1, 6, 3.6);
  put(6, 1, 30, 6.0);  // ... a second one, and a third 1 px beyond it
  put(7, 1, 2, 7.0);
  put(1, 2, 9, 1.2);   // below udisp_min_disparity: left as it is
  put(2, 2, 9, 1.6);
  StereoModelParams p;
  p.udisp_min_disparity = 3;
  p.udisp_merge_px = 0.5;
  cv::Mat counts;
  u_disparity_run_counts(uc, us, p, counts);
  ASSERT_EQ(counts.size(), uc.size());
  EXPECT_EQ(counts.at<std::int32_t>(3, 1), 12);
  EXPECT_EQ(counts.at<std::int32_t>(4, 1), 12);
  EXPECT_EQ(counts.at<std::int32_t>(5, 1), 0);
  EXPECT_EQ(counts.at<std::int32_t>(6, 1), 30);
  EXPECT_EQ(counts.at<std::int32_t>(7, 1), 2);
  EXPECT_EQ(counts.at<std::int32_t>(1, 2), 9);
  EXPECT_EQ(counts.at<std::int32_t>(2, 2), 9);
  p.udisp_merge_px = 0.0;  // the seed's bins: the counts themselves
  u_disparity_run_counts(uc, us, p, counts);
  EXPECT_EQ(cv::countNonZero(counts != uc), 0);
}

}  // namespace
}  // namespace evigrid
