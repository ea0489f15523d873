// Rigid transforms and poses. Frames follow RobotCar: the vehicle frame is the stereo camera frame
// (x forward, y right, z down); the world frame is north-east-down on the UTM grid, relative to a
// local origin so that doubles keep millimetre precision.
#pragma once

#include <cmath>

#include <Eigen/Geometry>

namespace evigrid {

using Pose3 = Eigen::Isometry3d;

/// T = [R t; 0 1] with R = Rz(yaw)·Ry(pitch)·Rx(roll) (RobotCar extrinsics and INS) [m, rad].
inline Pose3 pose_from_xyzrpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose3 t = Pose3::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

/// A pose on the ground plane: what places a local grid in the world [m, m, rad].
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// Projects a 3-D pose (z down) to the ground plane: position x, y and the heading of its x axis.
inline Pose2 to_pose2(const Pose3& p) {
  const Eigen::Vector3d fwd = p.linear().col(0);
  return Pose2{p.translation().x(), p.translation().y(), std::atan2(fwd.y(), fwd.x())};
}

}  // namespace evigrid
