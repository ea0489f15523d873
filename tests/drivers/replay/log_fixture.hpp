// Small RobotCar-format logs written by the tests (through the real writer) into a temp folder.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>

#include "drivers/record/robotcar_writer.hpp"
#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid::testing {

inline constexpr std::int64_t kT0us = 1'400'000'000'000'000;  // 2014-05-13, like RobotCar's logs

/// A temp folder removed on destruction.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name) {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("evigrid_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

/// The points of scan k: one point per layer, at a range that depends on k and the layer.
inline std::vector<Eigen::Vector3d> fixture_points(int k) {
  std::vector<Eigen::Vector3d> pts;
  for (int layer = 0; layer < kLdmrsLayerCount; ++layer) {
    const double r = 5.0 + k + 0.5 * layer;
    const double el = kLdmrsLayerElevationRad[static_cast<std::size_t>(layer)];
    const double az = 0.1 * (layer - 1.5);
    pts.emplace_back(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az), -r * std::sin(el));
  }
  return pts;
}

/// Pixels of pair k (left when !right).
inline cv::Mat fixture_image(int k, bool right, cv::Size size = {16, 12}) {
  cv::Mat img(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      img.at<unsigned char>(y, x) = static_cast<unsigned char>((x * 7 + y * 13 + k * 31 + (right ? 5 : 0)) & 0xFF);
    }
  }
  return img;
}

/// INS row k at 50 Hz, driving north-east at about 5 m/s with yaw slowly turning.
inline InsPose fixture_ins(int k) {
  InsPose p;
  p.stamp = from_micros(kT0us + 20'000LL * k);
  p.northing_m = 5735834.25 + 0.07 * k;
  p.easting_m = 620153.5 + 0.03 * k;
  p.down_m = -111.25;
  p.vel_north_mps = 3.5;
  p.vel_east_mps = 1.5;
  p.roll_rad = 0.001 * k;
  p.pitch_rad = -0.002;
  p.yaw_rad = 0.4 + 0.01 * k;
  return p;
}

struct FixtureSpec {
  int scans = 5;        // LD-MRS at 12.5 Hz (80 ms), starting at t0 + 10 ms
  int pairs = 6;        // stereo at 16 Hz (62.5 ms), starting at t0 + 5 ms
  int ins_rows = 30;    // INS at 50 Hz (20 ms), starting at t0
  bool calibration = true;
};

inline std::int64_t fixture_scan_us(int k) { return kT0us + 10'000 + 80'000LL * k; }
inline std::int64_t fixture_pair_us(int k) { return kT0us + 5'000 + 62'500LL * k; }

inline void write_fixture_log(const std::filesystem::path& dir, const FixtureSpec& spec = {}) {
  drivers::record::RobotcarWriter w(dir);
  for (int k = 0; k < spec.ins_rows; ++k) w.write_ins(fixture_ins(k));
  for (int k = 0; k < spec.scans; ++k) w.write_ldmrs(from_micros(fixture_scan_us(k)), fixture_points(k));
  for (int k = 0; k < spec.pairs; ++k) {
    w.write_stereo(from_micros(fixture_pair_us(k)), fixture_image(k, false), fixture_image(k, true));
  }
  w.close();
  if (spec.calibration) drivers::record::write_robotcar_calibration(dir);
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// True when some diagnostic contains every one of `parts`.
inline bool has_diagnostic(const std::vector<std::string>& diags, std::initializer_list<std::string> parts) {
  for (const std::string& d : diags) {
    bool all = true;
    for (const std::string& p : parts) all = all && d.find(p) != std::string::npos;
    if (all) return true;
  }
  return false;
}

}  // namespace evigrid::testing
