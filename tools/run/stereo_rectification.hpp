// The rectification the config asks for, built once at start-up by the composition root (evigrid
// run and replay): OpenCV maps from a stereo calibration file (live cameras), or the RobotCar
// distortion LUTs named in the config. The core only applies the maps (ImagePreparer::rectify).
#pragma once

#include "tools/run/mapping_session.hpp"

namespace evigrid::cli {

/// With stereo.image.rectification = maps: stereo.image.calibration → cv::stereoRectify +
/// cv::initUndistortRectifyMap into sensors.maps, and the rectified camera (f, principal point,
/// baseline) replaces stereo.camera's; or stereo.image.lut_left/lut_right → the LUT planes.
/// Either replaces maps already in `sensors` (a log's own LUTs). Returns false (sensors untouched)
/// when the config names neither. Throws std::runtime_error naming the file (and its key).
bool apply_configured_rectification(SensorSetup& sensors);

}  // namespace evigrid::cli
