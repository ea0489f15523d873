// Ground-truth accumulation and writing (format: tools/sim/README.md and the team notes).
#include "tools/sim/truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "evigrid/stereo_params.hpp"
#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

void write_text(const std::filesystem::path& file, const std::string& text) {
  output::write_file_atomic(file, std::span<const char>(text.data(), text.size()));
}

void write_png(const std::filesystem::path& file, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", img, buf)) throw std::runtime_error(file.string() + ": PNG encoding failed");
  output::write_file_atomic(file, std::span<const char>(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::string fmt(const char* f, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

}  // namespace

TruthAccumulator::TruthAccumulator(const Scene& scene) : scene_(scene) {
  const double r = scene.truth_resolution_m;
  width_ = std::max(1, static_cast<int>(std::lround((scene.truth_max_x_m - scene.truth_min_x_m) / r)));
  height_ = std::max(1, static_cast<int>(std::lround((scene.truth_max_y_m - scene.truth_min_y_m) / r)));
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  static_id_.assign(n, 0);
  moving_id_.assign(n, 0);
  seen_.assign(n, 0);
  last_frame_.assign(n, 0);
  last_seen_s_.assign(n, -1e9);
  seen_moving_s_.assign(n, 0.0F);
  vacated_s_.assign(n, -std::numeric_limits<double>::infinity());
  seen_vacated_.assign(n, 0);
  for (const SceneObject& o : scene.objects) {
    ObstacleTruth t;
    t.id = o.id;
    t.cls = o.cls;
    t.dynamic = o.dynamic;
    obstacles_.push_back(t);
    double lo = 1e9, hi = -1e9;
    for (const Primitive& p : o.parts) {
      lo = std::min(lo, -(p.centre_m.z() + p.half_m.z()));
      hi = std::max(hi, -(p.centre_m.z() - p.half_m.z()));
    }
    min_up_m_.push_back(lo);
    max_up_m_.push_back(hi);
  }
  // Static footprints, then the cells every moving object covers at 10 Hz.
  for (const SceneObject& o : scene.objects) {
    if (o.dynamic) continue;
    rasterise(o, o.pose, [&](long c) { static_id_[static_cast<std::size_t>(c)] = static_cast<std::uint16_t>(o.id); });
  }
  // A cell is vacated one sample step after the last sample that covers it.
  constexpr double kStep = 0.1;
  for (const SceneObject& o : scene.objects) {
    if (!o.dynamic) continue;
    for (int k = 0; k * kStep <= scene.duration_s + 1e-9; ++k) {
      const double t = k * kStep;
      rasterise(o, object_pose(o, t), [&](long c) {
        const auto i = static_cast<std::size_t>(c);
        vacated_s_[i] = std::max(vacated_s_[i], t + kStep);
        moving_id_[i] = static_cast<std::uint16_t>(o.id);
      });
    }
  }
}

long TruthAccumulator::cell_of(double x_m, double y_m) const {
  const double r = scene_.truth_resolution_m;
  const double fx = std::floor((x_m - scene_.truth_min_x_m) / r);
  const double fy = std::floor((y_m - scene_.truth_min_y_m) / r);
  if (!(fx >= 0 && fy >= 0 && fx < width_ && fy < height_)) return -1;
  return static_cast<long>(fy) * width_ + static_cast<long>(fx);
}

void TruthAccumulator::rasterise(const SceneObject& o, const Pose2& pose, const std::function<void(long)>& f) const {
  // Sample each part's footprint densely (spacing a quarter cell, at least two samples across), so
  // thin parts (a door, a bicycle tube) still mark every cell they cross.
  const double step = scene_.truth_resolution_m / 4.0;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  for (const Primitive& p : o.parts) {
    const double hx = p.half_m.x();
    const double hy = p.kind == Primitive::Kind::kBox ? p.half_m.y() : p.half_m.x();
    const int nx = std::max(2, static_cast<int>(std::ceil(2.0 * hx / step)) + 1);
    const int ny = std::max(2, static_cast<int>(std::ceil(2.0 * hy / step)) + 1);
    const double pc = std::cos(p.yaw_rad), ps = std::sin(p.yaw_rad);
    for (int i = 0; i < nx; ++i) {
      const double a = -hx + 2.0 * hx * i / (nx - 1);
      for (int j = 0; j < ny; ++j) {
        const double b = -hy + 2.0 * hy * j / (ny - 1);
        if (p.kind == Primitive::Kind::kCylinder && a * a + b * b > hx * hx * 1.0001) continue;
        const double bx = p.centre_m.x() + (p.kind == Primitive::Kind::kBox ? pc * a - ps * b : a);
        const double by = p.centre_m.y() + (p.kind == Primitive::Kind::kBox ? ps * a + pc * b : b);
        const long cell = cell_of(pose.x_m + c * bx - s * by, pose.y_m + s * bx + c * by);
        if (cell >= 0) f(cell);
      }
    }
  }
}

double TruthAccumulator::speed_factor_at(Timestamp t) const {
  return std::min(1.0, std::abs(ego_at(scene_, t).speed_mps) / kTruthReferenceSpeedMps);
}

void TruthAccumulator::mark_seen(long cell, std::uint32_t frame, double t_s, double speed_factor, int seen_id) {
  if (cell < 0) return;
  const auto i = static_cast<std::size_t>(cell);
  if (last_frame_[i] == frame) return;
  last_frame_[i] = frame;
  if (seen_[i] < 65535) ++seen_[i];
  if (moving_id_[i] != 0 && t_s >= vacated_s_[i] && seen_vacated_[i] < 65535) ++seen_vacated_[i];
  if (seen_id != kSeesAll && static_id_[i] != 0 && seen_id != static_id_[i]) return;
  const double gap = std::clamp(t_s - last_seen_s_[i], 0.0, kTruthMaxCellGapS);
  last_seen_s_[i] = t_s;
  seen_moving_s_[i] += static_cast<float>(gap * speed_factor);
}

void TruthAccumulator::add_scan(Timestamp t, const LaserScan& scan, const LaserTruth& truth) {
  const std::uint32_t frame = ++frame_;
  const double now_s = scene_time_s(scene_, t);
  const double speed = speed_factor_at(t);
  const Pose3 scanner = scanner_in_scene(scene_, t);
  const Eigen::Vector3d o = scanner.translation();
  const double r = scene_.truth_resolution_m;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LaserPoint& lp = scan.points[i];
    const Eigen::Vector3d local(lp.x_m, lp.y_m, lp.z_m);
    const double range = local.norm();
    if (!std::isfinite(range)) continue;
    const bool within = range <= scene_.truth_ranges.laser_m;
    // An echo beyond the range the mapping uses observes only its ray up to that range (and hits nothing).
    const Eigen::Vector3d p = scanner * (within ? local : Eigen::Vector3d(local * (scene_.truth_ranges.laser_m / range)));
    const int id = i < truth.object_id.size() ? truth.object_id[i] : kGroundId;
    if (within && id > 0 && static_cast<std::size_t>(id - 1) < obstacles_.size()) {
      ++obstacles_[static_cast<std::size_t>(id - 1)].laser_hits;
    }
    // The 2-D ray to the hit is observed free space, the hit cell (nudged into the surface) observed.
    const Eigen::Vector2d a(o.x(), o.y());
    const Eigen::Vector2d b(p.x(), p.y());
    const double len = (b - a).norm();
    const int n = static_cast<int>(len / (r * 0.5));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k) / std::max(1, n));
      mark_seen(cell_of(q.x(), q.y()), frame, now_s, speed, /*seen_id=*/0);
    }
    const Eigen::Vector2d dir = len > 1e-9 ? Eigen::Vector2d((b - a) / len) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d in = b + dir * 0.03;
    if (within) mark_seen(cell_of(in.x(), in.y()), frame, now_s, speed, std::max(0, id));
  }
  // Height band of each obstacle whose reference point lies in the fan (within its reach).
  const LdmrsModel& m = scene_.calib.ldmrs_model;
  const Pose3 inv = scanner.inverse();
  const double t_s = scene_time_s(scene_, t);
  for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
    const SceneObject& obj = scene_.objects[k];
    ObstacleTruth& ot = obstacles_[k];
    if (ot.laser_hits > 0) ot.height_band |= kBandWithin;
    const Pose2 pose = object_pose(obj, t_s);
    const Eigen::Vector3d ps = inv * Eigen::Vector3d(pose.x_m, pose.y_m, 0.0);
    const double az = std::atan2(ps.y(), ps.x()) * 180.0 / kPi;
    const double rh = std::hypot(pose.x_m - o.x(), pose.y_m - o.y());
    if (az < m.azimuth_min_deg || az > m.azimuth_max_deg || rh > m.max_range_m || rh < 0.5) continue;
    double band_lo = 1e9, band_hi = -1e9;
    for (int layer : {0, 3}) {
      const double el = m.layer_elevation_deg[static_cast<std::size_t>(layer)] * kPi / 180.0;
      const double azr = az * kPi / 180.0;
      const Eigen::Vector3d d = scanner.linear() * Eigen::Vector3d(std::cos(el) * std::cos(azr), std::cos(el) * std::sin(azr), -std::sin(el));
      const double dxy = std::hypot(d.x(), d.y());
      const double up = -(o.z() + rh * d.z() / dxy);
      band_lo = std::min(band_lo, up);
      band_hi = std::max(band_hi, up);
    }
    if (min_up_m_[k] < band_lo) ot.height_band |= kBandBelow;
    if (max_up_m_[k] > band_hi) ot.height_band |= kBandAbove;
    if (max_up_m_[k] >= band_lo && min_up_m_[k] <= band_hi) ot.height_band |= kBandWithin;
  }
}

