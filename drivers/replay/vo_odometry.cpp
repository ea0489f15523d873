// vo.csv rows to odometry (see vo_odometry.hpp).
#include "drivers/replay/vo_odometry.hpp"

#include <cmath>

namespace evigrid::drivers::replay {

VoOdometry odometry_from_vo(std::span<const VoRow> rows, bool yaw_rate_left_positive) {
  VoOdometry out;
  out.odometry.reserve(rows.size());
  for (const VoRow& r : rows) {
    const std::int64_t dt_us = to_micros(r.source) - to_micros(r.destination);
    const robotcar::XyzRpy& m = r.relative;
    if (dt_us <= 0 || !std::isfinite(m.x_m) || !std::isfinite(m.y_m) || !std::isfinite(m.yaw_rad)) {
      if (out.skipped++ == 0) out.first_skipped_line = r.line;
      continue;
    }
    const double dt = 1e-6 * static_cast<double>(dt_us);
    const double chord = std::hypot(m.x_m, m.y_m);
    Odometry o;
    o.stamp = r.source;
    o.seq = out.odometry.size();
    o.speed_mps = (m.x_m < 0.0 ? -chord : chord) / dt;
    o.yaw_rate_radps = (yaw_rate_left_positive ? -m.yaw_rad : m.yaw_rad) / dt;
    out.odometry.push_back(o);
  }
  return out;
}

}  // namespace evigrid::drivers::replay
