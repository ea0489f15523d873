// Scene queries (ego and object poses, sensor mounts) and the scenarios make_scenario() builds.
// The default "urban" drive is documented in tools/sim/README.md.
#include "tools/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace evigrid::sim {

const char* class_name(ObjectClass c) {
  switch (c) {
    case ObjectClass::kBuilding: return "building";
    case ObjectClass::kWall: return "wall";
    case ObjectClass::kBox: return "box";
    case ObjectClass::kParkedCar: return "parked_car";
    case ObjectClass::kVan: return "truck";
    case ObjectClass::kDoor: return "open_door";
    case ObjectClass::kGateArm: return "gate_arm";
    case ObjectClass::kGatePost: return "gate_post";
    case ObjectClass::kBicycle: return "bicycle";
    case ObjectClass::kPole: return "pole";
    case ObjectClass::kPedestrian: return "pedestrian";
    case ObjectClass::kMovingCar: return "moving_car";
  }
  return "unknown";
}

double scene_time_s(const Scene& s, Timestamp t) { return to_seconds(t - s.start); }

namespace {

double lerp(double a, double b, double f) { return a + (b - a) * f; }

double wrap_pi(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace

EgoState ego_at(const Scene& s, Timestamp t) {
  const EgoTrajectory& e = s.ego;
  EgoState out;
  out.t_s = scene_time_s(s, t);
  if (e.t_s.empty()) return out;
  std::size_t i = 0;
  double f = 0.0;
  if (out.t_s <= e.t_s.front()) {
    i = 0;
  } else if (out.t_s >= e.t_s.back()) {
    i = e.t_s.size() - 1;
  } else {
    const auto it = std::upper_bound(e.t_s.begin(), e.t_s.end(), out.t_s);
    i = static_cast<std::size_t>(it - e.t_s.begin()) - 1;
    f = (out.t_s - e.t_s[i]) / (e.t_s[i + 1] - e.t_s[i]);
  }
  const std::size_t j = std::min(i + 1, e.t_s.size() - 1);
  const double x = lerp(e.x_m[i], e.x_m[j], f);
  const double y = lerp(e.y_m[i], e.y_m[j], f);
  const double yaw = e.yaw_rad[i] + wrap_pi(e.yaw_rad[j] - e.yaw_rad[i]) * f;
  out.speed_mps = lerp(e.speed_mps[i], e.speed_mps[j], f);
  if (j > i) out.yaw_rate_radps = wrap_pi(e.yaw_rad[j] - e.yaw_rad[i]) / (e.t_s[j] - e.t_s[i]);
  out.world_vehicle = pose_from_xyzrpy(x, y, -e.camera_height_m, e.roll_rad, e.pitch_rad, yaw);
  return out;
}

Pose2 object_pose(const SceneObject& o, double t_s) {
  if (!o.dynamic || o.trajectory.empty()) return o.pose;
  const auto& k = o.trajectory;
  if (t_s <= k.front().t_s) return k.front().pose;
  if (t_s >= k.back().t_s) return k.back().pose;
  const auto it = std::upper_bound(k.begin(), k.end(), t_s,
                                   [](double v, const ObjectKeyframe& kf) { return v < kf.t_s; });
  const ObjectKeyframe& b = *it;
  const ObjectKeyframe& a = *(it - 1);
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  return Pose2{lerp(a.pose.x_m, b.pose.x_m, f), lerp(a.pose.y_m, b.pose.y_m, f),
               a.pose.yaw_rad + wrap_pi(b.pose.yaw_rad - a.pose.yaw_rad) * f};
}

Pose3 body_to_scene(const Pose2& p) { return pose_from_xyzrpy(p.x_m, p.y_m, 0.0, 0.0, 0.0, p.yaw_rad); }

Pose3 scanner_in_scene(const Scene& s, Timestamp t) {
  return ego_at(s, t).world_vehicle * s.calib.ldmrs.pose();
}

Pose3 left_camera_in_scene(const Scene& s, Timestamp t) { return ego_at(s, t).world_vehicle; }

Eigen::Vector3d scene_to_utm(const Scene& s, const Eigen::Vector3d& p) {
  return {p.x() + s.origin_northing_m, p.y() + s.origin_easting_m, p.z() + s.ground_down_m};
}

// --- scenario building blocks -------------------------------------------------------------------

namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr double kPi = std::numbers::pi;

Primitive box(Vector3d centre, Vector3d size, Material m, Vector3f rgb, double yaw = 0.0) {
  Primitive p;
  p.kind = Primitive::Kind::kBox;
  p.centre_m = centre;
  p.half_m = size * 0.5;
  p.yaw_rad = yaw;
  p.material = m;
  p.rgb = rgb;
  return p;
}

/// A box standing on the ground: footprint centre (x, y), size (l, w, h), bottom at `lift` above.
Primitive ground_box(double x, double y, double l, double w, double h, Material m, Vector3f rgb,
                     double yaw = 0.0, double lift = 0.0) {
  return box(Vector3d(x, y, -(lift + h / 2.0)), Vector3d(l, w, h), m, rgb, yaw);
}

Primitive cylinder(double x, double y, double radius, double z_bottom_up, double z_top_up, Material m,
                   Vector3f rgb) {
  Primitive p;
  p.kind = Primitive::Kind::kCylinder;
  p.centre_m = Vector3d(x, y, -(z_bottom_up + z_top_up) / 2.0);
  p.half_m = Vector3d(radius, radius, (z_top_up - z_bottom_up) / 2.0);
  p.material = m;
  p.rgb = rgb;
  return p;
}

/// A thin straight bar between two body-frame points given as (x, y, height above ground), square
/// section `thick` — rotated about z only, so the bar's pitch is built from short steps.
void add_bar(std::vector<Primitive>& parts, Vector3d a, Vector3d b, double thick, Material m, Vector3f rgb) {
  const Vector3d d = b - a;
  const double horiz = std::hypot(d.x(), d.y());
  const double len = d.norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.08)));
  if (horiz < 1e-6) {
    parts.push_back(box(Vector3d(a.x(), a.y(), -(a.z() + b.z()) / 2.0),
                        Vector3d(thick, thick, std::abs(d.z()) + thick), m, rgb));
    return;
  }
  const double yaw = std::atan2(d.y(), d.x());
  for (int i = 0; i < steps; ++i) {
    const double f0 = static_cast<double>(i) / steps;
    const double f1 = static_cast<double>(i + 1) / steps;
    const Vector3d c = a + d * ((f0 + f1) / 2.0);
    const double seg_h = horiz / steps;
    const double seg_v = std::abs(d.z()) / steps;
    parts.push_back(box(Vector3d(c.x(), c.y(), -c.z()), Vector3d(seg_h + thick * 0.5, thick, seg_v + thick), m, rgb, yaw));
  }
}

