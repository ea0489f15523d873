// End to end through the CLI: `evigrid sim` (a short urban drive) → `evigrid replay` → `evigrid eval`,
// then those of issue 7's properties that hold on that short drive are asserted on OUT/eval.json.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"

namespace {
namespace fs = std::filesystem;

/// The number after `"key": ` inside the JSON object that follows `"section": ` (flat search; the
/// eval JSON's field names are unique within a section).
double json_number(const std::string& json, const std::string& section, const std::string& key) {
  const std::size_t s = json.find("\"" + section + "\": {");
  if (s == std::string::npos) throw std::runtime_error("no section " + section);
  const std::size_t e = json.find('}', s);
  const std::size_t k = json.find("\"" + key + "\": ", s);
  if (k == std::string::npos || k > e) throw std::runtime_error("no key " + section + "." + key);
  return std::stod(json.substr(k + key.size() + 4));
}

// `evigrid ARGS...` to its end, its stderr in DIR/NAME.log (printed when it fails).
int run(const fs::path& dir, const std::string& name, const std::vector<std::string>& args) {
  const fs::path log = dir / (name + ".log");
  const int rc = evigrid::test::run_cli(args, log);
  if (rc != 0) std::cerr << "evigrid " << name << " exited " << rc << ":\n" << evigrid::test::file_bytes(log);
  return rc;
}

/// The shipped config `cfg` with the line `key` replaced by `replacement`, replayed on `sim` and
/// evaluated into DIR/out_NAME; returns its eval.json ("" when a step failed, logged by run()).
std::string variant_eval(const fs::path& dir, const std::string& name, const std::string& cfg, const fs::path& sim,
                         const std::string& key, const std::string& replacement) {
  std::string text = evigrid::test::file_bytes(cfg);
  const std::size_t at = text.find(key);
  if (at == std::string::npos) {
    ADD_FAILURE() << cfg << " has no " << key;
    return "";
  }
  text.replace(at, key.size(), replacement);
  const fs::path variant = dir / (name + ".yaml");
  std::ofstream(variant) << text;
  const fs::path out = dir / ("out_" + name);
  if (run(dir, "replay_" + name, {"replay", "--config", variant.string(), sim.string(), "--out", out.string()}) != 0 ||
      run(dir, "eval_" + name, {"eval", "--config", variant.string(), out.string(), "--truth", sim.string()}) != 0) {
    return "";
  }
  return evigrid::test::file_bytes(out / "eval.json");
}

TEST(EndToEnd, ShortUrbanDriveSimReplayEval) {
  const fs::path dir = fs::temp_directory_path() / ("evigrid_e2e_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfg = std::string(EVIGRID_SOURCE_DIR) + "/config/sim.yaml";
  const fs::path sim = dir / "sim";
  const fs::path out = dir / "out";
  // 5 s: the truck door and the raised gate arm (never hit by the laser) are seen from standstill.
  ASSERT_EQ(run(dir, "sim", {"sim", "--config", cfg, "--out", sim.string(), "--duration", "5"}), 0);
  // The truth counts camera pixels at the depths the config's stereo model counts: f·b = 983.04 ·
  // 0.5 · 0.24 = 118 px·m at half resolution over disparities 25 .. 3, in the rows the model
  // processes (README.txt says so).
  const std::string truth_readme = evigrid::test::file_bytes(sim / "ground_truth" / "README.txt");
  EXPECT_NE(truth_readme.find("at a depth of 4.71"), std::string::npos) << truth_readme;
  EXPECT_NE(truth_readme.find(" to 39.3"), std::string::npos) << truth_readme;
  EXPECT_NE(truth_readme.find("rows from 0 to 0.78125 of its height"), std::string::npos) << truth_readme;
  ASSERT_EQ(run(dir, "replay", {"replay", "--config", cfg, sim.string(), "--out", out.string()}), 0);
  ASSERT_EQ(run(dir, "eval", {"eval", "--config", cfg, out.string(), "--truth", sim.string()}), 0);
  EXPECT_TRUE(fs::exists(out / "eval_fused_errors.png")) << "the error picture";
  const std::string json = evigrid::test::file_bytes(out / "eval.json");
  ASSERT_FALSE(json.empty()) << "no eval.json";
  // Issue 7's figures are for the 35 s drive (README); on this 5 s one (measured 2026-12-18,
  // session 11, on the scoring of then: the region was what the fused map observed, and unhit cells
  // beside what the laser hit counted) fused unhit recall is 75.9 %, laser-only 9.5 %, fused
  // precision 69.5 %, and SA has no cell to score (the ego stands still for 3 s). Asserted here are
  // the relations below.
  EXPECT_GT(json_number(json, "fused", "unhit_surface_cells"), 0) << json;
  // Stereo sees the obstacles the laser never hit better than the laser does.
  EXPECT_GT(json_number(json, "stereo", "unhit_recall"), json_number(json, "laser", "unhit_recall") + 0.2) << json;
  // Fusion adds to the laser's recall; the laser grid's occupied cells are right.
  EXPECT_GT(json_number(json, "fused", "recall"), json_number(json, "laser", "recall")) << json;
  EXPECT_GE(json_number(json, "laser", "precision"), 0.95) << json;
  // The fused grid is more specific than either single-sensor grid in every frame (metrics.csv).
  EXPECT_GT(json_number(json, "specificity", "frames"), 50) << json;
  EXPECT_EQ(json_number(json, "specificity", "fused_above_both"), json_number(json, "specificity", "frames")) << json;
  // No moving object ends FO.
  EXPECT_GT(json_number(json, "lifelong", "dynamic_cells"), 0) << json;
  EXPECT_EQ(json_number(json, "lifelong", "dynamic_fo"), 0) << json;

  // temporal.stereo_independence 0 (README "Camera frames are not independent evidence"): the same
  // log mapped with the cautious rule for the camera loses the ghosts the repeated frames made
  // certain: fused precision 69 % -> 96 % on this drive (measured), for some recall.
  const std::string json0 =
      variant_eval(dir, "cautious", cfg, sim, "  stereo_independence: 1.0\n", "  stereo_independence: 0.0\n");
  ASSERT_FALSE(json0.empty());
  EXPECT_GE(json_number(json0, "fused", "precision"), 0.95) << json0;
  EXPECT_GT(json_number(json0, "fused", "precision"), json_number(json, "fused", "precision") + 0.1) << json0;
  EXPECT_GT(json_number(json0, "fused", "recall"), json_number(json0, "laser", "recall")) << json0;

  // stereo.model.free_space (README "Camera free space (option)"): the camera's own free space
  // clears part of its smear. Measured on this drive (2026-12-18, session 11): stereo precision
  // 59.1 % -> 68.4 %, fused 69.5 % -> 73.6 %, no moving object FO either way.
  const std::string json_free = variant_eval(dir, "free", cfg, sim, "    free_space: false\n", "    free_space: true\n");
  ASSERT_FALSE(json_free.empty());
  EXPECT_GT(json_number(json_free, "stereo", "precision"), json_number(json, "stereo", "precision") + 0.05) << json_free;
  EXPECT_GT(json_number(json_free, "fused", "precision"), json_number(json, "fused", "precision") + 0.02) << json_free;
  EXPECT_EQ(json_number(json_free, "lifelong", "dynamic_fo"), 0) << json_free;
  // Not asserted: the fused grid's specificity above both single-sensor grids in every frame. The
  // stereo-only grid now holds undiscounted free mass, the fused one α_c-discounted camera mass: in
  // 9 of 123 frames of this drive, at the standstill start, the stereo-only grid is more specific (README).

  // stereo.model.see_through_slices and peak_spread (README "Camera see-through and peak spread
  // (options)"): the camera's rays through its own ghosts take their evidence away. Measured on
  // this drive (2026-12-18, session 11): stereo precision 59.1 % -> 70.8 %, fused 69.5 % -> 81.6 %,
  // fused unhit recall 75.9 % -> 72.4 %, fused specificity above both grids in all 123 frames, no
  // moving object FO.
  const std::string json_see = variant_eval(dir, "see", cfg, sim, "    peak_spread: false\n    see_through_slices: 0\n",
                                            "    peak_spread: true\n    see_through_slices: 7\n");
  ASSERT_FALSE(json_see.empty());
  EXPECT_GT(json_number(json_see, "stereo", "precision"), json_number(json, "stereo", "precision") + 0.05) << json_see;
  EXPECT_GT(json_number(json_see, "fused", "precision"), json_number(json, "fused", "precision") + 0.08) << json_see;
  EXPECT_GT(json_number(json_see, "fused", "unhit_recall"), json_number(json, "fused", "unhit_recall") - 0.06) << json_see;
  EXPECT_GT(json_number(json_see, "fused", "recall"), json_number(json_see, "laser", "recall")) << json_see;
  EXPECT_EQ(json_number(json_see, "specificity", "fused_above_both"), json_number(json_see, "specificity", "frames"))
      << json_see;
  EXPECT_EQ(json_number(json_see, "lifelong", "dynamic_fo"), 0) << json_see;
  fs::remove_all(dir);
}

}  // namespace
