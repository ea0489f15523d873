// The simulated drive, written to disk. Rendering of pair k overlaps with writing pair k−1 (PNG
// encoding is the other big cost), so both cores stay busy; the output does not depend on that
// overlap: every sensor draws from its own seeded stream in time order.
#include "tools/sim/simulate.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "drivers/record/robotcar_writer.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/truth.hpp"

namespace evigrid::sim {

namespace {

namespace rc = drivers::robotcar;

// Sensor clocks: offsets so that streams rarely share a timestamp [µs].
constexpr std::int64_t kInsPeriodUs = 20000;
constexpr std::int64_t kLdmrsOffsetUs = 3000;
constexpr std::int64_t kStereoOffsetUs = 1000;

InsPose ins_at(const Scene& s, std::int64_t t_us) {
  const Pose3 ins_ext = s.calib.ins.pose();
  auto world_ins = [&](std::int64_t tu) { return Pose3(ego_at(s, from_micros(tu)).world_vehicle * ins_ext); };
  const Pose3 p = world_ins(t_us);
  const Pose3 a = world_ins(t_us - 10000);
  const Pose3 b = world_ins(t_us + 10000);
  const Eigen::Matrix3d r = p.linear();
  InsPose out;
  out.stamp = from_micros(t_us);
  const Eigen::Vector3d utm = scene_to_utm(s, p.translation());
  out.northing_m = utm.x();
  out.easting_m = utm.y();
  out.down_m = utm.z();
  // R = Rz(yaw)·Ry(pitch)·Rx(roll).
  out.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  out.pitch_rad = -std::asin(std::clamp(r(2, 0), -1.0, 1.0));
  out.roll_rad = std::atan2(r(2, 1), r(2, 2));
  const Eigen::Vector3d v = (b.translation() - a.translation()) / 0.02;
  out.vel_north_mps = v.x();
  out.vel_east_mps = v.y();
  out.vel_down_mps = v.z();
  out.solution_good = true;
  return out;
}

/// One batch written on a thread of its own while the next pair renders. A plain thread, so that
/// its start and join order the batch for ThreadSanitizer as well (it cannot see libtbb's task
/// hand-over). wait() joins and rethrows what the write threw.
class BackgroundWrite {
 public:
  BackgroundWrite() = default;
  BackgroundWrite(const BackgroundWrite&) = delete;
  BackgroundWrite& operator=(const BackgroundWrite&) = delete;
  ~BackgroundWrite() {
    if (thread_.joinable()) thread_.join();
  }

  template <class F>
  void start(F write) {
    wait();
    thread_ = std::thread([this, write] {
      try {
        write();
      } catch (...) {
        error_ = std::current_exception();
      }
    });
  }