class Builder {
 public:
  explicit Builder(Scene& s) : s_(s) {}
  SceneObject& add(ObjectClass cls, Pose2 pose, std::vector<Primitive> parts, double remission = 0.3) {
    SceneObject o;
    o.id = next_id_++;
    o.cls = cls;
    o.pose = pose;
    o.parts = std::move(parts);
    o.remission = remission;
    // Overall size from the parts (body frame extents).
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9, top = 0.0;
    for (const Primitive& p : o.parts) {
      const double r = p.kind == Primitive::Kind::kBox ? std::hypot(p.half_m.x(), p.half_m.y()) : p.half_m.x();
      const double rx = p.kind == Primitive::Kind::kBox && p.yaw_rad == 0.0 ? p.half_m.x() : r;
      const double ry = p.kind == Primitive::Kind::kBox && p.yaw_rad == 0.0 ? p.half_m.y() : r;
      min_x = std::min(min_x, p.centre_m.x() - rx);
      max_x = std::max(max_x, p.centre_m.x() + rx);
      min_y = std::min(min_y, p.centre_m.y() - ry);
      max_y = std::max(max_y, p.centre_m.y() + ry);
      top = std::max(top, -(p.centre_m.z() - p.half_m.z()));
    }
    double bound = 0.0;
    for (const Primitive& p : o.parts) {
      const double r = p.kind == Primitive::Kind::kBox ? std::hypot(p.half_m.x(), p.half_m.y()) : p.half_m.x();
      bound = std::max(bound, std::hypot(p.centre_m.x(), p.centre_m.y()) + r);
    }
    o.bound_radius_m = bound;
    o.length_m = max_x - min_x;
    o.width_m = max_y - min_y;
    o.height_m = top;
    s_.objects.push_back(std::move(o));
    return s_.objects.back();
  }

