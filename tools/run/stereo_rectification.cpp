// Rectification maps from the config (see stereo_rectification.hpp).
#include "tools/run/stereo_rectification.hpp"

#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "drivers/common/distortion_lut.hpp"
#include "evigrid/stereo_prepare.hpp"

namespace evigrid::cli {

bool apply_configured_rectification(SensorSetup& sensors) {
  StereoParams& st = sensors.stereo;
  const ImagePrepParams& img = st.image;
  if (img.rectification != Rectification::kMaps) return false;
  if (!img.calibration_path.empty()) {
    const StereoCalibration calib = load_stereo_calibration(img.calibration_path);
    if (calib.width != st.camera.width || calib.height != st.camera.height) {
      throw std::runtime_error(img.calibration_path + ": image_width x image_height = " + std::to_string(calib.width) +
                               " x " + std::to_string(calib.height) + " differs from stereo.camera " +
                               std::to_string(st.camera.width) + " x " + std::to_string(st.camera.height));
    }
    StereoCamera rectified = st.camera;
    sensors.maps = maps_from_calibration(calib, rectified);
    st.camera = rectified;  // width/height, f, principal point, baseline of the rectified pair
    spdlog::info("stereo: rectification maps from {} (rectified f = {:.2f} px, c = ({:.2f}, {:.2f}) px, baseline {:.4f} m)",
                 img.calibration_path, rectified.f_px, rectified.cx_px, rectified.cy_px, rectified.baseline_m);
    return true;
  }
  if (!img.lut_left_path.empty() || !img.lut_right_path.empty()) {
    if (img.lut_left_path.empty() || img.lut_right_path.empty()) {
      throw std::runtime_error("stereo.image: lut_left and lut_right must both name a distortion LUT");
    }
    RemapTables maps;
    const cv::Size size(st.camera.width, st.camera.height);
    drivers::read_distortion_lut(img.lut_left_path, size, maps.left_x, maps.left_y);
    drivers::read_distortion_lut(img.lut_right_path, size, maps.right_x, maps.right_y);
    sensors.maps = std::move(maps);
    spdlog::info("stereo: rectification maps from the LUTs {} and {}", img.lut_left_path, img.lut_right_path);
    return true;
  }
  return false;
}

}  // namespace evigrid::cli
