// The list of config sections, in file order. Add a section: declare its reader, call it here.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_sections(ConfigNode& root, Config& cfg) {
  (void)root;
  (void)cfg;
  // e.g. read_laser(root.child("laser"), cfg.laser);
}

}  // namespace evigrid::config
