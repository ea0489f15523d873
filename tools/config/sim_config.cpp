// Config section `sim`: what `evigrid sim` simulates (flags --scenario, --seed, --duration override).
#include "tools/config/sections.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid::config {

void read_sim(ConfigNode node, sim::SimOptions& out) {
  node.get_choice("scenario", out.scenario, sim::scenario_names());
  node.get("seed", out.seed, std::uint64_t{0}, std::uint64_t{1} << 62);
  node.get("duration_s", out.duration_s, 0.0, 3600.0);
  node.get("image_width", out.image_width, 64, 4096);
  node.get("image_height", out.image_height, 48, 4096);
  node.get("truth_resolution_m", out.truth_resolution_m, 0.05, 2.0);
  node.get("range_noise_m", out.range_noise_m, 0.0, 1.0);
  node.get("dropout", out.dropout, 0.0, 1.0);
  node.get("image_noise", out.image_noise, 0.0, 50.0);
  node.get("png_compression", out.png_compression, 0, 9);
  node.finish();
}

}  // namespace evigrid::config
