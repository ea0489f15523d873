// SICK LD-MRS scan-plane geometry shared by the live driver, the replay reader, the simulator and
// the laser model: the four layer elevations and the recovery of a point's layer from its
// elevation (RobotCar .bin files store x y z only, robotcar-format.md "LD-MRS scans").
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace evigrid {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Number of scan planes (layers) of the LD-MRS.
inline constexpr int kLdmrsLayerCount = 4;
/// Elevation of each layer above the scanner's x axis, layer 0 lowest [deg]. Planes 0.8 deg apart.
inline constexpr std::array<double, kLdmrsLayerCount> kLdmrsLayerElevationDeg = {-1.2, -0.4, 0.4, 1.2};
/// The same in radians.
inline constexpr std::array<double, kLdmrsLayerCount> kLdmrsLayerElevationRad = {
    -1.2 * kDegToRad, -0.4 * kDegToRad, 0.4 * kDegToRad, 1.2 * kDegToRad};
/// Default acceptance around a layer's elevation: half the plane spacing, so every point inside the
/// 3.2 deg fan gets its nearest layer and points outside it get none [rad].
inline constexpr double kLdmrsLayerToleranceRad = 0.4 * kDegToRad;

/// Elevation (positive up) of a point in the RobotCar scanner frame (x forward, y right, z down)
/// [rad]: atan2(-z, hypot(x, y)).
inline double ldmrs_elevation_rad(double x_m, double y_m, double z_m) {
  return std::atan2(-z_m, std::hypot(x_m, y_m));
}

/// The layer (0 lowest … 3) whose elevation is nearest to the point's, or -1 when the nearest is
/// farther than `tolerance_rad` (or the point is at the origin / not finite).
inline std::int8_t layer_from_elevation(double x_m, double y_m, double z_m,
                                        double tolerance_rad = kLdmrsLayerToleranceRad) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(z_m)) return -1;
  if (x_m == 0.0 && y_m == 0.0 && z_m == 0.0) return -1;
  const double el = ldmrs_elevation_rad(x_m, y_m, z_m);
  int best = -1;
  double best_err = tolerance_rad;
  for (int i = 0; i < kLdmrsLayerCount; ++i) {
    const double err = std::abs(el - kLdmrsLayerElevationRad[static_cast<std::size_t>(i)]);
    if (err <= best_err) {
      // `<=` with the scan upwards: a point exactly between two layers goes to the upper one.
      best = i;
      best_err = err;
    }
  }
  return static_cast<std::int8_t>(best);
}

}  // namespace evigrid
