// The whole configuration: YAML parsed once, here at the edge, into validated immutable structs
// that are handed down. Nothing below tools/ reads a config file.
//
// Each section's struct lives with the code it configures (a core, driver or pipeline header);
// its reader lives in tools/config/<section>_config.cpp and is called from read_config().
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "drivers/can/can_config.hpp"
#include "drivers/ldmrs/ldmrs_config.hpp"
#include "drivers/replay/replay_config.hpp"
#include "evigrid/pose_track.hpp"
#include "evigrid/global_map.hpp"
#include "evigrid/laser_model.hpp"
#include "evigrid/lifelong.hpp"
#include "evigrid/sensor_fusion.hpp"
#include "drivers/gige/camera_config.hpp"
#include "evigrid/stereo_params.hpp"
#include "pipeline/pipeline_config.hpp"
#include "tools/config/config_node.hpp"
#include "tools/record/record_config.hpp"
#include "tools/eval/eval.hpp"
#include "tools/sim/sim_options.hpp"
#include "tools/output/output_config.hpp"

namespace evigrid::config {

/// Settings that apply to the whole run.
struct GeneralConfig {
  std::string log_level = "info";  // trace, debug, info, warn, error, off
  int threads = 0;                 // 0: all cores
};

struct Config {
  std::string source = "(built-in defaults)";  // file the config came from
  GeneralConfig general;
  drivers::ldmrs::LdmrsConfig ldmrs;
  record::RecordConfig record;
  // Sections are added here by their owners, e.g. `laser::LaserModelParams laser;`.
  drivers::gige::CameraConfig camera;
  drivers::can::CanConfig can;
  drivers::replay::ReplayConfig replay;
  PoseTrackParams poses;
  eval::EvalParams eval;
  pipeline::PipelineConfig pipeline;
  StereoParams stereo;
  GridParams grid;
  LaserModelParams laser;
  FusionParams fusion;
  TemporalParams temporal;
  LifelongParams lifelong;
  sim::SimOptions sim;
  output::OutputConfig output;
};

/// Reads every section of `root` into `cfg` (starting from cfg's values as defaults) and
/// refuses unknown keys.
void read_config(ConfigNode& root, Config& cfg);

/// The built-in defaults (what an absent config file means).
Config default_config();
/// Loads a config file over the defaults. Throws ConfigError naming file, line and key.
Config load_config(const std::filesystem::path& file);
/// As load_config, with the command line's --set overrides over the file's values
/// (parse_override(); an error in one of their keys names the argument).
Config load_config(const std::filesystem::path& file, const std::vector<Override>& overrides);
/// The built-in defaults with the --set overrides over them (default_config() when none).
Config defaults_with(const std::vector<Override>& overrides);

}  // namespace evigrid::config
