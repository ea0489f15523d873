// A small RobotCar-format log written with the record driver, for the replay mapping and soak
// tests: INS 50 Hz driving north, LD-MRS 12.5 Hz seeing a wall, textured stereo 16 Hz (160 x 120).
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/record/robotcar_writer.hpp"
#include "tools/config/config.hpp"

namespace evigrid::cli::test {

namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1'500'000'000'000'000;  // [us]
constexpr double kN0 = 5'700'123.0, kE0 = 620'456.0;
constexpr double kSpeed = 4.0;  // [m/s] north

/// Variations of the small log (the defaults give the plain one).
struct LogVariant {
  /// INS rows with gap_from_us < t < gap_to_us (offsets from kT0) are left out: an INS gap.
  std::int64_t gap_from_us = 0;
  std::int64_t gap_to_us = 0;
  /// Write vo/vo.csv: one row per stereo pair after the first (the motion since the previous pair).
  bool vo = false;
};

/// 2 s: INS 50 Hz, LD-MRS 12.5 Hz seeing a wall 30 m north of the start, stereo 16 Hz.
inline fs::path write_log(const fs::path& dir, const LogVariant& variant = {}) {
  fs::remove_all(dir);
  drivers::record::RobotcarWriter w(dir);
  drivers::record::write_robotcar_calibration(dir);
  cv::RNG rng(42);
  cv::Mat left(120, 160, CV_8UC1), right(120, 160, CV_8UC1);
  std::int64_t ti = 0, tl = 5'000, ts = 11'000;
  const std::int64_t end = 2'000'000;
  while (std::min({ti, tl, ts}) <= end) {
    const std::int64_t t = std::min({ti, tl, ts});
    const double sec = static_cast<double>(t) * 1e-6;
    if (t == ti && t > variant.gap_from_us && t < variant.gap_to_us) {
      ti += 20'000;  // left out: the INS gap
    } else if (t == ti) {
      InsPose p;
      p.stamp = from_micros(kT0 + t);
      p.northing_m = kN0 + kSpeed * sec;
      p.easting_m = kE0;
      w.write_ins(p);
      ti += 20'000;
    } else if (t == tl) {
      std::vector<Eigen::Vector3d> pts;
      const double d = 30.0 - kSpeed * sec - 1.5;  // wall distance ahead of the scanner
      for (int k = -40; k <= 40; ++k) {
        const double a = k * M_PI / 180.0;
        const double x = d, y = d * std::tan(a);
        const double h = std::hypot(x, y);
        pts.emplace_back(x, y, h * std::tan(0.4 * M_PI / 180.0));  // layer at -0.4 deg
      }
      w.write_ldmrs(from_micros(kT0 + t), pts);
      tl += 80'000;
    } else {
      rng.fill(left, cv::RNG::UNIFORM, 0, 255);
      right.setTo(0);
      left.colRange(8, 160).copyTo(right.colRange(0, 152));
      w.write_stereo(from_micros(kT0 + t), left, right);
      if (variant.vo && t > 11'000) {
        // Straight north at kSpeed: the stereo (vehicle) frame moves 0.25 m forward per pair.
        w.write_vo(from_micros(kT0 + t), from_micros(kT0 + t - 62'500), {kSpeed * 0.0625, 0.0, 0.0, 0.0, 0.0, 0.0});
      }
      ts += 62'500;
    }
  }
  w.close();
  return dir;
}

/// The config the small log needs (its image size).
inline config::Config small_config() {
  config::Config cfg = config::default_config();
  cfg.pipeline.stereo_max_width = 160;
  cfg.pipeline.stereo_max_height = 120;
  cfg.stereo.camera.width = 160;
  cfg.stereo.camera.height = 120;
  cfg.replay.stereo_format = PixelFormat::kMono8;
  return cfg;
}

}  // namespace evigrid::cli::test
