// What every subcommand shares: the common options, and the hook a subcommand sets to run.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/config/config.hpp"

namespace evigrid::cli {

struct CommonOptions {
  std::string config_path;  // --config FILE
  std::string log_level;    // --log-level (overrides the config's general.log_level)
  int threads = -1;         // --threads N (overrides general.threads); -1: from config
  std::vector<std::string> overrides;  // --set KEY=VALUE, in order (over the config file's keys)
};

/// Filled by CLI11 while parsing; main() runs `run` after logging and threads are set up.
struct Context {
  CommonOptions common;
  std::vector<std::string> argv;  // the command line as given (OUT/run.yaml)
  std::function<int(const config::Config&)> run;
};

/// Adds --config, --set, --log-level and --threads to a subcommand.
void add_common_options(CLI::App* sub, CommonOptions& opts);

/// Each subcommand registers itself (tools/cmd_<name>.cpp).
void register_sim(CLI::App& app, Context& ctx);
void register_replay(CLI::App& app, Context& ctx);
void register_run(CLI::App& app, Context& ctx);
void register_record(CLI::App& app, Context& ctx);
void register_ldmrs_emulator(CLI::App& app, Context& ctx);
void register_eval(CLI::App& app, Context& ctx);
void register_bench(CLI::App& app, Context& ctx);

/// The --set arguments parsed (config::parse_override; ConfigError naming a malformed one).
std::vector<config::Override> parsed_overrides(const CommonOptions& opts);

/// For subcommands whose implementation has not landed: says so, exits non-zero.
int not_implemented(const std::string& what, int issue);

}  // namespace evigrid::cli
