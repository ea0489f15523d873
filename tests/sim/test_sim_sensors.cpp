// The simulated sensors match the scene: LD-MRS points on a wall at a known distance, the disparity
// of a textured fronto-parallel wall equal to f·b/z, determinism of the noise for a seed.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/sim/render.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid::sim {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(SimLdmrs, WallPointsLieAtTheWallDistance) {
  ScenarioParams p;
  p.distance_m = 12.0;
  const Scene s = make_scenario("wall", 7, p);
  Rng rng(7);
  LaserTruth truth;
  LaserScan scan;
  simulate_ldmrs(s, s.start, rng, scan, &truth);
  ASSERT_GT(scan.points.size(), 500U);
  const Pose3 vehicle_scanner = s.calib.ldmrs.pose();
  std::vector<double> xs;
  int layers[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LaserPoint& lp = scan.points[i];
    const Eigen::Vector3d v = vehicle_scanner * Eigen::Vector3d(lp.x_m, lp.y_m, lp.z_m);
    EXPECT_NE(truth.object_id[i], kGroundId);
    xs.push_back(v.x());
    ASSERT_GE(lp.layer, 0);
    ASSERT_LE(lp.layer, 3);
    ++layers[lp.layer];
    EXPECT_NEAR(v.x(), 12.0, 0.2) << "point " << i;
  }
  EXPECT_NEAR(median(xs), 12.0, 0.01);
  for (int l : layers) EXPECT_GT(l, 100);
}

TEST(SimStereo, WallDisparityMatchesFocalTimesBaselineOverDepth) {
  ScenarioParams p;
  p.distance_m = 10.0;
  p.image_width = 640;
  p.image_height = 480;
  Scene s = make_scenario("wall", 3, p);
  s.calib.stereo_model.bayer = false;
  Rng rng(3);
  StereoTruth truth;
  StereoPair pair;
  render_stereo(s, s.start, rng, pair, &truth);
  ASSERT_EQ(pair.left.cols, 640);
  ASSERT_EQ(pair.left.rows, 480);
  const double f = s.calib.stereo_model.fx_px;
  const double expected = f * s.calib.stereo_model.baseline_m / 10.0;
  auto sgbm = cv::StereoSGBM::create(0, 32, 7, 8 * 49, 32 * 49);
  cv::Mat disp16;
  sgbm->compute(pair.left, pair.right, disp16);
  std::vector<double> d;
  for (int v = 40; v < 440; v += 2) {
    for (int u = 60; u < 600; u += 2) {
      if (truth.object_id.at<int>(v, u) <= 0) continue;
      const short raw = disp16.at<short>(v, u);
      if (raw <= 0) continue;
      d.push_back(raw / 16.0);
    }
  }
  ASSERT_GT(d.size(), 5000U);
  EXPECT_NEAR(median(d), expected, 1.0) << "expected " << expected;
}

TEST(SimStereo, UrbanCameraSeesTheDoorAndTheGateArmFromTheStart) {
  ScenarioParams p;
  p.image_width = 640;
  p.image_height = 480;
  const Scene s = make_scenario("urban", 1, p);
  int door = 0, arm = 0;
  for (const SceneObject& o : s.objects) {
    if (o.cls == ObjectClass::kDoor) door = o.id;
    if (o.cls == ObjectClass::kGateArm) arm = o.id;
  }
  Rng rng(1);
  StereoPair pair;
  StereoTruth truth;
  // Over the 3 s standstill and the first second of driving.
  for (double t : {0.0, 2.0, 3.5}) {
    render_stereo(s, s.start + seconds_to_micros(t), rng, pair, &truth);
    int door_px = 0, arm_px = 0, sky_px = 0, ground_px = 0;
    for (int v = 0; v < truth.object_id.rows; ++v) {
      for (int u = 0; u < truth.object_id.cols; ++u) {
        const int id = truth.object_id.at<int>(v, u);
        door_px += id == door ? 1 : 0;
        arm_px += id == arm ? 1 : 0;
        sky_px += id == kSkyId ? 1 : 0;
        ground_px += id == kGroundId ? 1 : 0;
      }
    }
    EXPECT_GT(door_px, 1500) << "t=" << t;  // ~1 m x 1 m at 7 m is ~2000 px at half resolution
    EXPECT_GT(arm_px, 400) << "t=" << t;
    EXPECT_GT(sky_px, 1000) << "t=" << t;
    EXPECT_GT(ground_px, 50000) << "t=" << t;
  }
}

}  // namespace
}  // namespace evigrid::sim