 private:
  Scene& s_;
  int next_id_ = 1;
};

Vector3f grey(float v) { return Vector3f(v, v, v); }

std::vector<Primitive> car_parts(double length, double width, double height, Vector3f paint) {
  std::vector<Primitive> parts;
  const double body_h = height * 0.55;
  parts.push_back(ground_box(0.0, 0.0, length, width, body_h, Material::kCarPaint, paint, 0.0, 0.18));
  parts.push_back(ground_box(-0.1 * length, 0.0, 0.55 * length, width * 0.9, height - body_h - 0.18,
                             Material::kGlass, grey(0.25F), 0.0, 0.18 + body_h));
  // Wheels (dark, slightly inside the body outline).
  for (double sx : {-0.32, 0.32}) {
    for (double sy : {-0.45, 0.45}) {
      parts.push_back(ground_box(sx * length, sy * width, 0.6, 0.2, 0.6, Material::kTyre, grey(0.08F)));
    }
  }
  return parts;
}

std::vector<Primitive> pedestrian_parts(Vector3f clothes) {
  std::vector<Primitive> parts;
  parts.push_back(ground_box(0.0, 0.0, 0.28, 0.40, 0.85, Material::kCloth, clothes * 0.6F));  // legs
  parts.push_back(ground_box(0.0, 0.0, 0.30, 0.46, 0.62, Material::kCloth, clothes, 0.0, 0.85));  // torso
  parts.push_back(cylinder(0.0, 0.0, 0.11, 1.47, 1.72, Material::kSkin, Vector3f(0.8F, 0.6F, 0.5F)));  // head
  return parts;
}

/// A bicycle along its body x: two wheels as rims of thin segments, frame tubes, saddle, bars.
std::vector<Primitive> bicycle_parts(Vector3f paint) {
  std::vector<Primitive> parts;
  const double wheel_r = 0.34;
  const double rim = 0.035;
  for (double cx : {-0.52, 0.52}) {
    const int n = 12;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2.0 * kPi * i / n;
      const double a1 = 2.0 * kPi * (i + 1) / n;
      add_bar(parts, Vector3d(cx + wheel_r * std::cos(a0), 0.0, wheel_r + wheel_r * std::sin(a0)),
              Vector3d(cx + wheel_r * std::cos(a1), 0.0, wheel_r + wheel_r * std::sin(a1)), rim,
              Material::kTyre, grey(0.05F));
    }
  }
  const Vector3d rear(-0.52, 0.0, wheel_r), front(0.52, 0.0, wheel_r);
  const Vector3d crank(-0.05, 0.0, 0.30), seat(-0.22, 0.0, 0.88), head(0.40, 0.0, 0.88);
  add_bar(parts, rear, crank, 0.035, Material::kMetal, paint);
  add_bar(parts, crank, seat, 0.04, Material::kMetal, paint);
  add_bar(parts, seat, head, 0.04, Material::kMetal, paint);
  add_bar(parts, crank, head, 0.045, Material::kMetal, paint);
  add_bar(parts, rear, seat, 0.03, Material::kMetal, paint);
  add_bar(parts, head, front, 0.035, Material::kMetal, paint);
  parts.push_back(box(Vector3d(-0.24, 0.0, -0.94), Vector3d(0.26, 0.12, 0.07), Material::kCloth, grey(0.1F)));  // saddle
  parts.push_back(box(Vector3d(0.42, 0.0, -1.02), Vector3d(0.05, 0.58, 0.04), Material::kMetal, grey(0.2F)));  // handlebar
  add_bar(parts, head, Vector3d(0.42, 0.0, 1.0), 0.035, Material::kMetal, paint);
  return parts;
}

/// Ego speed profile: a list of (duration, target speed) phases with constant acceleration in each.
struct Phase {
  double duration_s;
  double end_speed_mps;
};

