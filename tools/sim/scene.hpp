// The simulator's world: static boxes and cylinders with classes and materials, moving objects with
// trajectories, the ego trajectory (with a standstill stretch) and the sensor rig as RobotCar mounts
// it. Everything the LD-MRS emulator, the stereo renderer and the ground truth need to agree on.
//
// Frames (team conventions):
//   scene frame  = local world frame: x = northing − origin_northing_m, y = easting − origin_easting_m,
//                  z = down − ground_down_m (so the road surface is z = 0 and "up" is negative z).
//   vehicle frame = stereo (left) camera frame: x forward, y right, z down (robotcar-format.md).
//   body frame of an object: x forward (its heading), y right, z down, origin on the ground at the
//                  object's reference point (centre of its footprint unless said otherwise).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "drivers/common/robotcar_format.hpp"
#include "evigrid/geometry.hpp"
#include "evigrid/time.hpp"
#include "tools/sim/sim_options.hpp"

namespace evigrid::sim {

/// The random source every simulated noise draws from. Seeded by the caller: same seed, same log.
using Rng = std::mt19937_64;

/// What an obstacle is (obstacles.csv column `class` is class_name()).
enum class ObjectClass : std::uint8_t {
  kBuilding,
  kWall,        // test scenarios: a flat textured wall
  kBox,         // test scenarios: a box
  kParkedCar,
  kVan,         // the vehicle whose door is open
  kDoor,        // the open door (its own obstacle: it lies above the laser planes)
  kGateArm,     // the raised barrier arm (above the laser planes)
  kGatePost,
  kBicycle,
  kPole,
  kPedestrian,
  kMovingCar,
};
const char* class_name(ObjectClass c);

/// Surface appearance: which procedural texture and base colour the renderer uses.
enum class Material : std::uint8_t {
  kRoad,
  kPavement,
  kBrick,
  kPlaster,
  kGlass,
  kCarPaint,
  kMetal,
  kTyre,
  kCloth,
  kSkin,
  kWallTexture,  // high-contrast texture for the test wall
};

/// One solid primitive in its object's body frame.
struct Primitive {
  enum class Kind : std::uint8_t { kBox, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // body frame (z down: a part above ground has z < 0)
  /// Box: half extents along its own x, y, z. Cylinder (vertical axis): x = radius, z = half height.
  Eigen::Vector3d half_m = Eigen::Vector3d::Constant(0.5);
  double yaw_rad = 0.0;  // box rotation about the body z axis
  Material material = Material::kPlaster;
  Eigen::Vector3f rgb = Eigen::Vector3f(0.6F, 0.6F, 0.6F);  // base colour in [0, 1]
};

/// A planar pose of an object on the road at a time (yaw 0 = north, clockwise positive, as INS yaw).
struct ObjectKeyframe {
  double t_s = 0.0;  // seconds since the scene's start time
  Pose2 pose;
};

/// An obstacle: static (one pose) or moving (keyframes, linear in between, held outside).
struct SceneObject {
  int id = 0;  // 1 … 65535: obstacle id in truth_obstacle_ids.png and obstacles.csv
  ObjectClass cls = ObjectClass::kBuilding;
  bool dynamic = false;
  std::vector<Primitive> parts;
  Pose2 pose;                               // static objects
  std::vector<ObjectKeyframe> trajectory;   // dynamic objects (sorted by t_s)
  double remission = 0.3;                   // LD-MRS return strength factor (dark objects: less range)
  // Overall size, for objects.csv [m].
  double length_m = 0.0;
  double width_m = 0.0;
  double height_m = 0.0;
  double bound_radius_m = 0.0;  // horizontal radius of all parts about the body origin (0: unknown)
};

/// The ego vehicle's true state at one instant (vehicle frame origin = left camera).
struct EgoState {
  double t_s = 0.0;
  Pose3 world_vehicle = Pose3::Identity();  // scene frame <- vehicle frame
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
};

/// The ego trajectory sampled densely (50 Hz or finer); interpolated linearly between samples.
struct EgoTrajectory {
  std::vector<double> t_s;
  std::vector<double> x_m, y_m, yaw_rad, speed_mps;  // planar path of the vehicle frame origin
  double camera_height_m = 1.80;  // vehicle frame origin above the road [m]
  double pitch_rad = 0.0;         // constant body attitude (small)
  double roll_rad = 0.0;
};

/// LD-MRS model (robotcar-format.md: 4 planes 0.8° apart, 85° wide, 12.5 Hz, 50 m).
struct LdmrsModel {
  std::array<double, 4> layer_elevation_deg = {-1.2, -0.4, 0.4, 1.2};  // layer 0 lowest
  /// Horizontal field of view in the RobotCar scanner frame, azimuth atan2(y, x) with y right:
  /// −35° (left) … +50° (right), i.e. the LD-MRS's +35° … −50° (4-plane mode) in its own y-left frame.
  double azimuth_min_deg = -35.0;
  double azimuth_max_deg = 50.0;
  double step_deg = 0.25;
  double rate_hz = 12.5;
  double max_range_m = 80.0;       // hard limit [m]
  double range_at_10pct_m = 50.0;  // range for a 10 % remission target; scales with sqrt(remission)
  double min_range_m = 0.5;
  double range_noise_m = 0.03;   // 1 σ
  double dropout = 0.02;         // probability a return is lost
};

/// XB3 wide pair, rectified (robotcar-format.md).
struct StereoModel {
  int width = drivers::robotcar::kXb3Width;
  int height = drivers::robotcar::kXb3Height;
  double fx_px = drivers::robotcar::kWideFocalPx;
  double fy_px = drivers::robotcar::kWideFocalPx;
  double cx_px = drivers::robotcar::kWideCxPx;
  double cy_px = drivers::robotcar::kWideCyPx;
  double baseline_m = drivers::robotcar::kWideBaselineM;  // right camera at +y
  double rate_hz = 16.0;
  double noise_sigma = 2.0;  // image noise, grey levels (1 σ)
  bool bayer = true;         // raw Bayer GBRG (RobotCar) or mono
};

/// The sensor rig: mounts as the SDK's extrinsics give them, plus the sensor models.
struct Calibration {
  drivers::robotcar::XyzRpy ldmrs = drivers::robotcar::kLdmrsExtrinsics;  // vehicle <- scanner
  drivers::robotcar::XyzRpy ins = drivers::robotcar::kInsExtrinsics;      // vehicle <- INS
  LdmrsModel ldmrs_model;
  StereoModel stereo_model;
  double ins_rate_hz = 50.0;
};

struct Scene {
  std::string name;
  std::uint64_t seed = 0;
  Timestamp start = from_micros(1418381798000000);  // 2014-12-12 10:56:38 UTC, a RobotCar-like date
  double duration_s = 35.0;
  double origin_northing_m = 5735000.0;  // floor(first fix / 1000 m) · 1000 m, as the mapper picks
  double origin_easting_m = 620000.0;
  double ground_down_m = -62.0;          // UTM "down" of the road surface (Oxford: ~62 m altitude)
  int utm_zone = 30;
  char utm_band = 'U';
  /// The road runs along x: carriageway |y − road_axis_y_m| ≤ road_half_width_m, pavement beyond.
  double road_axis_y_m = 350.0;
  double road_half_width_m = 5.5;
  std::vector<SceneObject> objects;
  EgoTrajectory ego;
  Calibration calib;
  /// Ground-truth raster extent in the scene frame and resolution [m].
  double truth_resolution_m = 0.2;
  /// What the ground truth counts as observed: LD-MRS echoes up to truth_ranges.laser_m from the
  /// scanner (the mapping's laser.max_range_m: a farther echo makes no occupied cell and clears
  /// only up to that range) and camera pixels whose depth lies in [stereo_near_m, stereo_far_m]
  /// (the depths the stereo model's U-disparity counts), in the rows the stereo model processes.
  TruthRanges truth_ranges;
  double truth_min_x_m = 0.0, truth_max_x_m = 0.0, truth_min_y_m = 0.0, truth_max_y_m = 0.0;
};

/// Knobs of a scenario beyond its name and seed (0 / negative: the scenario's default).
struct ScenarioParams {
  double duration_s = 0.0;
  double distance_m = 0.0;  // "wall"/"box": distance from the left camera to the front face
  int image_width = 0;      // rendered image size (fx, cx, cy scale with it)
  int image_height = 0;
};

/// The scenario names make_scenario() knows: "urban" (default drive), "wall" (flat road, one textured
/// fronto-parallel wall at a known distance ahead, ego standing still), "box" (one box on the road at
/// a known distance, ego still), "empty" (flat empty road, ego driving slowly).
std::vector<std::string> scenario_names();
/// Builds a scenario; deterministic for (name, seed, params). Throws std::invalid_argument for an
/// unknown name.
Scene make_scenario(const std::string& name, std::uint64_t seed, const ScenarioParams& params = {});

// --- queries ------------------------------------------------------------------------------------

/// Seconds since the scene's start.
double scene_time_s(const Scene& s, Timestamp t);
/// The ego state at t (clamped to the trajectory).
EgoState ego_at(const Scene& s, Timestamp t);
/// An object's planar pose at t_s (static objects: their pose).
Pose2 object_pose(const SceneObject& o, double t_s);
/// World (scene frame) <- body transform of a planar pose.
Pose3 body_to_scene(const Pose2& p);
/// Scene frame <- scanner / left camera / right camera at time t.
Pose3 scanner_in_scene(const Scene& s, Timestamp t);
Pose3 left_camera_in_scene(const Scene& s, Timestamp t);
/// UTM northing/easting/down of a scene point.
Eigen::Vector3d scene_to_utm(const Scene& s, const Eigen::Vector3d& p);

}  // namespace evigrid::sim
