// OUT/run.yaml and OUT/config.yaml (tools/output/run_manifest.hpp): quoting, the defaults case, a
// config file that cannot be read.
#include "tools/output/run_manifest.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "tests/support/files.hpp"

namespace evigrid::output {
namespace {

namespace fs = std::filesystem;
using evigrid::test::file_bytes;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evigrid_manifest_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(RunManifest, QuotesSoThatAnyArgumentStaysOneYamlScalar) {
  EXPECT_EQ(yaml_quoted("plain"), "'plain'");
  EXPECT_EQ(yaml_quoted("it's: #1"), "'it''s: #1'");
  EXPECT_EQ(yaml_quoted("two\nlines"), "'two lines'");
  EXPECT_EQ(yaml_quoted(""), "''");
}

TEST(RunManifest, WithoutAConfigFileItSaysDefaultsAndLeavesNoCopy) {
  const fs::path out = fresh("defaults");
  fs::create_directories(out);
  std::ofstream(out / "config.yaml") << "eval: {tolerance_m: 0.9}\n";  // an earlier run's copy
  RunManifest m = manifest_of({"evigrid", "replay", "my log", "--out", "o'ut"}, {});
  write_run_manifest(out, m);  // creates the folder
  const std::string y = file_bytes(out / "run.yaml");
  EXPECT_NE(y.find("  - 'my log'\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  - 'o''ut'\n"), std::string::npos) << y;
  EXPECT_NE(y.find("config_file: ''\n"), std::string::npos) << y;
  EXPECT_NE(y.find("config_copy: ''\n"), std::string::npos) << y;
  EXPECT_NE(y.find("working_dir: '" + fs::current_path().string() + "'\n"), std::string::npos) << y;
  EXPECT_FALSE(fs::exists(out / "config.yaml")) << "an earlier run's copy must not pass for this run's";
  fs::remove_all(out);
}

TEST(RunManifest, AMissingConfigFileIsAnErrorNamingIt) {
  const fs::path out = fresh("missing");
  const RunManifest m = manifest_of({"evigrid"}, out / "nope.yaml");
  try {
    write_run_manifest(out, m);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.yaml"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out / "run.yaml")) << "nothing half written";
  fs::remove_all(out);
}

}  // namespace
}  // namespace evigrid::output
