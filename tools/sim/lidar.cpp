// Ray casting against the scene and the LD-MRS scan simulation.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tools/sim/render.hpp"

namespace evigrid::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Slab test of a ray (body-frame origin o, direction d) against a primitive; entry distance or inf.
double intersect_primitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Eigen::Vector3d lo = o - p.centre_m;
  Eigen::Vector3d ld = d;
  if (p.kind == Primitive::Kind::kBox) {
    if (p.yaw_rad != 0.0) {
      const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
      lo = Eigen::Vector3d(c * lo.x() + s * lo.y(), -s * lo.x() + c * lo.y(), lo.z());
      ld = Eigen::Vector3d(c * ld.x() + s * ld.y(), -s * ld.x() + c * ld.y(), ld.z());
    }
    double t0 = 0.0, t1 = kInf;
    for (int k = 0; k < 3; ++k) {
      const double h = p.half_m[k];
      if (std::abs(ld[k]) < 1e-12) {
        if (lo[k] < -h || lo[k] > h) return kInf;
        continue;
      }
      double ta = (-h - lo[k]) / ld[k];
      double tb = (h - lo[k]) / ld[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return kInf;
    }
    return t0 > 0.0 ? t0 : kInf;  // an origin inside a box sees nothing of it
  }
  // Vertical cylinder: radius half_m.x, height ±half_m.z about the centre.
  const double r = p.half_m.x();
  const double h = p.half_m.z();
  double t0 = 0.0, t1 = kInf;
  const double a = ld.x() * ld.x() + ld.y() * ld.y();
  const double b = lo.x() * ld.x() + lo.y() * ld.y();
  const double c = lo.x() * lo.x() + lo.y() * lo.y() - r * r;
  if (a < 1e-12) {
    if (c > 0.0) return kInf;
  } else {
    const double disc = b * b - a * c;
    if (disc < 0.0) return kInf;
    const double sq = std::sqrt(disc);
    t0 = std::max(t0, (-b - sq) / a);
    t1 = std::min(t1, (-b + sq) / a);
    if (t0 > t1) return kInf;
  }
  if (std::abs(ld.z()) < 1e-12) {
    if (lo.z() < -h || lo.z() > h) return kInf;
  } else {
    double ta = (-h - lo.z()) / ld.z();
    double tb = (h - lo.z()) / ld.z();
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0 > 0.0 ? t0 : kInf;
}

}  // namespace

std::optional<RayHit> cast_ray(const Scene& s, double t_s, const Eigen::Vector3d& origin_m,
                               const Eigen::Vector3d& dir, double max_range_m) {
  const double dn = dir.norm();
  if (dn <= 0.0) return std::nullopt;
  const Eigen::Vector3d d = dir / dn;
  double best = max_range_m;
  int best_id = kSkyId;
  // The road surface z = 0.
  if (d.z() > 1e-9 && origin_m.z() < 0.0) {
    const double tg = -origin_m.z() / d.z();
    if (tg < best) {
      best = tg;
      best_id = kGroundId;
    }
  }
  const double dxy2 = d.x() * d.x() + d.y() * d.y();
  for (const SceneObject& o : s.objects) {
    const Pose2 pose = object_pose(o, t_s);
    const double ox = origin_m.x() - pose.x_m;
    const double oy = origin_m.y() - pose.y_m;
    if (o.bound_radius_m > 0.0) {
      // Horizontal distance from the object's origin to the ray (within [0, best]).
      double tc = dxy2 > 1e-12 ? -(ox * d.x() + oy * d.y()) / dxy2 : 0.0;
      tc = std::clamp(tc, 0.0, best);
      const double cx = ox + tc * d.x();
      const double cy = oy + tc * d.y();
      if (cx * cx + cy * cy > o.bound_radius_m * o.bound_radius_m) continue;
    }
    const double c = std::cos(pose.yaw_rad), sn = std::sin(pose.yaw_rad);
    const Eigen::Vector3d lo(c * ox + sn * oy, -sn * ox + c * oy, origin_m.z());
    const Eigen::Vector3d ld(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(), d.z());
    for (const Primitive& p : o.parts) {
      const double t = intersect_primitive(p, lo, ld);
      if (t < best) {
        best = t;
        best_id = o.id;
      }
    }
  }
  if (best_id == kSkyId) return std::nullopt;
  RayHit hit;
  hit.range_m = best;
  hit.object_id = best_id;
  hit.point_m = origin_m + best * d;
  return hit;
}

LaserScan simulate_ldmrs(const Scene& s, Timestamp t, Rng& rng) {
  LaserScan scan;
  simulate_ldmrs(s, t, rng, scan, nullptr);
  return scan;
}

void simulate_ldmrs(const Scene& s, Timestamp t, Rng& rng, LaserScan& out, LaserTruth* truth) {
  const LdmrsModel& m = s.calib.ldmrs_model;
  const double t_s = scene_time_s(s, t);
  const Pose3 scanner = scanner_in_scene(s, t);
  const Eigen::Vector3d origin = scanner.translation();
  const Eigen::Matrix3d rot = scanner.linear();
  out.stamp = t;
  out.start = t;
  out.end = t;
  out.points.clear();
  if (truth != nullptr) truth->object_id.clear();
  std::normal_distribution<double> noise(0.0, m.range_noise_m);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int steps = static_cast<int>(std::floor((m.azimuth_max_deg - m.azimuth_min_deg) / m.step_deg + 1e-9)) + 1;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  // Remission by object id (the ground: dark asphalt).
  auto remission_of = [&](int id) {
    if (id == kGroundId) return 0.15;
    const auto idx = static_cast<std::size_t>(id - 1);
    if (idx < s.objects.size() && s.objects[idx].id == id) return s.objects[idx].remission;
    for (const SceneObject& o : s.objects) {
      if (o.id == id) return o.remission;
    }
    return 0.3;
  };
  for (int k = 0; k < steps; ++k) {
    const double az = (m.azimuth_min_deg + k * m.step_deg) * kDeg;
    for (int layer = 0; layer < 4; ++layer) {
      const double el = m.layer_elevation_deg[static_cast<std::size_t>(layer)] * kDeg;
      const Eigen::Vector3d d_sensor(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
      const std::optional<RayHit> hit = cast_ray(s, t_s, origin, rot * d_sensor, m.max_range_m);
      // Both random draws happen for every ray so that one changed ray does not shift the rest.
      const double drop = u01(rng);
      const double dr = noise(rng);
      if (!hit || hit->range_m < m.min_range_m) continue;
      const double reach = std::min(m.max_range_m, m.range_at_10pct_m * std::sqrt(remission_of(hit->object_id) / 0.1));
      if (hit->range_m > reach || drop < m.dropout) continue;
      const double r = hit->range_m + dr;
      LaserPoint p;
      p.x_m = static_cast<float>(d_sensor.x() * r);
      p.y_m = static_cast<float>(d_sensor.y() * r);
      p.z_m = static_cast<float>(d_sensor.z() * r);
      p.layer = static_cast<std::int8_t>(layer);
      p.echo = 0;
      out.points.push_back(p);
      if (truth != nullptr) truth->object_id.push_back(hit->object_id);
    }
  }
}

}  // namespace evigrid::sim
