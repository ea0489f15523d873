// Config section `stereo`: the stereo camera geometry, image preparation, disparity and the
// evidential stereo model (include/evigrid/stereo_params.hpp). Every value is range-checked here
// so that a bad one names file, line and key.
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "drivers/common/distortion_lut.hpp"
#include "evigrid/stereo_prepare.hpp"
#include "tools/config/sections.hpp"

namespace evigrid::config {

namespace {

void read_stereo_camera(ConfigNode node, StereoCamera& c) {
  node.get("width", c.width, 16, 8192);
  node.get("height", c.height, 16, 8192);
  node.get("f_px", c.f_px, 1.0, 1e5);
  node.get("cx_px", c.cx_px, -1e4, 1e4);
  node.get("cy_px", c.cy_px, -1e4, 1e4);
  node.get("baseline_m", c.baseline_m, 0.01, 5.0);
  node.get("nominal_height_m", c.nominal_height_m, 0.1, 10.0);
  node.get("nominal_pitch_rad", c.nominal_pitch_rad, -0.5, 0.5);
  std::vector<double> ext(c.extrinsics_xyzrpy.begin(), c.extrinsics_xyzrpy.end());
  node.get_list("extrinsics", ext);
  if (ext.size() != 6) node.fail("extrinsics", "expected 6 values: x y z roll pitch yaw [m, rad]");
  for (std::size_t i = 0; i < 6; ++i) {
    if (!std::isfinite(ext[i])) node.fail("extrinsics", "non-finite value");
    c.extrinsics_xyzrpy[i] = ext[i];
  }
  c.camera_to_vehicle = pose_from_xyzrpy(ext[0], ext[1], ext[2], ext[3], ext[4], ext[5]);
  node.finish();
}

/// A path of the config file relative to its folder; one given by --set, as any path on the
/// command line, relative to the working folder (left as it is).
std::string config_relative(const ConfigNode& node, const std::string& key, const std::string& value) {
  const std::filesystem::path path(value);
  if (value.empty() || !path.is_relative() || !node.override_of(key).empty()) return value;
  return (std::filesystem::path(node.file()).parent_path() / path).lexically_normal().string();
}

/// stereo.image.lut_left / lut_right: both or neither, only with rectification: maps, and each a
/// file of 2·width·height float64 values (the RobotCar layout), checked here so that a wrong or
/// missing file stops the run at start-up naming the key; the composition root loads them.
void read_lut_paths(ConfigNode& node, ImagePrepParams& p, const StereoCamera& camera) {
  const bool left = !p.lut_left_path.empty();
  const bool right = !p.lut_right_path.empty();
  if (!left && !right) return;
  const char* given = left ? "lut_left" : "lut_right";
  if (p.rectification != Rectification::kMaps) node.fail(given, "needs rectification: maps (else the LUT is not used)");
  if (left != right) {
    node.fail(left ? "lut_right" : "lut_left",
              std::string("missing: ") + given + " is set, and the two cameras need a distortion LUT each");
  }
  p.lut_left_path = config_relative(node, "lut_left", p.lut_left_path);
  p.lut_right_path = config_relative(node, "lut_right", p.lut_right_path);
  const std::uintmax_t expected = drivers::distortion_lut_bytes(cv::Size(camera.width, camera.height));
  for (const auto& [key, file] : {std::pair<const char*, const std::string*>{"lut_left", &p.lut_left_path},
                                  std::pair<const char*, const std::string*>{"lut_right", &p.lut_right_path}}) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(*file, ec);
    if (ec) node.fail(key, *file + ": cannot read the distortion LUT: " + ec.message());
    if (size != expected) {
      node.fail(key, *file + ": " + std::to_string(size) + " bytes; a distortion LUT of stereo.camera width x height = " +
                         std::to_string(camera.width) + " x " + std::to_string(camera.height) + " holds 2 x " +
                         std::to_string(camera.width) + " x " + std::to_string(camera.height) + " float64 values, " +
                         std::to_string(expected) + " bytes");
    }
  }
}

void read_stereo_image(ConfigNode node, ImagePrepParams& p, const StereoCamera& camera) {
  static const std::vector<std::string> patterns = {"auto", "mono", "gbrg", "grbg", "rggb", "bggr"};
  std::string pattern = patterns[static_cast<std::size_t>(p.pattern)];
  node.get_choice("bayer_pattern", pattern, patterns);
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    if (patterns[i] == pattern) p.pattern = static_cast<BayerPattern>(i);
  }
  std::string rect = p.rectification == Rectification::kNone ? "none" : "maps";
  node.get_choice("rectification", rect, {"none", "maps"});
  p.rectification = rect == "none" ? Rectification::kNone : Rectification::kMaps;
  node.get("scale", p.scale, 0.125, 1.0);
  node.get("lut_left", p.lut_left_path);
  node.get("lut_right", p.lut_right_path);
  node.get("calibration", p.calibration_path);
  if (!p.calibration_path.empty()) {
    if (p.rectification != Rectification::kMaps) node.fail("calibration", "needs rectification: maps");
    if (!p.lut_left_path.empty() || !p.lut_right_path.empty()) {
      node.fail("calibration", "give either calibration or lut_left/lut_right, not both");
    }
    // A relative path is relative to the config file's folder (a calibration kept beside it); one
    // given by --set, to the working folder, as any path on the command line.
    p.calibration_path = config_relative(node, "calibration", p.calibration_path);
    // Loaded here once so that a bad file stops the run at start-up, naming the config key and
    // the calibration file's own key; the composition root builds the maps from it.
    StereoCalibration calib;
    try {
      calib = load_stereo_calibration(p.calibration_path);
    } catch (const std::runtime_error& e) {
      node.fail("calibration", e.what());
    }
    if (calib.width != camera.width || calib.height != camera.height) {
      node.fail("calibration", p.calibration_path + ": image_width x image_height = " + std::to_string(calib.width) +
                                   " x " + std::to_string(calib.height) + " differs from stereo.camera width x height = " +
                                   std::to_string(camera.width) + " x " + std::to_string(camera.height));
    }
  } else {
    read_lut_paths(node, p, camera);
  }
  node.finish();
}

