// Scan sources of the LD-MRS emulator (see scan_source.hpp).
#include "tools/emulator/scan_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "drivers/replay/robotcar_reader.hpp"
#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid::emulator {

using drivers::ldmrs::WirePoint;

namespace {

class RoomScene final : public ScanSource {
 public:
  void scan(std::uint64_t index, std::int16_t start_ticks, std::int16_t end_ticks, int step_ticks,
            std::vector<WirePoint>& out) override {
    out.clear();
    const double cx = 8.0;
    const double cy = 6.0 - 0.1 * static_cast<double>(index % 120);  // DIN: y left
    const double radius = 0.4;
    const int step = std::max(step_ticks, 1);
    // The beam sweeps from the start angle (left) to the end angle (right), §6.5.
    for (int t = start_ticks; t >= end_ticks; t -= step) {
      const double h = drivers::ldmrs::angle_from_ticks(t);
      const double ux = std::cos(h);
      const double uy = std::sin(h);
      double d = std::numeric_limits<double>::infinity();
      if (ux > 0) d = std::min(d, 25.0 / ux);
      if (ux < 0) d = std::min(d, -5.0 / ux);
      if (uy > 0) d = std::min(d, 10.0 / uy);
      if (uy < 0) d = std::min(d, -8.0 / uy);
      std::uint16_t width_cm = 40;
      const double b = ux * cx + uy * cy;
      const double disc = b * b - (cx * cx + cy * cy - radius * radius);
      if (disc >= 0.0 && b - std::sqrt(disc) > 0.0 && b - std::sqrt(disc) < d) {
        d = b - std::sqrt(disc);
        width_cm = 20;
      }
      for (int layer = 0; layer < kLdmrsLayerCount; ++layer) {
        const double e = kLdmrsLayerElevationRad[static_cast<std::size_t>(layer)];
        WirePoint w;
        w.layer = static_cast<std::uint8_t>(layer);
        w.angle_ticks = static_cast<std::int16_t>(t);
        w.distance_cm = static_cast<std::uint16_t>(std::lround(std::min(d / std::cos(e), 655.0) * 100.0));
        w.echo_width_cm = width_cm;
        out.push_back(w);
      }
    }
  }
};

class LogSource final : public ScanSource {
 public:
  explicit LogSource(const std::filesystem::path& dir) {
    drivers::replay::RobotcarLog log = drivers::replay::RobotcarLog::open(dir);
    LaserScan s;
    for (std::size_t i = 0; i < log.ldmrs_stamps().size(); ++i) {
      if (log.read_ldmrs(i, s) != drivers::replay::ReadStatus::kOk) continue;
      std::vector<WirePoint> pts;
      pts.reserve(s.points.size());
      for (const LaserPoint& p : s.points) {
        WirePoint w = drivers::ldmrs::to_wire_point(p.x_m, p.y_m, p.z_m);
        if (w.distance_cm == 0 || w.distance_cm == 65535) continue;
        w.echo_width_cm = static_cast<std::uint16_t>(std::lround(p.echo_width_m * 100.0F));
        pts.push_back(w);
      }
      scans_.push_back(std::move(pts));
    }
    if (scans_.empty()) throw std::runtime_error("no readable LD-MRS scan in " + dir.string());
  }
  void scan(std::uint64_t index, std::int16_t, std::int16_t, int, std::vector<WirePoint>& out) override {
    const auto& s = scans_[index % scans_.size()];
    out.assign(s.begin(), s.end());
  }

 private:
  std::vector<std::vector<WirePoint>> scans_;  // loaded once: the emulator streams from memory
};

}  // namespace

std::unique_ptr<ScanSource> make_room_scene() { return std::make_unique<RoomScene>(); }

std::unique_ptr<ScanSource> make_log_source(const std::filesystem::path& log_dir) {
  return std::make_unique<LogSource>(log_dir);
}

std::unique_ptr<ScanSource> make_scan_source(const std::string& scene, const std::filesystem::path& log_dir) {
  if (!log_dir.empty()) return make_log_source(log_dir);
  if (scene == "room") return make_room_scene();
  throw std::invalid_argument("unknown emulator scene '" + scene + "' (known: room)");
}

}  // namespace evigrid::emulator
