// Config section `laser`: the evidential laser model.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_laser(ConfigNode node, LaserModelParams& out) {
  node.get("lambda", out.lambda, 0.0F, 1.0F);
  if (!(out.lambda > 0.0F)) node.fail("lambda", "must be greater than 0");
  std::vector<int> layers;
  for (int k = 0; k < 4; ++k) {
    if ((out.layer_mask & (1U << k)) != 0) layers.push_back(k);
  }
  node.get_list("layers", layers);
  if (layers.empty()) node.fail("layers", "needs at least one layer (0 lowest … 3)");
  std::uint8_t mask = 0;
  for (const int k : layers) {
    if (k < 0 || k > 3) node.fail("layers", "layer " + std::to_string(k) + " is not one of 0, 1, 2, 3");
    mask = static_cast<std::uint8_t>(mask | (1U << k));
  }
  out.layer_mask = mask;
  node.get("min_range_m", out.min_range_m, 0.0, 50.0);
  node.get("max_range_m", out.max_range_m, 0.1, 500.0);
  if (!(out.max_range_m > out.min_range_m)) node.fail("max_range_m", "must be greater than min_range_m");
  node.get("clear_to_max_range", out.clear_to_max_range);
  node.get("reject_ground", out.reject_ground);
  node.get("reject_clutter", out.reject_clutter);
  node.get("reject_dirt", out.reject_dirt);
  node.get("reject_transparent", out.reject_transparent);
  node.get("ground_z_m", out.ground_z_m, -10.0, 10.0);
  node.get("reject_below_height_m", out.reject_below_height_m, 0.0, 5.0);
  node.get("ground_echoes_clear", out.ground_echoes_clear);
  node.finish();
}

}  // namespace evigrid::config
