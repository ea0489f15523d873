// What the RobotCar log format fixes, shared by the writer (drivers/record) and the reader
// (drivers/replay): folder and file names, the ins.csv header, the extrinsics and camera-model
// records, and the SDK's calibration values. See /work/shared/reference/robotcar-format.md.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "evigrid/geometry.hpp"

namespace evigrid::drivers::robotcar {

// --- names inside a log folder ------------------------------------------------------------------
inline constexpr std::string_view kStereoTimestamps = "stereo.timestamps";
inline constexpr std::string_view kStereoLeftDir = "stereo/left";
inline constexpr std::string_view kStereoRightDir = "stereo/right";
inline constexpr std::string_view kLdmrsTimestamps = "ldmrs.timestamps";
inline constexpr std::string_view kLdmrsDir = "ldmrs";
inline constexpr std::string_view kInsCsv = "gps/ins.csv";
inline constexpr std::string_view kVoCsv = "vo/vo.csv";
inline constexpr std::string_view kExtrinsicsDir = "extrinsics";
inline constexpr std::string_view kModelsDir = "models";

/// The 15-column header of gps/ins.csv, exactly as the dataset writes it.
inline constexpr std::string_view kInsHeader =
    "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,"
    "velocity_north,velocity_east,velocity_down,roll,pitch,yaw";
inline constexpr int kInsColumns = 15;
inline constexpr std::string_view kInsSolutionGood = "INS_SOLUTION_GOOD";
/// The header of vo/vo.csv.
inline constexpr std::string_view kVoHeader =
    "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw";
inline constexpr int kVoColumns = 8;

/// Bytes per LD-MRS point in a .bin file: float64 x, y, z, little-endian.
inline constexpr std::size_t kLdmrsPointBytes = 24;

/// A little-endian float64 of the log's binary files (scans, distortion LUTs), whatever the host.
[[nodiscard]] inline double f64_le(const unsigned char* p) {
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8U) | p[i];
  return std::bit_cast<double>(bits);
}

// --- calibration records ------------------------------------------------------------------------

/// One extrinsics file: `x y z roll pitch yaw` [m, rad]; T = [R t; 0 1], R = Rz(yaw)·Ry(pitch)·Rx(roll).
struct XyzRpy {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;

  [[nodiscard]] Pose3 pose() const { return pose_from_xyzrpy(x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad); }
};

/// One camera model file: line 1 `fx fy cx cy` [px], lines 2-5 the 4x4 G_camera_image (image frame
/// x right, y down, z optical axis -> camera frame x forward, y right, z down).
struct CameraModel {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  Eigen::Matrix4d G_camera_image = Eigen::Matrix4d::Identity();
};

// --- the SDK's values (robotcar-format.md) ------------------------------------------------------
inline constexpr XyzRpy kLdmrsExtrinsics{1.5349, 0.0090, 1.3777, 0.0205, 0.0767, -0.0299};
inline constexpr XyzRpy kInsExtrinsics{-1.7132, 0.1181, 1.1948, -0.0125, 0.0400, 0.0050};
inline constexpr XyzRpy kStereoExtrinsics{};  // the vehicle frame is the stereo frame
inline constexpr double kWideFocalPx = 983.044006;
inline constexpr double kWideCxPx = 643.646973;
inline constexpr double kWideCyPx = 493.378998;
inline constexpr double kWideBaselineM = 0.239983;
inline constexpr int kXb3Width = 1280;
inline constexpr int kXb3Height = 960;

/// G_camera_image of an XB3 sensor at `baseline_m` to the right of the left sensor.
inline Eigen::Matrix4d xb3_G_camera_image(double baseline_m) {
  Eigen::Matrix4d g = Eigen::Matrix4d::Zero();
  g(0, 2) = 1.0;  // camera x (forward) = image z (optical axis)
  g(1, 0) = 1.0;  // camera y (right)   = image x (right)
  g(2, 1) = 1.0;  // camera z (down)    = image y (down)
  g(1, 3) = baseline_m;
  g(3, 3) = 1.0;
  return g;
}

/// The SDK's stereo_wide_left / stereo_wide_right models.
inline CameraModel wide_left_model() {
  return CameraModel{kWideFocalPx, kWideFocalPx, kWideCxPx, kWideCyPx, xb3_G_camera_image(0.0)};
}
inline CameraModel wide_right_model() {
  return CameraModel{kWideFocalPx, kWideFocalPx, kWideCxPx, kWideCyPx, xb3_G_camera_image(kWideBaselineM)};
}

}  // namespace evigrid::drivers::robotcar
