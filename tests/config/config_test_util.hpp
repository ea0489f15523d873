// Shared by the config tests: a YAML text read over the defaults, and the error it gives.
#pragma once

#include <string>

#include "tools/config/config.hpp"

namespace evigrid::config::test {

/// The defaults with `yaml` (as if read from a file named `file`) applied; throws ConfigError.
inline Config read_yaml(const std::string& yaml, const std::string& file = "test.yaml") {
  ConfigNode root = parse_yaml(yaml, file);
  Config cfg = default_config();
  read_config(root, cfg);
  return cfg;
}

/// The message of the ConfigError that `yaml` gives, or "" when it is accepted.
inline std::string error_of(const std::string& yaml, const std::string& file = "test.yaml") {
  try {
    (void)read_yaml(yaml, file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace evigrid::config::test
