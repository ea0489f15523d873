// libFuzzer target for the config reader (tools/config): a YAML text read over the built-in
// defaults, as `--config FILE` does, with the `--set KEY=VALUE` arguments its lines starting with
// "--set " give (those lines are taken out of the text, as the command line is not the file).
// Invariants (a violation traps):
//  * the reader gives a config or throws ConfigError (which names the file and line, or the
//    --set argument), nothing else: no yaml-cpp exception escapes, no crash, no sanitizer report;
//  * an accepted text read a second time gives the same result (the reader keeps no state).
// Built only with EVIGRID_FUZZ=ON; run by tools/fuzz.sh --target fuzz_config.
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_support.hpp"
#include "tools/config/config.hpp"

namespace cfg = evigrid::config;

namespace {

using evigrid::fuzz::check;

bool read(const std::string& text, const std::vector<std::string>& args, cfg::Config& out) {
  try {
    std::vector<cfg::Override> set;
    for (const std::string& a : args) set.push_back(cfg::parse_override(a));
    cfg::ConfigNode root = cfg::parse_yaml(text, "fuzz.yaml", set);
    out = cfg::default_config();
    cfg::read_config(root, out);
    return true;
  } catch (const cfg::ConfigError& e) {
    const std::string m = e.what();
    check(m.rfind("fuzz.yaml", 0) == 0 || m.rfind("--set ", 0) == 0,
          "a config error starts with the file name or the --set argument");
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text;
  std::vector<std::string> args;
  for (std::size_t begin = 0; begin < input.size();) {
    const std::size_t end = std::min(input.find('\n', begin), input.size());
    const std::string line = input.substr(begin, end - begin);
    if (line.rfind("--set ", 0) == 0) {
      args.push_back(line.substr(6));
    } else {
      text += line;
      if (end < input.size()) text += '\n';
    }
    begin = end + 1;
  }
  cfg::Config a;
  cfg::Config b;
  if (read(text, args, a)) {
    check(read(text, args, b), "an accepted text is accepted again");
    check(a.temporal == b.temporal && a.grid == b.grid && a.laser.lambda == b.laser.lambda, "the same text, the same config");
  }
  return 0;
}
