// What made an output folder: `evigrid replay/run/record` write OUT/run.yaml (the version, the
// command line as given, the working folder, the start time, the config file and the --set
// arguments over it) and a verbatim copy of the config file as OUT/config.yaml, so that a map can
// always be traced to what made it and a run repeated with `--config OUT/config.yaml` and the
// same flags.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace evigrid::output {

inline constexpr const char* kEvigridVersion = "0.1.0";

struct RunManifest {
  std::vector<std::string> command;   // argv as given (argv[0] included)
  std::filesystem::path config_file;  // --config FILE as given; empty: the built-in defaults
  std::vector<std::string> config_set;  // --set KEY=VALUE arguments, in order (over config_file)
  std::filesystem::path working_dir;  // where relative paths in `command` are relative to
  std::chrono::system_clock::time_point started;
};

/// The manifest of this process: `argv`, `config_file`, its --set arguments, the current folder
/// and now.
RunManifest manifest_of(const std::vector<std::string>& argv, const std::filesystem::path& config_file,
                        const std::vector<std::string>& config_set = {});

/// Writes OUT/run.yaml and, with a config file, OUT/config.yaml (both atomically; creates OUT);
/// without one, removes an OUT/config.yaml an earlier run left.
/// Throws std::runtime_error naming the file when it cannot read the config or write either.
void write_run_manifest(const std::filesystem::path& out_dir, const RunManifest& m);

/// A YAML single-quoted scalar ('' for a quote inside).
std::string yaml_quoted(const std::string& s);

}  // namespace evigrid::output
