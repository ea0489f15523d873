// The list of config sections, in file order. Add a section: declare its reader, call it here.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_sections(ConfigNode& root, Config& cfg) {
  read_can(root.child("can"), cfg.can);
  read_replay(root.child("replay"), cfg.replay);
  read_poses(root.child("poses"), cfg.poses);
}

}  // namespace evigrid::config
