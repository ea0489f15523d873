// Config sections grid, laser, fusion, temporal, lifelong: every key is read into its struct,
// bad values are refused naming the key, and the shipped files agree with what the code expects.
#include <string>

#include <gtest/gtest.h>

#include "tests/config/config_test_util.hpp"
#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

using test::error_of;
Config read(const std::string& yaml) { return test::read_yaml(yaml); }

TEST(MappingConfig, EveryKeyIsRead) {
  const Config c = read(R"(
grid: {resolution_m: 0.25, x_min_m: -5, x_max_m: 45, y_min_m: -20, y_max_m: 30, tile_cells: 64}
laser: {lambda: 0.6, layers: [1, 3], min_range_m: 1.0, max_range_m: 40, clear_to_max_range: false,
        reject_ground: false, reject_clutter: false, reject_dirt: false, reject_transparent: true,
        ground_z_m: 1.9, reject_below_height_m: 0.2, ground_echoes_clear: false}
fusion: {full_confidence_range_m: 15, min_alpha: 0.1, max_alpha: 0.9}
temporal: {mass_cap: 0.95, conflict_threshold: 0.6, min_evidence: 0.01, hidden_decay: 0.25, stereo_independence: 0.1,
           hidden_retracts_free: false}
lifelong: {accumulator_s: 2.5, accumulator_decay: 0.5, release_s: 0.6, timeout_s: 4, timeout_min_rate: 0.5,
           reference_speed_mps: 2.0, max_slot_s: 0.3, max_cell_gap_s: 0.4, min_mass: 0.6}
)");
  EXPECT_EQ(c.grid.local, (LocalGridParams{0.25, -5.0, 45.0, -20.0, 30.0}));
  EXPECT_EQ(c.grid.global, (GlobalMapParams{0.25, 64}));
  EXPECT_EQ(local_grid_geometry(c.grid.local).width, 200);
  EXPECT_EQ(local_grid_geometry(c.grid.local).height, 200);
  const LaserModelParams& l = c.laser;
  EXPECT_EQ(l.lambda, 0.6F);
  EXPECT_EQ(l.layer_mask, 0x0A);
  EXPECT_EQ(l.min_range_m, 1.0);
  EXPECT_EQ(l.max_range_m, 40.0);
  EXPECT_FALSE(l.clear_to_max_range);
  EXPECT_FALSE(l.reject_ground);
  EXPECT_FALSE(l.reject_clutter);
  EXPECT_FALSE(l.reject_dirt);
  EXPECT_TRUE(l.reject_transparent);
  EXPECT_EQ(l.ground_z_m, 1.9);
  EXPECT_EQ(l.reject_below_height_m, 0.2);
  EXPECT_FALSE(l.ground_echoes_clear);
  EXPECT_EQ(c.fusion, (FusionParams{15.0, 0.1, 0.9}));
  EXPECT_EQ(c.temporal, (TemporalParams{0.95F, 0.6F, 0.01F, 0.25F, 0.1F, false}));
  EXPECT_EQ(c.lifelong, (LifelongParams{2.5, 0.5, 0.6, 4.0, 0.5, 2.0, 0.3, 0.4, 0.6F}));
}

TEST(MappingConfig, AbsentSectionsKeepTheCodeDefaults) {
  const Config c = read("general: {threads: 1}\n");
  EXPECT_EQ(c.grid, GridParams{});
  EXPECT_EQ(c.laser, LaserModelParams{});
  EXPECT_EQ(c.fusion, FusionParams{});
  EXPECT_EQ(c.temporal, TemporalParams{});
  EXPECT_EQ(c.lifelong, LifelongParams{});
}

TEST(MappingConfig, BadValuesAreRefusedNamingTheKey) {
  struct Case {
    const char* yaml;
    const char* key;
  };
  for (const Case& c : {
           Case{"grid: {x_min_m: 10, x_max_m: 5}\n", "grid.x_max_m"},
           Case{"grid: {resolution_m: 0.01}\n", "grid.resolution_m"},
           Case{"grid: {resolution_m: 0.05, x_min_m: -200, x_max_m: 200, y_min_m: -200, y_max_m: 200}\n",
                "grid.resolution_m"},
           Case{"grid: {tile_cells: 4}\n", "grid.tile_cells"},
           Case{"laser: {lambda: 0}\n", "laser.lambda"},
           Case{"laser: {lambda: 1.5}\n", "laser.lambda"},
           Case{"laser: {layers: [0, 4]}\n", "laser.layers"},
           Case{"laser: {layers: []}\n", "laser.layers"},
           Case{"laser: {min_range_m: 5, max_range_m: 2}\n", "laser.max_range_m"},
           Case{"laser: {rejct_ground: true}\n", "laser.rejct_ground"},
           Case{"fusion: {min_alpha: 0.8, max_alpha: 0.5}\n", "fusion.max_alpha"},
           Case{"fusion: {full_confidence_range_m: 0}\n", "fusion.full_confidence_range_m"},
           Case{"temporal: {mass_cap: 0.5}\n", "temporal.mass_cap"},
           Case{"temporal: {conflict_threshold: 1.2}\n", "temporal.conflict_threshold"},
           Case{"temporal: {stereo_independence: 1.5}\n", "temporal.stereo_independence"},
           Case{"temporal: {stereo_independence: -0.1}\n", "temporal.stereo_independence"},
           Case{"lifelong: {timeout_s: 0}\n", "lifelong.timeout_s"},
           Case{"lifelong: {reference_speed_mps: 0}\n", "lifelong.reference_speed_mps"},
           Case{"lifelong: {timeout_min_rate: 2}\n", "lifelong.timeout_min_rate"},
           Case{"lifelong: {min_mass: 0}\n", "lifelong.min_mass"},
           Case{"lifelong: {max_slot_s: 0}\n", "lifelong.max_slot_s"},
           Case{"lifelong: {max_cell_gap_s: 0}\n", "lifelong.max_cell_gap_s"},
       }) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.key), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
  }
}

TEST(MappingConfig, ShippedFilesUseAllFourLayersAndTheHeightFilter) {
  for (const char* name : {"sim.yaml", "robotcar.yaml", "live.yaml"}) {
    const Config c = load_config(std::string(EVIGRID_SOURCE_DIR) + "/config/" + name);
    EXPECT_EQ(c.laser.layer_mask, 0x0F) << name;
    EXPECT_GT(c.laser.reject_below_height_m, 0.0) << name;  // logs without ground flags
    EXPECT_EQ(c.grid.local, LocalGridParams{}) << name;
  }
  EXPECT_EQ(load_config(std::string(EVIGRID_SOURCE_DIR) + "/config/sim.yaml").laser.ground_z_m, 1.8);
}

}  // namespace
}  // namespace evigrid::config
