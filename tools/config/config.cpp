// The top-level config reader: dispatches each section to its reader.
#include "tools/config/config.hpp"

#include "tools/config/sections.hpp"

namespace evigrid::config {

namespace {
void read_general(ConfigNode node, GeneralConfig& g) {
  node.get_choice("log_level", g.log_level, {"trace", "debug", "info", "warn", "error", "off"});
  node.get("threads", g.threads, 0, 256);
  node.finish();
}
}  // namespace

void read_config(ConfigNode& root, Config& cfg) {
  read_general(root.child("general"), cfg.general);
  read_sections(root, cfg);
  root.finish();
}

Config default_config() { return Config{}; }

Config load_config(const std::filesystem::path& file) {
  Config cfg = default_config();
  cfg.source = file.string();
  ConfigNode root = load_yaml(file);
  read_config(root, cfg);
  return cfg;
}

}  // namespace evigrid::config