void fill_straight_ego(Scene& s, double x0, double y0, double yaw, const std::vector<Phase>& phases,
                       double start_speed = 0.0) {
  EgoTrajectory& e = s.ego;
  const double dt = 0.005;
  double t = 0.0, dist = 0.0, v = start_speed;
  std::size_t k = 0;
  double phase_start = 0.0, phase_v0 = start_speed;
  const int n = static_cast<int>(std::ceil(s.duration_s / dt)) + 1;
  for (int i = 0; i < n; ++i) {
    t = i * dt;
    while (k < phases.size() && t > phase_start + phases[k].duration_s) {
      phase_start += phases[k].duration_s;
      phase_v0 = phases[k].end_speed_mps;
      ++k;
    }
    if (k < phases.size()) {
      const double f = (t - phase_start) / phases[k].duration_s;
      v = phase_v0 + (phases[k].end_speed_mps - phase_v0) * f;
    } else {
      v = phase_v0;
    }
    if (i > 0) dist += v * dt;  // v is piecewise linear: rectangle rule at 5 ms is ample
    e.t_s.push_back(t);
    e.x_m.push_back(x0 + dist * std::cos(yaw));
    e.y_m.push_back(y0 + dist * std::sin(yaw));
    e.yaw_rad.push_back(yaw);
    e.speed_mps.push_back(v);
  }
}

void apply_image_params(Scene& s, const ScenarioParams& p) {
  StereoModel& m = s.calib.stereo_model;
  if (p.image_width > 0 && p.image_height > 0) {
    const double sx = static_cast<double>(p.image_width) / m.width;
    const double sy = static_cast<double>(p.image_height) / m.height;
    m.fx_px *= sx;
    m.fy_px *= sy;
    m.cx_px = (m.cx_px + 0.5) * sx - 0.5;
    m.cy_px = (m.cy_px + 0.5) * sy - 0.5;
    m.width = p.image_width;
    m.height = p.image_height;
  }
}

void set_truth_extent_from_ego(Scene& s, double margin_m) {
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (std::size_t i = 0; i < s.ego.t_s.size(); ++i) {
    min_x = std::min(min_x, s.ego.x_m[i]);
    max_x = std::max(max_x, s.ego.x_m[i]);
    min_y = std::min(min_y, s.ego.y_m[i]);
    max_y = std::max(max_y, s.ego.y_m[i]);
  }
  const double r = s.truth_resolution_m;
  s.truth_min_x_m = std::floor((min_x - margin_m) / r) * r;
  s.truth_max_x_m = std::ceil((max_x + margin_m) / r) * r;
  s.truth_min_y_m = std::floor((min_y - margin_m) / r) * r;
  s.truth_max_y_m = std::ceil((max_y + margin_m) / r) * r;
}

// Road layout of the urban street (scene frame, the street runs north along +x):
//   y ∈ [−5.5, 5.5] carriageway (parking strips |y| ∈ [3.5, 5.5]), pavements |y| ∈ [5.5, 8.5],
//   building line |y| = 8.5. UK traffic: the ego drives north in the left lane (y = −1.6).
constexpr double kEgoLaneY = -1.6;
constexpr double kBuildingLine = 8.5;