void TruthAccumulator::add_stereo(Timestamp t, const StereoTruth& truth, int stride) {
  const auto near_m = static_cast<float>(scene_.truth_ranges.stereo_near_m);
  const auto far_m = static_cast<float>(scene_.truth_ranges.stereo_far_m);
  const std::uint32_t frame = ++frame_;
  const double now_s = scene_time_s(scene_, t);
  const double speed = speed_factor_at(t);
  const Pose3 cam = left_camera_in_scene(scene_, t);
  const StereoModel& m = scene_.calib.stereo_model;
  // Rows outside the stereo model's region of interest are never matched: they observe nothing.
  const RoiRows roi = roi_rows(scene_.truth_ranges.stereo_roi_top_frac, scene_.truth_ranges.stereo_roi_bottom_frac,
                               truth.depth_m.rows);
  for (int v = stride / 2; v < truth.depth_m.rows; v += stride) {
    if (v < roi.begin || v >= roi.end) continue;
    for (int u = stride / 2; u < truth.depth_m.cols; u += stride) {
      const float depth = truth.depth_m.at<float>(v, u);
      if (depth <= 0.0F || depth < near_m || depth > far_m) continue;
      const Eigen::Vector3d d(1.0, (u - m.cx_px) / m.fx_px, (v - m.cy_px) / m.fy_px);
      const Eigen::Vector3d p = cam * (d * (depth + 0.03));
      mark_seen(cell_of(p.x(), p.y()), frame, now_s, speed);
    }
  }
}

