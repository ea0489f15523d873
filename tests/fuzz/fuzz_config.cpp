// libFuzzer target for the config reader (tools/config): a YAML text read over the built-in
// defaults, as `--config FILE` does. Invariants (a violation traps):
//  * the reader gives a config or throws ConfigError (which names file and line), nothing else:
//    no yaml-cpp exception escapes, no crash, no sanitizer report;
//  * an accepted text read a second time gives the same result (the reader keeps no state).
// Built only with EVIGRID_FUZZ=ON; run by tools/fuzz.sh --target fuzz_config.
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_support.hpp"
#include "tools/config/config.hpp"

namespace cfg = evigrid::config;

namespace {

using evigrid::fuzz::check;

bool read(const std::string& text, cfg::Config& out) {
  try {
    cfg::ConfigNode root = cfg::parse_yaml(text, "fuzz.yaml");
    out = cfg::default_config();
    cfg::read_config(root, out);
    return true;
  } catch (const cfg::ConfigError& e) {
    check(std::string(e.what()).rfind("fuzz.yaml", 0) == 0, "a config error starts with the file name");
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cfg::Config a;
  cfg::Config b;
  if (read(text, a)) {
    check(read(text, b), "an accepted text is accepted again");
    check(a.temporal == b.temporal && a.grid == b.grid && a.laser.lambda == b.laser.lambda, "the same text, the same config");
  }
  return 0;
}
