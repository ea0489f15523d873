// Writes the stereo model's intermediate images (the seed's Fig. 3) as PNGs, for
// `evigrid replay --debug-stereo` and the README. The core renders them (StereoProcessor::
// debug_images(), no file access); this is the file side.
#pragma once

#include <filesystem>
#include <string>

#include "evigrid/stereo_processor.hpp"

namespace evigrid::output {

/// Writes DIR/<stem>_{left,disparity,ground,obstacles,v_disparity,u_disparity,figure}.png
/// (DIR is created). Returns the number of files written; throws std::runtime_error naming the
/// file that could not be written.
int write_stereo_debug(const StereoDebugImages& images, const std::filesystem::path& dir, const std::string& stem);

}  // namespace evigrid::output
