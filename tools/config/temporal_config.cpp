// Config section `temporal`: the temporal merge GG_t = GG_{t−1} ⊕ FG with saturation and change
// detection.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_temporal(ConfigNode node, TemporalParams& out) {
  node.get("mass_cap", out.mass_cap, 0.5F, 1.0F);
  if (!(out.mass_cap > 0.5F)) node.fail("mass_cap", "must be greater than 0.5");
  node.get("conflict_threshold", out.conflict_threshold, 0.0F, 1.0F);
  node.get("hidden_decay", out.hidden_decay, 0.0F, 1.0F);
  node.get("min_evidence", out.min_evidence, 0.0F, 0.5F);
  node.get("stereo_independence", out.stereo_independence, 0.0F, 1.0F);
  node.get("hidden_retracts_free", out.hidden_retracts_free);
  node.finish();
}

}  // namespace evigrid::config
