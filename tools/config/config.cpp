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

namespace {
std::string with_overrides(std::string source, const std::vector<Override>& overrides) {
  for (const Override& o : overrides) source += " --set " + o.arg;
  return source;
}
}  // namespace

Config load_config(const std::filesystem::path& file) { return load_config(file, {}); }

Config load_config(const std::filesystem::path& file, const std::vector<Override>& overrides) {
  Config cfg = default_config();
  cfg.source = with_overrides(file.string(), overrides);
  ConfigNode root = load_yaml(file, overrides);
  read_config(root, cfg);
  return cfg;
}

Config defaults_with(const std::vector<Override>& overrides) {
  Config cfg = default_config();
  if (overrides.empty()) return cfg;
  cfg.source = with_overrides(cfg.source, overrides);
  ConfigNode root = parse_yaml("", "(built-in defaults)", overrides);
  read_config(root, cfg);
  return cfg;
}

}  // namespace evigrid::config
