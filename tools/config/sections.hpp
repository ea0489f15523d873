// Section readers. Each owner adds one line here and its reader in <section>_config.cpp.
#pragma once

#include "tools/config/config.hpp"

#include <cmath>

namespace evigrid::config {

/// Calls every section reader below on root.child("<section>").
void read_sections(ConfigNode& root, Config& cfg);

void read_ldmrs(ConfigNode node, drivers::ldmrs::LdmrsConfig& out);
void read_record(ConfigNode node, record::RecordConfig& out);

void read_camera(ConfigNode node, drivers::gige::CameraConfig& out);

void read_stereo(ConfigNode node, StereoParams& out);
void read_can(ConfigNode node, drivers::can::CanConfig& out);
void read_replay(ConfigNode node, drivers::replay::ReplayConfig& out);
void read_poses(ConfigNode node, PoseTrackParams& out);
void read_eval(ConfigNode node, eval::EvalParams& out);
void read_pipeline(ConfigNode node, pipeline::PipelineConfig& out);
void read_grid(ConfigNode node, GridParams& out);
void read_laser(ConfigNode node, LaserModelParams& out);
void read_fusion(ConfigNode node, FusionParams& out);
void read_temporal(ConfigNode node, TemporalParams& out);
void read_lifelong(ConfigNode node, LifelongParams& out);
void read_sim(ConfigNode node, sim::SimOptions& out);
void read_output(ConfigNode node, output::OutputConfig& out);

}  // namespace evigrid::config
