// `evigrid sim` as a user runs it: --seed gives the same files for the same seed and other noise for
// another, --scenario another scene, a drive written again into a folder replaces the earlier one
// whole, and a scene that does not exist is refused naming the choices.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"
#include "tests/support/temp_dir.hpp"

namespace evigrid {
namespace {

namespace fs = std::filesystem;

/// Every file below `dir`, by relative path, with its bytes.
std::vector<std::pair<std::string, std::string>> files_of(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out.emplace_back(fs::relative(e.path(), dir).string(), test::file_bytes(e.path()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

int sim(const fs::path& out, const std::string& scenario, const std::string& seed, const fs::path& log) {
  return test::run_cli({"sim", "--out", out.string(), "--duration", "1", "--scenario", scenario, "--seed", seed, "--set",
                        "sim.image_width=320", "--set", "sim.image_height=240", "--log-level", "warn"},
                       log);
}

TEST(SimCli, TheSeedAndTheScenarioChooseTheDrive) {
  const test::TempDir dir("evigrid_sim_cli_");
  const fs::path log = dir / "sim.log";
  ASSERT_EQ(sim(dir / "a", "wall", "7", log), 0) << test::file_bytes(log);
  ASSERT_EQ(sim(dir / "b", "wall", "7", log), 0) << test::file_bytes(log);
  ASSERT_EQ(sim(dir / "c", "wall", "8", log), 0) << test::file_bytes(log);
  ASSERT_EQ(sim(dir / "d", "box", "7", log), 0) << test::file_bytes(log);
  const auto a = files_of(dir / "a");
  ASSERT_GT(a.size(), 20U);
  EXPECT_TRUE(a == files_of(dir / "b")) << "the same seed must write the same bytes";
  // Another seed: other sensor noise in the scans (and so other laser hit counts), the same drive.
  const auto scans = [](const std::vector<std::pair<std::string, std::string>>& files) {
    std::string all;
    for (const auto& [name, bytes] : files) {
      if (name.rfind("ldmrs/", 0) == 0) all += bytes;
    }
    return all;
  };
  const auto c = files_of(dir / "c");
  EXPECT_NE(scans(a), scans(c));
  EXPECT_EQ(test::file_bytes(dir / "a" / "ground_truth" / "vehicle.csv"),
            test::file_bytes(dir / "c" / "ground_truth" / "vehicle.csv"));
  // Another scenario: another scene (a box, not a wall).
  EXPECT_NE(test::file_bytes(dir / "a" / "ground_truth" / "obstacles.csv").find(",wall,"), std::string::npos);
  EXPECT_EQ(test::file_bytes(dir / "d" / "ground_truth" / "obstacles.csv").find(",wall,"), std::string::npos)
      << test::file_bytes(dir / "d" / "ground_truth" / "obstacles.csv");
  // Written again into the folder of a longer drive: nothing of that drive is left (its images,
  // scans and truth), the user's own files are.
  ASSERT_EQ(test::run_cli({"sim", "--out", (dir / "f").string(), "--duration", "2", "--scenario", "wall", "--set",
                           "sim.image_width=320", "--set", "sim.image_height=240", "--log-level", "warn"},
                          log),
            0)
      << test::file_bytes(log);
  std::ofstream(dir / "f" / "notes.txt") << "mine";
  ASSERT_EQ(sim(dir / "f", "wall", "7", log), 0) << test::file_bytes(log);
  auto rewritten = files_of(dir / "f");
  rewritten.erase(std::remove_if(rewritten.begin(), rewritten.end(), [](const auto& f) { return f.first == "notes.txt"; }),
                  rewritten.end());
  EXPECT_TRUE(rewritten == a) << "the folder must hold exactly the 1 s drive";
  EXPECT_EQ(test::file_bytes(dir / "f" / "notes.txt"), "mine");
  EXPECT_NE(test::run_cli({"sim", "--out", (dir / "e").string(), "--scenario", "moon"}, log), 0);
  EXPECT_NE(test::file_bytes(log).find("moon"), std::string::npos) << test::file_bytes(log);
}

}  // namespace
}  // namespace evigrid
