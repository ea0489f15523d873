// Config section `lifelong`: the life-long layer's accumulator, timeout and speed scaling.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_lifelong(ConfigNode node, LifelongParams& out) {
  node.get("accumulator_s", out.accumulator_s, 0.0, 600.0);
  node.get("accumulator_decay", out.accumulator_decay, 0.0, 1000.0);
  node.get("release_s", out.release_s, 0.0, 600.0);
  node.get("timeout_s", out.timeout_s, 0.0, 3600.0);
  if (!(out.timeout_s > 0.0)) node.fail("timeout_s", "must be greater than 0");
  node.get("timeout_min_rate", out.timeout_min_rate, 0.0, 1.0);
  node.get("reference_speed_mps", out.reference_speed_mps, 0.0, 100.0);
  if (!(out.reference_speed_mps > 0.0)) node.fail("reference_speed_mps", "must be greater than 0");
  node.get("max_slot_s", out.max_slot_s, 0.0, 60.0);
  if (!(out.max_slot_s > 0.0)) node.fail("max_slot_s", "must be greater than 0");
  node.get("max_cell_gap_s", out.max_cell_gap_s, 0.0, 60.0);
  if (!(out.max_cell_gap_s > 0.0)) node.fail("max_cell_gap_s", "must be greater than 0");
  node.get("min_mass", out.min_mass, 0.0F, 1.0F);
  if (!(out.min_mass > 0.0F)) node.fail("min_mass", "must be greater than 0");
  node.finish();
}

}  // namespace evigrid::config
