// `evigrid run --out DIR`: the mapping part with live drivers (LD-MRS over TCP, the GigE stereo
// head, SocketCAN odometry), each enabled by its flag. Live mode: drivers never wait; under
// overload the oldest frame of a stream is dropped and counted. Runs until SIGINT/SIGTERM or
// --duration; then the frames in flight finish and OUT is written.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "tools/config/config.hpp"
#include "tools/output/run_manifest.hpp"

namespace evigrid::cli {

struct LiveMapOptions {
  std::filesystem::path out_dir;
  std::optional<std::string> ldmrs;   // HOST[:PORT] (overrides ldmrs.host/port)
  std::optional<std::string> camera;  // LEFT,RIGHT device ids (overrides camera.left/right)
  std::optional<std::string> can;     // interface (overrides can.interface)
  double duration_s = 0.0;            // 0: until a signal
  std::optional<std::filesystem::path> map_file;  // --map: continue a saved map
  /// OUT/run.yaml and OUT/config.yaml, written once the inputs (--map above all) are loaded and
  /// checked: a refused input leaves OUT as it was. Empty: none (the bench).
  std::optional<output::RunManifest> manifest;
};

int map_live(const config::Config& cfg, const LiveMapOptions& options);

}  // namespace evigrid::cli