Scene make_urban(std::uint64_t seed, const ScenarioParams& p) {
  Scene s;
  s.name = "urban";
  s.seed = seed;
  s.duration_s = p.duration_s > 0 ? p.duration_s : 35.0;
  apply_image_params(s, p);
  s.ego.pitch_rad = -0.01;  // slightly nose-down body attitude
  s.ego.roll_rad = 0.003;
  Rng rng(seed ^ 0x5eedC0FFEEULL);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * u01(rng); };

  // Ego: 3 s still in front of the truck and the gate, accelerate, cruise, brake for the zebra
  // crossing, 7 s standstill there (a pedestrian waits at the kerb, another crosses), go on.
  // (x0 chosen so that the first INS fix lies well inside the origin's kilometre square.)
  const double x0 = 250.0, y0 = 350.0 + kEgoLaneY;
  fill_straight_ego(s, x0, y0, 0.0,
                    {{3.0, 0.0}, {4.0, 6.0}, {5.0, 6.0}, {3.0, 0.0}, {7.0, 0.0}, {4.0, 6.0}, {1000.0, 6.0}});
  const double ego_stop_x = [&] {
    for (std::size_t i = 1; i < s.ego.t_s.size(); ++i) {
      if (s.ego.t_s[i] >= 15.5) return s.ego.x_m[i];
    }
    return s.ego.x_m.back();
  }();
  const double street_y = 350.0;  // road centre line (easting offset)
  const double end_x = s.ego.x_m.back();
  Builder b(s);

  // Buildings on both sides from 40 m behind the start to 60 m beyond the end.
  for (int side : {-1, 1}) {
    double x = x0 - 40.0;
    while (x < end_x + 60.0) {
      const double len = uni(9.0, 22.0);
      const double depth = uni(8.0, 14.0);
      const double height = uni(7.0, 16.0);
      const bool brick = u01(rng) < 0.55;
      const Vector3f col = brick ? Vector3f(static_cast<float>(uni(0.5, 0.65)), static_cast<float>(uni(0.28, 0.36)), 0.22F)
                                 : grey(static_cast<float>(uni(0.55, 0.8)));
      std::vector<Primitive> parts;
      parts.push_back(ground_box(0.0, 0.0, len, depth, height, brick ? Material::kBrick : Material::kPlaster, col));
      b.add(ObjectClass::kBuilding, Pose2{x + len / 2.0, street_y + side * (kBuildingLine + depth / 2.0), 0.0},
            std::move(parts), 0.4);
      x += len + (u01(rng) < 0.3 ? uni(2.0, 5.0) : 0.0);
    }
  }

  // Street lamps on both pavements every ~24 m.
  for (int side : {-1, 1}) {
    for (double x = x0 - 30.0 + (side > 0 ? 12.0 : 0.0); x < end_x + 50.0; x += 24.0) {
      b.add(ObjectClass::kPole, Pose2{x, street_y + side * 6.3, 0.0},
            {cylinder(0.0, 0.0, 0.09, 0.0, 6.0, Material::kMetal, grey(0.35F))}, 0.5);
    }
  }

  // The truck with its cab door open into the road, 7 m ahead of the start (left parking strip).
  // Door panel 1.25 … 2.30 m above the road: above every laser plane at that range (README).
  const double truck_front_x = x0 + 8.2;
  {
    std::vector<Primitive> parts;
    parts.push_back(ground_box(-4.4, 0.0, 5.6, 2.4, 3.0, Material::kPlaster, grey(0.85F), 0.0, 0.45));  // box body
    parts.push_back(ground_box(-0.9, 0.0, 1.8, 2.3, 2.0, Material::kCarPaint, Vector3f(0.2F, 0.3F, 0.6F), 0.0, 0.9));  // cab
    parts.push_back(ground_box(-0.9, 0.0, 1.6, 2.2, 0.5, Material::kMetal, grey(0.15F), 0.0, 0.4));  // cab base
    for (double wx : {-0.9, -3.2, -6.2}) {
      for (double wy : {-1.0, 1.0}) parts.push_back(ground_box(wx, wy, 0.9, 0.3, 0.9, Material::kTyre, grey(0.06F)));
    }
    b.add(ObjectClass::kVan, Pose2{truck_front_x, street_y - 4.8, 0.0}, std::move(parts), 0.4);
    // The driver's door (right side, UK): hinge at the front of the cab, opened 50° outwards.
    const double open = 50.0 * kPi / 180.0;
    const double door_w = 1.0;
    const Vector3d hinge(-0.15, 1.2, 0.0);
    const Vector3d mid = hinge + Vector3d(-std::cos(open) * door_w / 2.0, std::sin(open) * door_w / 2.0, 0.0);
    std::vector<Primitive> door;
    door.push_back(box(Vector3d(mid.x(), mid.y(), -(1.25 + 2.30) / 2.0), Vector3d(door_w, 0.08, 2.30 - 1.25),
                       Material::kCarPaint, Vector3f(0.2F, 0.3F, 0.6F), kPi - open));
    b.add(ObjectClass::kDoor, Pose2{truck_front_x, street_y - 4.8, 0.0}, std::move(door), 0.3);
  }

  // The raised barrier of a car-park entrance on the right, 8 m ahead: a post at the kerb and an arm
  // rising at 15° over the right lane, its lowest point 1.40 m above the road.
  {
    const double gx = x0 + 8.0;
    const double gy = street_y + 4.6;
    b.add(ObjectClass::kGatePost, Pose2{gx, gy, 0.0},
          {ground_box(0.0, 0.0, 0.3, 0.3, 1.25, Material::kMetal, Vector3f(0.8F, 0.1F, 0.1F))}, 0.5);
    std::vector<Primitive> arm;
    const double elev = 15.0 * kPi / 180.0;
    const double len = 3.6;
    const int n = 9;
    for (int i = 0; i < n; ++i) {
      const double f = (i + 0.5) / n;
      const double yy = -f * len * std::cos(elev);
      const double hh = 1.40 + 0.09 + f * len * std::sin(elev);
      const Vector3f col = (i % 2 == 0) ? Vector3f(0.9F, 0.9F, 0.9F) : Vector3f(0.85F, 0.1F, 0.1F);
      arm.push_back(box(Vector3d(0.0, yy, -hh), Vector3d(0.10, len * std::cos(elev) / n + 0.02, 0.18 + len * std::sin(elev) / n),
                        Material::kMetal, col));
    }
    b.add(ObjectClass::kGateArm, Pose2{gx, gy - 0.1, 0.0}, std::move(arm), 0.6);
  }

  // Parked cars on both parking strips, leaving the truck, the gate and the bicycles clear.
  const double bikes_x = ego_stop_x + 38.0;
  for (int side : {-1, 1}) {
    double x = x0 - 25.0;
    while (x < end_x + 40.0) {
      const double len = uni(3.9, 4.8);
      const bool clear_truck = side < 0 && x + len > truck_front_x - 10.0 && x < truck_front_x + 2.0;
      const bool clear_gate = side > 0 && x + len > x0 + 5.0 && x < x0 + 11.0;
      const bool clear_bikes = side > 0 && x + len > bikes_x - 5.0 && x < bikes_x + 4.0;
      const bool clear_crossing = x + len > ego_stop_x - 2.0 && x < ego_stop_x + 10.0;
      if (!clear_truck && !clear_gate && !clear_bikes && !clear_crossing && u01(rng) < 0.7) {
        const Vector3f paint(static_cast<float>(uni(0.1, 0.9)), static_cast<float>(uni(0.1, 0.9)),
                             static_cast<float>(uni(0.1, 0.9)));
        b.add(ObjectClass::kParkedCar, Pose2{x + len / 2.0, street_y + side * 4.5, 0.0},
              car_parts(len, uni(1.7, 1.85), uni(1.4, 1.6), paint), 0.35);
      }
      x += len + uni(0.8, 3.0);
    }
  }

  // Two bicycles parked in the right parking strip, side by side, ahead of the standstill.
  b.add(ObjectClass::kBicycle, Pose2{bikes_x, street_y + 4.1, 0.15}, bicycle_parts(Vector3f(0.1F, 0.5F, 0.9F)), 0.4);
  b.add(ObjectClass::kBicycle, Pose2{bikes_x + 1.2, street_y + 4.8, -0.1}, bicycle_parts(Vector3f(0.9F, 0.7F, 0.1F)), 0.4);

  // Pedestrians. P1 crosses the street far ahead while the ego accelerates.
  auto walker = [&](std::vector<ObjectKeyframe> kf, Vector3f clothes) {
    SceneObject& o = b.add(ObjectClass::kPedestrian, kf.front().pose, pedestrian_parts(clothes), 0.3);
    o.dynamic = true;
    o.trajectory = std::move(kf);
  };
  {
    const double px = x0 + 55.0;
    walker({{0.0, {px, street_y + 7.0, -kPi / 2}}, {1.0, {px, street_y + 7.0, -kPi / 2}},
            {11.0, {px, street_y - 7.0, -kPi / 2}}, {40.0, {px - 30.0, street_y - 7.0, kPi}}},
           Vector3f(0.7F, 0.2F, 0.2F));
  }
  // Zebra crossing 5 m ahead of the stopped camera. P2 waits at the right kerb all through the
  // standstill, then walks off along the pavement. P3 crosses in front of the waiting ego.
  const double zebra_x = ego_stop_x + 5.0;
  walker({{0.0, {zebra_x, street_y + 6.0, -kPi / 2}}, {24.5, {zebra_x, street_y + 6.0, -kPi / 2}},
          {26.0, {zebra_x + 1.0, street_y + 6.6, 0.0}}, {60.0, {zebra_x + 42.0, street_y + 6.6, 0.0}}},
         Vector3f(0.2F, 0.6F, 0.3F));
  walker({{0.0, {zebra_x + 0.6, street_y - 7.0, kPi / 2}}, {15.5, {zebra_x + 0.6, street_y - 7.0, kPi / 2}},
          {25.5, {zebra_x + 0.6, street_y + 7.0, kPi / 2}}, {60.0, {zebra_x + 35.0, street_y + 7.0, 0.0}}},
         Vector3f(0.3F, 0.3F, 0.7F));

  // An oncoming car in the right lane, passing the ego after the standstill.
  {
    const double v = 8.0;
    const double t_pass = 27.0;
    const double x_pass = [&] {
      for (std::size_t i = 0; i < s.ego.t_s.size(); ++i) {
        if (s.ego.t_s[i] >= t_pass) return s.ego.x_m[i];
      }
      return s.ego.x_m.back();
    }();
    std::vector<Primitive> parts = car_parts(4.5, 1.8, 1.5, Vector3f(0.8F, 0.8F, 0.1F));
    SceneObject& o = b.add(ObjectClass::kMovingCar, Pose2{}, std::move(parts), 0.4);
    o.dynamic = true;
    const double y = street_y + 1.8;
    o.trajectory = {{0.0, {x_pass + v * t_pass, y, kPi}}, {60.0, {x_pass + v * (t_pass - 60.0), y, kPi}}};
  }

  set_truth_extent_from_ego(s, 30.0);
  s.truth_min_y_m = street_y - 25.0;
  s.truth_max_y_m = street_y + 25.0;
  s.truth_min_x_m = std::floor((x0 - 20.0) / s.truth_resolution_m) * s.truth_resolution_m;
  s.truth_max_x_m = std::ceil((end_x + 50.0) / s.truth_resolution_m) * s.truth_resolution_m;
  return s;
}