std::vector<std::uint8_t> TruthAccumulator::labels() const {
  std::vector<std::uint8_t> out(seen_.size(), 0);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (seen_[i] == 0) continue;
    out[i] = static_id_[i] != 0 ? 2 : moving_id_[i] != 0 ? 3 : 1;
  }
  return out;
}

void TruthAccumulator::write(const std::filesystem::path& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create folder: " + ec.message());

  output::RasterGeometry g;
  g.resolution_m = scene_.truth_resolution_m;
  g.origin_northing_m = scene_.origin_northing_m + scene_.truth_min_x_m;
  g.origin_easting_m = scene_.origin_easting_m + scene_.truth_min_y_m;
  g.width = width_;
  g.height = height_;
  output::write_geometry_json(dir / "truth_geometry.json", g);

  std::vector<std::uint8_t> lab = labels();
  write_png(dir / "truth_labels.png", cv::Mat(height_, width_, CV_8UC1, lab.data()));
  std::vector<std::uint16_t> ids(static_id_.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_id_[i] != 0 ? static_id_[i] : moving_id_[i];
  write_png(dir / "truth_obstacle_ids.png", cv::Mat(height_, width_, CV_16UC1, ids.data()));
  std::vector<std::uint16_t> seen = seen_;
  write_png(dir / "truth_seen_frames.png", cv::Mat(height_, width_, CV_16UC1, seen.data()));
  std::vector<std::uint16_t> moving_ms(seen_moving_s_.size());
  for (std::size_t i = 0; i < moving_ms.size(); ++i) {
    moving_ms[i] = static_cast<std::uint16_t>(std::min(65535.0, std::round(1000.0 * seen_moving_s_[i])));
  }
  write_png(dir / "truth_seen_moving_ms.png", cv::Mat(height_, width_, CV_16UC1, moving_ms.data()));
  std::vector<std::uint16_t> vacated = seen_vacated_;
  write_png(dir / "truth_seen_vacated_frames.png", cv::Mat(height_, width_, CV_16UC1, vacated.data()));

  std::ostringstream obs;
  obs << "id,class,dynamic,height_band,laser_hits\n";
  for (const ObstacleTruth& o : obstacles_) {
    obs << o.id << ',' << class_name(o.cls) << ',' << (o.dynamic ? 1 : 0) << ',' << static_cast<int>(o.height_band)
        << ',' << o.laser_hits << '\n';
  }
  write_text(dir / "obstacles.csv", obs.str());

  std::ostringstream objs;
  objs << "t_us,id,class,northing_m,easting_m,yaw_rad,length_m,width_m,height_m\n";
  for (std::int64_t k = 0;; ++k) {
    const double t = 0.1 * static_cast<double>(k);
    if (t > scene_.duration_s + 1e-9) break;
    const std::int64_t t_us = to_micros(scene_.start) + k * 100000;
    for (const SceneObject& o : scene_.objects) {
      if (!o.dynamic) continue;
      const Pose2 p = object_pose(o, t);
      objs << t_us << ',' << o.id << ',' << class_name(o.cls) << ','
           << fmt("%.3f,%.3f,%.5f,%.2f,%.2f,%.2f", p.x_m + scene_.origin_northing_m, p.y_m + scene_.origin_easting_m,
                  p.yaw_rad, o.length_m, o.width_m, o.height_m)
           << '\n';
    }
  }
  write_text(dir / "objects.csv", objs.str());

  std::ostringstream veh;
  veh << "t_us,northing_m,easting_m,down_m,roll_rad,pitch_rad,yaw_rad,speed_mps\n";
  for (std::int64_t k = 0;; ++k) {
    const std::int64_t t_us = to_micros(scene_.start) + k * 20000;
    if (static_cast<double>(k) * 0.02 > scene_.duration_s + 1e-9) break;
    const EgoState e = ego_at(scene_, from_micros(t_us));
    const Eigen::Vector3d utm = scene_to_utm(scene_, e.world_vehicle.translation());
    const Pose2 p2 = to_pose2(e.world_vehicle);
    veh << t_us << ',' << fmt("%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.3f", utm.x(), utm.y(), utm.z(), scene_.ego.roll_rad,
                              scene_.ego.pitch_rad, p2.yaw_rad, e.speed_mps)
        << '\n';
  }
  write_text(dir / "vehicle.csv", veh.str());

  std::ostringstream readme;
  readme << "Ground truth of the simulated drive '" << scene_.name << "' (seed " << scene_.seed << ", "
         << scene_.duration_s << " s), written by `evigrid sim`.\n\n"
         << "Rasters (read with numpy/OpenCV alone; cv2.imread(f, cv2.IMREAD_UNCHANGED)):\n"
            "  truth_geometry.json  {\"frame\":\"utm_ned\",\"x_axis\":\"northing\",\"y_axis\":\"easting\",\n"
            "                        \"resolution_m\":R,\"origin_northing_m\":N0,\"origin_easting_m\":E0,\"width\":W,\"height\":H}\n"
            "                       Arrays have shape (H, W) indexed [iy, ix]; cell (iy, ix) covers northing\n"
            "                       [N0+ix*R, N0+(ix+1)*R) and easting [E0+iy*R, E0+(iy+1)*R).\n"
            "  truth_labels.png     uint8: 0 never observed or outside, 1 free, 2 static occupied (footprint of\n"
            "                       a static obstacle), 3 occupied by a moving object at some time and never static.\n"
            "                       'Observed' means: crossed by or hit by a simulated LD-MRS ray (2-D projection,\n"
            "                       any layer) within "
         << scene_.truth_ranges.laser_m
         << " m of the scanner (the mapping's laser.max_range_m:\n"
            "                       a farther echo observes only its ray up to that range, and is no hit), or seen by\n"
            "                       the left camera at a depth of "
         << scene_.truth_ranges.stereo_near_m << " to " << scene_.truth_ranges.stereo_far_m
         << " m (the depths the stereo model's U-disparity\n"
            "                       counts: udisp_max/min_disparity, stereo.model.max_range_m; every 4th pixel) in\n"
            "                       the image rows from "
         << scene_.truth_ranges.stereo_roi_top_frac << " to " << scene_.truth_ranges.stereo_roi_bottom_frac
         << " of its height (stereo.model.roi_top/bottom_frac).\n"
            "  truth_obstacle_ids.png uint16: the static obstacle id per cell; where there is none, the id of the\n"
            "                       (last) moving object that covered the cell; 0 none. Independent of observation.\n"
            "  truth_seen_frames.png uint16: number of sensor frames (LD-MRS scans + stereo frames) that\n"
            "                       observed the cell.\n"
            "  truth_seen_moving_ms.png uint16: milliseconds the cell was in view, counted as the life-long\n"
            "                       accumulator counts them at its defaults: each observing frame adds the time since\n"
            "                       the cell's previous observing frame (at most 250 ms) times min(1, ego speed / 3 m/s),\n"
            "                       so standing still adds nothing; a laser ray whose 2-D path crosses a static\n"
            "                       obstacle's cell without hitting it (passing over or under) adds nothing there\n"
            "                       (at most 65535).\n"
            "  truth_seen_vacated_frames.png uint16: on cells a moving object covered (label 3, or a static\n"
            "                       obstacle's cell it crossed), the number of sensor frames that observed the cell\n"
            "                       after the last moving object had left it for good (0: no sensor saw it empty\n"
            "                       again, so no evidence could have told a mapper that it emptied).\n\n"
            "Tables (CSV with a header line):\n"
            "  obstacles.csv  id,class,dynamic,height_band,laser_hits — one row per obstacle. height_band is a\n"
            "                 bit mask relative to the LD-MRS planes at the obstacle's range whenever its reference\n"
            "                 point was inside the scanner's fan: 1 a part below the lowest plane, 2 within the\n"
            "                 planes (also set whenever it was hit), 4 a part above the highest plane. The planes\n"
            "                 rise with range (ldmrs.txt pitches the scanner up), so this is range dependent.\n"
            "                 laser_hits = simulated LD-MRS points (all layers, all scans) on the obstacle;\n"
            "                 0 means no layer ever hit it.\n"
            "  objects.csv    t_us,id,class,northing_m,easting_m,yaw_rad,length_m,width_m,height_m — every\n"
            "                 moving object at 10 Hz (position of its reference point; yaw 0 north, clockwise).\n"
            "  vehicle.csv    t_us,northing_m,easting_m,down_m,roll_rad,pitch_rad,yaw_rad,speed_mps — the true\n"
            "                 pose of the vehicle frame (= left stereo camera, x forward, y right, z down) at 50 Hz.\n\n"
         << "Grid: " << width_ << " x " << height_ << " cells of " << scene_.truth_resolution_m << " m, origin northing "
         << fmt("%.3f", g.origin_northing_m) << ", easting " << fmt("%.3f", g.origin_easting_m) << ".\n";
  write_text(dir / "README.txt", readme.str());
}

}  // namespace evigrid::sim
