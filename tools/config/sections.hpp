// Section readers. Each owner adds one line here and its reader in <section>_config.cpp.
#pragma once

#include "tools/config/config.hpp"

#include <cmath>

namespace evigrid::config {

/// Calls every section reader below on root.child("<section>").
void read_sections(ConfigNode& root, Config& cfg);

void read_can(ConfigNode node, drivers::can::CanConfig& out);
void read_replay(ConfigNode node, drivers::replay::ReplayConfig& out);
void read_poses(ConfigNode node, PoseTrackParams& out);

}  // namespace evigrid::config