  void wait() {
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace

Scene scene_from_options(const SimOptions& o) {
  ScenarioParams p;
  p.duration_s = o.duration_s;
  p.image_width = o.image_width;
  p.image_height = o.image_height;
  Scene s = make_scenario(o.scenario, o.seed, p);
  s.calib.ldmrs_model.range_noise_m = o.range_noise_m;
  s.calib.ldmrs_model.dropout = o.dropout;
  s.calib.stereo_model.noise_sigma = o.image_noise;
  s.truth_ranges = o.truth_ranges;
  if (o.truth_resolution_m != s.truth_resolution_m) {
    const double r = o.truth_resolution_m;
    s.truth_resolution_m = r;
    s.truth_min_x_m = std::floor(s.truth_min_x_m / r) * r;
    s.truth_min_y_m = std::floor(s.truth_min_y_m / r) * r;
    s.truth_max_x_m = std::ceil(s.truth_max_x_m / r) * r;
    s.truth_max_y_m = std::ceil(s.truth_max_y_m / r) * r;
  }
  return s;
}

SimSummary write_simulation(const Scene& scene, const std::filesystem::path& out_dir, int png_compression,
                            const SimProgress& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  drivers::record::RobotcarWriter::Options wo;
  wo.png_compression = png_compression;
  wo.utm_zone = scene.utm_zone;
  wo.utm_band = scene.utm_band;
  // A folder holding an earlier simulated drive (evigrid sim run again into it): that drive goes,
  // its ground truth with it, so no file of it is left to be taken for this one's.
  wo.replace_existing = true;
  {
    std::error_code ec;
    std::filesystem::remove_all(out_dir / "ground_truth", ec);
    if (ec) throw std::runtime_error((out_dir / "ground_truth").string() + ": cannot remove the earlier drive's truth: " + ec.message());
  }
  drivers::record::RobotcarWriter writer(out_dir, wo);
  drivers::record::write_robotcar_calibration(out_dir, scene.calib.ldmrs, scene.calib.ins, left_camera_model(scene),
                                              right_camera_model(scene));

  const std::int64_t t0 = to_micros(scene.start);
  const auto dur_us = static_cast<std::int64_t>(std::llround(scene.duration_s * 1e6));
  const auto ldmrs_period = static_cast<std::int64_t>(std::llround(1e6 / scene.calib.ldmrs_model.rate_hz));
  const auto stereo_period = static_cast<std::int64_t>(std::llround(1e6 / scene.calib.stereo_model.rate_hz));
  const auto ins_period = static_cast<std::int64_t>(std::llround(1e6 / scene.calib.ins_rate_hz));
  (void)kInsPeriodUs;

  Rng laser_rng(scene.seed * 0x9E3779B97F4A7C15ULL + 1);
  Rng camera_rng(scene.seed * 0x9E3779B97F4A7C15ULL + 2);
  TruthAccumulator truth(scene);
  SimSummary summary;

  std::int64_t next_ins = 0, next_ldmrs = kLdmrsOffsetUs;
  std::uint64_t ldmrs_seq = 0, stereo_seq = 0;
  std::deque<InsPose> pending_ins;
  std::deque<LaserScan> pending_scans;
  LaserScan scan;
  LaserTruth laser_truth;
  StereoTruth stereo_truth;
  StereoPair pairs[2];

  // Simulates INS rows and scans up to (excluding) time `until_us` relative to the start.
  auto advance_to = [&](std::int64_t until_us) {
    while (true) {
      const bool ins_due = next_ins <= dur_us && next_ins < until_us;
      const bool scan_due = next_ldmrs <= dur_us && next_ldmrs < until_us;
      if (!ins_due && !scan_due) break;
      if (ins_due && (!scan_due || next_ins <= next_ldmrs)) {
        pending_ins.push_back(ins_at(scene, t0 + next_ins));
        next_ins += ins_period;
      } else {
        const Timestamp t = from_micros(t0 + next_ldmrs);
        simulate_ldmrs(scene, t, laser_rng, scan, &laser_truth);
        scan.seq = ldmrs_seq++;
        scan.scan_number = static_cast<std::uint32_t>(scan.seq);
        truth.add_scan(t, scan, laser_truth);
        summary.ldmrs_points += scan.points.size();
        pending_scans.push_back(scan);
        next_ldmrs += ldmrs_period;
      }
    }
  };
  std::deque<InsPose> batch_ins;
  std::deque<LaserScan> batch_scans;
  auto flush_batch = [&](const StereoPair* pair) {
    for (const InsPose& p : batch_ins) writer.write_ins(p);
    for (const LaserScan& s : batch_scans) writer.write_ldmrs(s);
    if (pair != nullptr) writer.write_stereo(*pair);
  };
  BackgroundWrite background;  // after what it writes: on unwinding it joins before they go

  int k = 0;
  for (std::int64_t ts = kStereoOffsetUs; ts <= dur_us; ts += stereo_period, ++k) {
    advance_to(ts + 1);
    StereoPair& pair = pairs[k % 2];
    render_stereo(scene, from_micros(t0 + ts), camera_rng, pair, &stereo_truth);
    pair.seq = stereo_seq++;
    truth.add_stereo(pair.stamp, stereo_truth, /*stride=*/4);
    background.wait();
    batch_ins.swap(pending_ins);
    pending_ins.clear();
    batch_scans.swap(pending_scans);
    pending_scans.clear();
    background.start([&flush_batch, &pair] { flush_batch(&pair); });
    ++summary.stereo_pairs;
    if (progress) progress(static_cast<double>(ts) / static_cast<double>(std::max<std::int64_t>(1, dur_us)), ts * 1e-6);
  }
  background.wait();
  advance_to(dur_us + 1);
  batch_ins.swap(pending_ins);
  batch_scans.swap(pending_scans);
  flush_batch(nullptr);
  writer.close();
  truth.write(out_dir / "ground_truth");

  summary.ldmrs_scans = writer.ldmrs_count();
  summary.ins_rows = writer.ins_count();
  for (const ObstacleTruth& o : truth.obstacles()) {
    ++summary.obstacles;
    if (!o.dynamic && o.laser_hits == 0 && o.height_band != 0) ++summary.obstacles_never_hit;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (progress) progress(1.0, scene.duration_s);
  return summary;
}

}  // namespace evigrid::sim
