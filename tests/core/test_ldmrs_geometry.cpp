// LD-MRS layer recovery from elevation (RobotCar .bin files carry no layer field).
#include <cmath>

#include <gtest/gtest.h>

#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid {
namespace {

// A point at range r and elevation el (up positive) in the RobotCar scanner frame (z down).
void point_at(double r, double az_rad, double el_deg, double& x, double& y, double& z) {
  const double el = el_deg * kDegToRad;
  x = r * std::cos(el) * std::cos(az_rad);
  y = r * std::cos(el) * std::sin(az_rad);
  z = -r * std::sin(el);
}

TEST(LdmrsGeometry, RecoversEachLayerFromItsElevation) {
  for (int layer = 0; layer < kLdmrsLayerCount; ++layer) {
    for (const double az : {-0.7, 0.0, 0.5}) {
      double x, y, z;
      point_at(23.0, az, kLdmrsLayerElevationDeg[static_cast<std::size_t>(layer)] + 0.1, x, y, z);
      EXPECT_EQ(layer_from_elevation(x, y, z), layer) << "layer " << layer << " az " << az;
    }
  }
}

TEST(LdmrsGeometry, ZDownMeansNegativeZIsUpward) {
  // z = -0.0209 m at 1 m: 1.2 deg above the axis: the top layer, not the bottom one.
  EXPECT_EQ(layer_from_elevation(1.0, 0.0, -std::tan(1.2 * kDegToRad)), 3);
  EXPECT_EQ(layer_from_elevation(1.0, 0.0, std::tan(1.2 * kDegToRad)), 0);
}

TEST(LdmrsGeometry, OutsideTheFanOrDegenerateHasNoLayer) {
  double x, y, z;
  point_at(10.0, 0.0, 2.0, x, y, z);
  EXPECT_EQ(layer_from_elevation(x, y, z), -1);
  point_at(10.0, 0.0, -1.7, x, y, z);
  EXPECT_EQ(layer_from_elevation(x, y, z), -1);
  EXPECT_EQ(layer_from_elevation(0.0, 0.0, 0.0), -1);
  EXPECT_EQ(layer_from_elevation(std::nan(""), 0.0, 0.0), -1);
  // A tighter tolerance rejects a point 0.3 deg off its layer.
  point_at(10.0, 0.0, 0.7, x, y, z);
  EXPECT_EQ(layer_from_elevation(x, y, z), 2);
  EXPECT_EQ(layer_from_elevation(x, y, z, 0.1 * kDegToRad), -1);
}

}  // namespace
}  // namespace evigrid
