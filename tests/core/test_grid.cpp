// EvidenceGrid geometry and storage.
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "evigrid/grid.hpp"

namespace evigrid {
namespace {

TEST(GridGeometry, PointOnBorderBelongsToUpperCell) {
  GridGeometry g{0.4, -10.0, -5.0, 50, 25, Frame::kVehicle};
  for (int k = 0; k < 50; ++k) {
    const double x = g.origin_x_m + k * g.resolution_m;  // exact border of cell k
    auto c = g.cell_of(x, 0.0);
    ASSERT_TRUE(c.has_value()) << k;
    EXPECT_EQ(c->ix, k) << "x=" << x;
  }
  // Just below a border stays in the lower cell.
  auto c = g.cell_of(std::nextafter(g.origin_x_m + 7 * 0.4, -1e9), 0.0);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->ix, 6);
}

TEST(GridGeometry, OutsideIsNullopt) {
  GridGeometry g{0.5, 0.0, 0.0, 4, 3, Frame::kWorld};
  EXPECT_FALSE(g.cell_of(-1e-12, 0.1));
  EXPECT_FALSE(g.cell_of(2.0, 0.1));  // upper border belongs to cell 4, outside
  EXPECT_TRUE(g.cell_of(1.999999, 1.4999));
  EXPECT_FALSE(g.cell_of(0.1, 1.5));
  EXPECT_FALSE(g.cell_of(std::nan(""), 0.0));
}

TEST(EvidenceGrid, StartsVacuousAndCopiesDeeply) {
  EvidenceGrid a(GridGeometry{1.0, 0, 0, 17, 3, Frame::kVehicle});
  EXPECT_EQ(a.at(std::size_t{50}), kVacuous);
  a.set(CellIndex{2, 1}, Bba{0.0F, 0.7F, 0.0F, 0.3F});
  EvidenceGrid b = a;
  a.reset_vacuous();
  EXPECT_EQ(b.at(CellIndex{2, 1}).free, 0.7F);
  EXPECT_EQ(a.at(CellIndex{2, 1}), kVacuous);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.free().data()) % 64, 0U);
}

}  // namespace
}  // namespace evigrid
