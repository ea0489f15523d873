// Config section `fusion`: the stereo discount by distance before FG = LG ⊕ SG'.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_fusion(ConfigNode node, FusionParams& out) {
  node.get("full_confidence_range_m", out.full_confidence_range_m, 0.01, 500.0);
  node.get("min_alpha", out.min_alpha, 0.0, 1.0);
  node.get("max_alpha", out.max_alpha, 0.0, 1.0);
  if (out.min_alpha > out.max_alpha) node.fail("max_alpha", "must not be below min_alpha");
  node.finish();
}

}  // namespace evigrid::config