void read_stereo_disparity(ConfigNode node, DisparityParams& p) {
  std::string m = p.matcher == MatcherKind::kBlockMatching ? "bm"
                  : p.matcher == MatcherKind::kOpenCvBlockMatching ? "opencv_bm"
                                                                    : "sgbm";
  node.get_choice("matcher", m, {"bm", "opencv_bm", "sgbm"});
  p.matcher = m == "bm"          ? MatcherKind::kBlockMatching
              : m == "opencv_bm" ? MatcherKind::kOpenCvBlockMatching
                                 : MatcherKind::kSemiGlobal;
  node.get("num_disparities", p.num_disparities, 16, 256);
  if (p.num_disparities % 16 != 0) node.fail("num_disparities", "must be a multiple of 16");
  node.get("block_size", p.block_size, 5, 255);
  if (p.block_size % 2 == 0) node.fail("block_size", "must be odd");
  node.get("sgbm_block_size", p.sgbm_block_size, 1, 31);
  if (p.sgbm_block_size % 2 == 0) node.fail("sgbm_block_size", "must be odd");
  node.get("uniqueness_ratio", p.uniqueness_ratio, 0, 100);
  node.get("texture_threshold", p.texture_threshold, 0, 10000);
  node.get("speckle_window", p.speckle_window, 0, 10000);
  node.get("speckle_range", p.speckle_range, 0, 64);
  node.get("prefilter_cap", p.prefilter_cap, 1, 63);
  node.get("sgbm_p1", p.sgbm_p1, 0, 1000000);
  node.get("sgbm_p2", p.sgbm_p2, 0, 1000000);
  if (p.sgbm_p1 > 0 && p.sgbm_p2 > 0 && p.sgbm_p2 <= p.sgbm_p1) node.fail("sgbm_p2", "must exceed sgbm_p1");
  node.get("sgbm_3way", p.sgbm_3way);
  node.finish();
}

