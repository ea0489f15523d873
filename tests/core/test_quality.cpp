// Grid quality (Yager entropy / specificity means): known grids, and every path the CPU can run
// (each forced) against the scalar reference on random grids of awkward sizes.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "evigrid/bba.hpp"
#include "evigrid/quality.hpp"
#include "tests/core/random_bba.hpp"
#include "tests/core/simd_path_test.hpp"

namespace evigrid {
namespace {

GridGeometry geo(int w, int h) { return GridGeometry{0.4, 0, 0, w, h, Frame::kVehicle}; }

class GridQualityPath : public testing::SimdPathTest {};

TEST_P(GridQualityPath, VacuousGrid) {
  const EvidenceGrid g(geo(33, 5));
  const GridQuality q = grid_quality(g, GetParam());
  EXPECT_EQ(q.cells, 165U);
  EXPECT_EQ(q.observed_cells, 0U);
  EXPECT_NEAR(q.mean_entropy, 0.0, 1e-12);
  EXPECT_NEAR(q.mean_specificity, 0.5, 1e-12);
  EXPECT_EQ(q.observed_mean_entropy, 0.0);
  EXPECT_EQ(q.observed_mean_specificity, 0.0);
}

TEST_P(GridQualityPath, HandComputedGrid) {
  // 19 cells: 10 vacuous, 4 certain-occupied, 3 with m(F) = m(O) = ½, 2 with (0, .6, .2, .2).
  EvidenceGrid g(geo(19, 1));
  for (std::size_t i = 10; i < 14; ++i) g.set(i, Bba{0, 0, 1, 0});
  for (std::size_t i = 14; i < 17; ++i) g.set(i, Bba{0, 0.5F, 0.5F, 0});
  for (std::size_t i = 17; i < 19; ++i) g.set(i, Bba{0, 0.6F, 0.2F, 0.2F});
  const double e_mix = -0.6 * std::log(0.8) - 0.2 * std::log(0.4);
  const double sum_e = 3 * std::numbers::ln2 + 2 * e_mix;
  const double sum_s = 10 * 0.5 + 4 * 1.0 + 3 * 1.0 + 2 * 0.9;
  const GridQuality q = grid_quality(g, GetParam());
  EXPECT_EQ(q.observed_cells, 9U);
  EXPECT_NEAR(q.mean_entropy, sum_e / 19, 1e-6);
  EXPECT_NEAR(q.mean_specificity, sum_s / 19, 1e-6);
  EXPECT_NEAR(q.observed_mean_entropy, sum_e / 9, 1e-6);
  EXPECT_NEAR(q.observed_mean_specificity, (sum_s - 5.0) / 9, 1e-6);
}

TEST_P(GridQualityPath, ObservedThresholdIsOmegaBelowOneMinus1em6) {
  EvidenceGrid g(geo(21, 1));
  g.set(3, Bba{0, 1e-7F, 0, 1.0F - 1e-7F});   // not observed: within the margin
  g.set(20, Bba{0, 1e-5F, 0, 1.0F - 1e-5F});  // observed (the tail lane of every path)
  g.set(7, Bba{0.3F, 0, 0, 0.7F});            // observed: only conflict mass, but not vacuous
  EXPECT_EQ(grid_quality(g, GetParam()).observed_cells, 2U);
}

TEST_P(GridQualityPath, EqualsScalarReferenceOnAwkwardSizes) {
  std::uint64_t seed = 300;
  for (auto [w, h] : {std::pair{1, 1}, std::pair{3, 1}, std::pair{7, 1}, std::pair{9, 1}, std::pair{15, 1},
                      std::pair{17, 1}, std::pair{17, 3}, std::pair{33, 7}, std::pair{1000, 999}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    testing::RandomBba gen(seed++, /*with_empty=*/true, /*special=*/0.4);
    const EvidenceGrid g = gen.grid(w, h);
    const GridQuality ref = grid_quality(g, SimdPath::kScalar);
    const GridQuality got = grid_quality(g, GetParam());
    EXPECT_EQ(got.cells, ref.cells);
    EXPECT_EQ(got.observed_cells, ref.observed_cells);
    EXPECT_NEAR(got.mean_entropy, ref.mean_entropy, 1e-6);
    EXPECT_NEAR(got.mean_specificity, ref.mean_specificity, 1e-6);
    EXPECT_NEAR(got.observed_mean_entropy, ref.observed_mean_entropy, 1e-6);
    EXPECT_NEAR(got.observed_mean_specificity, ref.observed_mean_specificity, 1e-6);
  }
}

TEST_P(GridQualityPath, MeansOver16MCellsStayAccurate) {
  // 4096² cells of one BBA: a float running sum would be off by far more than 1e-6 here.
  const Bba m{0, 0.6F, 0.2F, 0.2F};
  EvidenceGrid g(geo(4096, 4096));
  for (std::size_t i = 0; i < g.cells(); ++i) g.set(i, m);
  const GridQuality q = grid_quality(g, GetParam());
  EXPECT_EQ(q.observed_cells, g.cells());
  EXPECT_NEAR(q.mean_entropy, entropy(m), 1e-6);
  EXPECT_NEAR(q.mean_specificity, specificity(m), 1e-6);
  EXPECT_NEAR(q.observed_mean_entropy, entropy(m), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(AllPaths, GridQualityPath, testing::kAllPaths, testing::path_name);

TEST(GridQuality, EmptyGridAndMismatchedPlanes) {
  const GridQuality q = grid_quality(EvidenceGrid(geo(0, 0)));
  EXPECT_EQ(q.cells, 0U);
  EXPECT_EQ(q.mean_entropy, 0.0);
  std::vector<float> v4(4, 0.25F), v5(5, 0.25F);
  EXPECT_THROW((void)grid_quality(ConstMassPlanes{v4, v4, v5, v4}), std::invalid_argument);
}

}  // namespace
}  // namespace evigrid
