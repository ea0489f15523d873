// OUT/run.yaml and OUT/config.yaml (run_manifest.hpp).
#include "tools/output/run_manifest.hpp"

#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "tools/output/npy.hpp"

namespace evigrid::output {

namespace fs = std::filesystem;

RunManifest manifest_of(const std::vector<std::string>& argv, const fs::path& config_file,
                        const std::vector<std::string>& config_set) {
  std::error_code ec;
  fs::path cwd = fs::current_path(ec);
  return RunManifest{argv, config_file, config_set, ec ? fs::path{} : cwd, std::chrono::system_clock::now()};
}

std::string yaml_quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';  // a manifest line stays one line
    else out += c;
  }
  return out + "'";
}

namespace {

std::string utc_iso8601(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void write_text(const fs::path& file, const std::string& text) {
  write_file_atomic(file, std::span<const char>(text.data(), text.size()));
}

}  // namespace

void write_run_manifest(const fs::path& out_dir, const RunManifest& m) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir.string() + ": cannot create the output folder: " + ec.message());
  std::ostringstream y;
  y << "# What made this folder (evigrid, tools/output/run_manifest.hpp). To repeat the run: the same\n"
       "# command from working_dir, with --config config.yaml when config_file is not empty (a relative\n"
       "# stereo.image.calibration path in it is relative to config_file's folder). config_set: the\n"
       "# command's --set KEY=VALUE arguments, over config_file's keys (evigrid eval applies them too).\n";
  y << "evigrid: " << yaml_quoted(kEvigridVersion) << "\n";
  y << "started_utc: " << yaml_quoted(utc_iso8601(m.started)) << "\n";
  y << "working_dir: " << yaml_quoted(m.working_dir.string()) << "\n";
  y << "command:\n";
  for (const std::string& a : m.command) y << "  - " << yaml_quoted(a) << "\n";
  y << "config_file: " << yaml_quoted(m.config_file.string()) << "\n";
  y << "config_copy: " << yaml_quoted(m.config_file.empty() ? "" : "config.yaml") << "\n";
  y << "config_set:" << (m.config_set.empty() ? " []\n" : "\n");
  for (const std::string& a : m.config_set) y << "  - " << yaml_quoted(a) << "\n";
  if (!m.config_file.empty()) {
    std::ifstream in(m.config_file, std::ios::binary);
    if (!in) throw std::runtime_error(m.config_file.string() + ": cannot read the config file to copy it");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write_text(out_dir / "config.yaml", text);
  } else {
    // A copy an earlier run left here would be taken for this run's (evigrid eval reads it).
    fs::remove(out_dir / "config.yaml", ec);
    if (ec) throw std::runtime_error((out_dir / "config.yaml").string() + ": cannot remove: " + ec.message());
  }
  write_text(out_dir / "run.yaml", y.str());
}

}  // namespace evigrid::output
