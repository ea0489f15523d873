// Sensor simulation over a Scene: LD-MRS scans by ray casting (range noise, dropouts, range limit
// by remission) and the rectified XB3 wide pair by rasterising primitives with a z-buffer (ground
// plane analytic, procedural textures, sky, image noise, Bayer GBRG mosaic).
//
// Determinism: every call draws what it needs from the Rng it is handed, and the parallel image
// rendering derives one stream per row from a single draw, so the output depends on the seed only,
// never on the thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "evigrid/messages.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid::sim {

/// Object id of a ray that hit the road surface / nothing.
inline constexpr int kGroundId = 0;
inline constexpr int kSkyId = -1;

/// The first surface along a ray.
struct RayHit {
  double range_m = 0.0;  // distance along the (unit) direction
  int object_id = kSkyId;
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // scene frame
};

/// Casts one ray at scene time t_s (moving objects where they are then); ground included.
/// `dir` need not be unit; range_m is in units of |dir|·1 m when dir is unit.
std::optional<RayHit> cast_ray(const Scene& s, double t_s, const Eigen::Vector3d& origin_m,
                               const Eigen::Vector3d& dir, double max_range_m);

/// What one simulated scan hit, per returned point (same order as scan.points): the object id
/// (kGroundId for the road). For ground truth and tests.
struct LaserTruth {
  std::vector<int> object_id;
};

/// One LD-MRS scan at t (stamp = start = end = t; one pose per scan, as RobotCar stores it): points in
/// the RobotCar scanner frame (x forward, y right, z down) with their layer set (0 lowest), echo 0.
/// Scans layer by layer, azimuth from azimuth_min to azimuth_max.
LaserScan simulate_ldmrs(const Scene& s, Timestamp t, Rng& rng);
/// As above into `out` (reuses its capacity); `truth` (optional) receives the hit object ids.
void simulate_ldmrs(const Scene& s, Timestamp t, Rng& rng, LaserScan& out, LaserTruth* truth);

/// Per-pixel truth of the left image, for ground truth and tests (filled when requested).
struct StereoTruth {
  cv::Mat depth_m;    // CV_32F, distance along the optical axis (z of the image frame); 0 for sky
  cv::Mat object_id;  // CV_32S, object id per pixel, kGroundId road, kSkyId sky
};

/// The rectified pair at t: 8-bit Bayer GBRG (calib.stereo_model.bayer) or mono, size from the model,
/// left camera = vehicle frame, right camera at +baseline along y.
StereoPair render_stereo(const Scene& s, Timestamp t, Rng& rng);
/// As above into `out` (reuses its buffers); `truth` (optional) receives the left view's truth.
void render_stereo(const Scene& s, Timestamp t, Rng& rng, StereoPair& out, StereoTruth* truth);

/// Renders one view (camera pose given) as linear RGB in [0, 1] without noise (CV_32FC3) and its
/// truth. Used by render_stereo; exposed for tests.
void render_view(const Scene& s, double t_s, const Pose3& scene_camera, cv::Mat& rgb,
                 StereoTruth* truth);

/// The calibration files as RobotCar gives them, for the log's extrinsics/ and models/ folders.
drivers::robotcar::CameraModel left_camera_model(const Scene& s);
drivers::robotcar::CameraModel right_camera_model(const Scene& s);

}  // namespace evigrid::sim
