// Time in evigrid: one clock for sensor data (microseconds since the Unix epoch, RobotCar's unit)
// and one monotonic clock for latency stamps. Never a bare double for time.
#pragma once

#include <chrono>
#include <cstdint>

namespace evigrid {

using Micros = std::chrono::microseconds;
/// A sensor or message time: microseconds since 1970-01-01 00:00:00 UTC.
using Timestamp = std::chrono::time_point<std::chrono::system_clock, Micros>;
/// A latency stamp: steady, only differences are meaningful.
using MonoTime = std::chrono::steady_clock::time_point;

constexpr Timestamp from_micros(std::int64_t us) { return Timestamp{Micros{us}}; }
constexpr std::int64_t to_micros(Timestamp t) { return t.time_since_epoch().count(); }
/// Seconds as double, for math only (dt in models), never for storing a time.
constexpr double to_seconds(Micros d) { return static_cast<double>(d.count()) * 1e-6; }
inline Micros seconds_to_micros(double s) {
  return Micros{static_cast<std::int64_t>(s * 1e6 + (s >= 0 ? 0.5 : -0.5))};
}
inline MonoTime mono_now() { return std::chrono::steady_clock::now(); }

}  // namespace evigrid
