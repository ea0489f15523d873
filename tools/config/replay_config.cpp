// Config sections `replay` (drivers/replay/replay_config.hpp) and `poses` (evigrid/pose_track.hpp).
#include <cmath>

#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_replay(ConfigNode node, drivers::replay::ReplayConfig& out) {
  node.get("calibration_dir", out.calibration_dir);
  node.get("realtime", out.realtime);
  node.get("speed", out.speed, 1e-3, 1e3);
  node.get("start_s", out.start_s, 0.0, 1e7);
  node.get("end_s", out.end_s, 0.0, 1e7);
  if (out.end_s > 0.0 && out.end_s <= out.start_s) node.fail("end_s", "must be after start_s (or 0: the end)");
  static const std::vector<std::pair<std::string, PixelFormat>> formats = {
      {"bayer_gbrg", PixelFormat::kBayerGB8}, {"bayer_grbg", PixelFormat::kBayerGR8},
      {"bayer_rggb", PixelFormat::kBayerRG8}, {"bayer_bggr", PixelFormat::kBayerBG8},
      {"mono", PixelFormat::kMono8}};
  std::string format;
  std::vector<std::string> names;
  for (const auto& [name, f] : formats) {
    names.push_back(name);
    if (f == out.stereo_format) format = name;
  }
  node.get_choice("stereo_format", format, names);
  for (const auto& [name, f] : formats) {
    if (name == format) out.stereo_format = f;
  }
  node.get("ins_gap_warn_s", out.ins_gap_warn_s, 0.001, 3600.0);
  node.get("odometry_from_vo", out.odometry_from_vo);
  node.get("odometry_from_can", out.odometry_from_can);
  node.finish();
}

void read_poses(ConfigNode node, PoseTrackParams& out) {
  double max_gap_s = to_seconds(out.max_gap);
  node.get("max_gap_s", max_gap_s, 0.001, 60.0);
  out.max_gap = seconds_to_micros(max_gap_s);
  node.get("require_good_solution", out.require_good_solution);
  node.get("dead_reckoning", out.dead_reckoning);
  node.get("yaw_rate_left_positive", out.yaw_rate_left_positive);
  node.finish();
}

}  // namespace evigrid::config