/// Flat road, ego standing still at the origin; one object ahead given by `obj`.
Scene make_still(const std::string& name, std::uint64_t seed, const ScenarioParams& p, double default_duration) {
  Scene s;
  s.name = name;
  s.seed = seed;
  s.duration_s = p.duration_s > 0 ? p.duration_s : default_duration;
  apply_image_params(s, p);
  fill_straight_ego(s, 250.0, 350.0, 0.0, {{1000.0, 0.0}});
  return s;
}

Scene make_wall(std::uint64_t seed, const ScenarioParams& p) {
  Scene s = make_still("wall", seed, p, 1.0);
  const double d = p.distance_m > 0 ? p.distance_m : 15.0;
  Builder b(s);
  b.add(ObjectClass::kWall, Pose2{250.0 + d + 0.25, 350.0, 0.0},
        {ground_box(0.0, 0.0, 0.5, 60.0, 12.0, Material::kWallTexture, grey(0.7F))}, 0.5);
  s.truth_min_x_m = 240.0;
  s.truth_max_x_m = 250.0 + d + 10.0;
  s.truth_min_y_m = 320.0;
  s.truth_max_y_m = 380.0;
  return s;
}

Scene make_box(std::uint64_t seed, const ScenarioParams& p) {
  Scene s = make_still("box", seed, p, 1.0);
  const double d = p.distance_m > 0 ? p.distance_m : 20.0;
  Builder b(s);
  b.add(ObjectClass::kBox, Pose2{250.0 + d + 0.8, 350.0, 0.0},
        {ground_box(0.0, 0.0, 1.6, 1.6, 1.5, Material::kWallTexture, Vector3f(0.6F, 0.5F, 0.4F))}, 0.5);
  s.truth_min_x_m = 240.0;
  s.truth_max_x_m = 250.0 + d + 20.0;
  s.truth_min_y_m = 330.0;
  s.truth_max_y_m = 370.0;
  return s;
}

Scene make_empty(std::uint64_t seed, const ScenarioParams& p) {
  Scene s;
  s.name = "empty";
  s.seed = seed;
  s.duration_s = p.duration_s > 0 ? p.duration_s : 3.0;
  apply_image_params(s, p);
  fill_straight_ego(s, 250.0, 350.0, 0.0, {{1000.0, 3.0}}, 3.0);
  set_truth_extent_from_ego(s, 20.0);
  return s;
}

}  // namespace

std::vector<std::string> scenario_names() { return {"urban", "wall", "box", "empty"}; }

Scene make_scenario(const std::string& name, std::uint64_t seed, const ScenarioParams& params) {
  if (name == "urban") return make_urban(seed, params);
  if (name == "wall") return make_wall(seed, params);
  if (name == "box") return make_box(seed, params);
  if (name == "empty") return make_empty(seed, params);
  throw std::invalid_argument("unknown scenario '" + name + "' (known: urban, wall, box, empty)");
}

}  // namespace evigrid::sim
