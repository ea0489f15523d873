// Test helper: grids written and compared as literal matrices (one string per row iy, one char per
// column ix), the way grid_map's tests state expected grids.
#pragma once

#include <string>
#include <vector>

#include "evigrid/grid.hpp"

namespace evigrid::testing {

/// 'O' where m(O) > m(F) and m(O) > 0, 'F' where m(F) > m(O), '.' where the cell is vacuous,
/// '?' otherwise (mass only on Ω and ∅, or a tie).
inline std::vector<std::string> render(const EvidenceGrid& g) {
  const GridGeometry& geo = g.geometry();
  std::vector<std::string> rows;
  for (int iy = 0; iy < geo.height; ++iy) {
    std::string r;
    for (int ix = 0; ix < geo.width; ++ix) {
      const Bba m = g.at(CellIndex{ix, iy});
      if (m.occ > m.free && m.occ > 0.0F) {
        r += 'O';
      } else if (m.free > m.occ) {
        r += 'F';
      } else if (m.omega == 1.0F) {
        r += '.';
      } else {
        r += '?';
      }
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace evigrid::testing