void read_stereo_model(ConfigNode node, StereoModelParams& p, int num_disparities) {
  node.get("min_texture_stddev", p.min_texture_stddev, 0.0, 128.0);
  node.get("min_valid_fraction", p.min_valid_fraction, 0.0, 1.0);
  node.get("roi_top_frac", p.roi_top_frac, 0.0, 1.0);
  node.get("roi_bottom_frac", p.roi_bottom_frac, 0.0, 1.0);
  if (p.roi_bottom_frac <= p.roi_top_frac) node.fail("roi_bottom_frac", "must exceed roi_top_frac");
  node.get("vdisp_min_count", p.vdisp_min_count, 1, 100000);
  node.get("ransac_iterations", p.ransac_iterations, 1, 100000);
  node.get("ransac_tolerance_px", p.ransac_tolerance_px, 0.1, 16.0);
  int seed = static_cast<int>(p.ransac_seed);
  node.get("ransac_seed", seed, 0, 2147483647);
  p.ransac_seed = static_cast<std::uint32_t>(seed);
  node.get("min_inlier_frac", p.min_inlier_frac, 0.0, 1.0);
  node.get("max_height_dev_m", p.max_height_dev_m, 0.0, 10.0);
  node.get("max_pitch_dev_rad", p.max_pitch_dev_rad, 0.0, 0.5);
  node.get("min_height_m", p.min_height_m, 0.0, 10.0);
  node.get("max_height_m", p.max_height_m, 0.0, 50.0);
  if (p.max_height_m <= p.min_height_m) node.fail("max_height_m", "must exceed min_height_m");
  node.get("udisp_min_disparity", p.udisp_min_disparity, 1, 255);
  node.get("udisp_max_disparity", p.udisp_max_disparity, 1, 255);
  if (p.udisp_max_disparity < p.udisp_min_disparity) {
    node.fail("udisp_max_disparity", "must be at least udisp_min_disparity");
  }
  if (p.udisp_max_disparity >= num_disparities) {
    node.fail("udisp_max_disparity", "must be below stereo.disparity.num_disparities (" +
                                         std::to_string(num_disparities) + ")");
  }
  node.get("udisp_min_count", p.udisp_min_count, 1, 100000);
  node.get("udisp_merge_px", p.udisp_merge_px, 0.0, 1.0);
  node.get("sigma_u_px", p.sigma_u_px, 0.01, 1000.0);
  node.get("sigma_d_px", p.sigma_d_px, 0.01, 100.0);
  node.get("window_forward_cells", p.window_forward_cells, 1, 63);
  if (p.window_forward_cells % 2 == 0) node.fail("window_forward_cells", "must be odd");
  node.get("window_lateral_cells", p.window_lateral_cells, 1, 63);
  if (p.window_lateral_cells % 2 == 0) node.fail("window_lateral_cells", "must be odd");
  node.get("alpha_a", p.alpha_a, 0.0, 100.0);
  node.get("confidence", p.confidence, 0.0, 1.0);
  node.get("max_range_m", p.max_range_m, 1.0, 500.0);
  node.get("laser_band", p.use_laser_band);
  node.get("hidden_max_in_band_frac", p.hidden_max_in_band_frac, 0.0, 1.0);
  node.get("hidden_below_band", p.hidden_below_band);
  node.get("free_space", p.free_space);
  node.get("free_confidence", p.free_confidence, 0.0, 1.0);
  node.get("free_margin_px", p.free_margin_px, 0.0, 16.0);
  node.get("free_min_rays", p.free_min_rays, 1, 100000);
  node.get("peak_spread", p.peak_spread);
  node.get("see_through_slices", p.see_through_slices, 0, kMaxSeeThroughSlices);
  node.get("see_through_margin_px", p.see_through_margin_px, 0.0, 16.0);
  node.finish();
}

}  // namespace

void read_stereo(ConfigNode node, StereoParams& out) {
  read_stereo_camera(node.child("camera"), out.camera);
  read_stereo_image(node.child("image"), out.image, out.camera);
  read_stereo_disparity(node.child("disparity"), out.disparity);
  read_stereo_model(node.child("model"), out.model, out.disparity.num_disparities);
  node.finish();
}

}  // namespace evigrid::config
