// libFuzzer target for the persistent map loader (src/map_store.cpp). The first input byte picks
// whether the rest is loaded as it is (the checksums then stop almost every mutation at the first
// chunk) or after tests/support/map_file_reseal.hpp recomputed every checksum, so that mutated
// values reach the loader's value checks. The loader is asked for the tiling the header names
// (when plausible), so mutations get past the tiling check too. Invariants (a violation traps):
//  * the loader returns a map or throws MapFileError, nothing else (no other exception, no crash);
//  * a loaded map holds only values a map can: masses in [0, 1] summing to 1, conflicts and hidden
//    beliefs in [0, 1], camera weights in (0, 1], accumulators finite and ≥ 0, known states.
// Built only with EVIGRID_FUZZ=ON; run by tools/fuzz.sh --target fuzz_map_load.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "evigrid/map_store.hpp"
#include "tests/support/map_file_reseal.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using evigrid::fuzz::check;

bool unit(float v) { return v >= 0.0F && v <= 1.0F; }

void check_loaded(const evigrid::StoredMap& m) {
  check(std::isfinite(m.origin.northing_m) && std::isfinite(m.origin.easting_m), "a finite origin");
  for (const evigrid::TileCoord c : m.map.tile_coords()) {
    const evigrid::MapTile& t = *m.map.find_tile(c);
    for (const evigrid::EvidenceGrid* g : {&t.fused, &t.laser, &t.stereo}) {
      for (std::size_t i = 0; i < g->cells(); ++i) {
        const evigrid::Bba b = g->at(i);
        check(unit(b.empty) && unit(b.free) && unit(b.occ) && unit(b.omega), "masses in [0, 1]");
        check(std::abs(b.empty + b.free + b.occ + b.omega - 1.0F) <= 1e-3F, "masses sum to 1");
      }
    }
    for (std::size_t i = 0; i < t.hidden.size(); ++i) {
      check(unit(t.conflict_arrived[i]) && unit(t.conflict_left[i]) && unit(t.hidden[i]), "conflicts and hidden beliefs in [0, 1]");
      check(t.camera[i] > 0.0F && t.camera[i] <= 1.0F, "camera weights in (0, 1]");
    }
  }
  for (const evigrid::TileCoord c : m.lifelong.tile_coords()) {
    const evigrid::LifelongTile& t = *m.lifelong.find_tile(c);
    for (std::size_t i = 0; i < t.state.size(); ++i) {
      check(t.state[i] <= static_cast<std::uint8_t>(evigrid::LifelongState::kFO), "known states");
      check(std::isfinite(t.accumulator_s[i]) && t.accumulator_s[i] >= 0.0F, "accumulators are times");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1U) != 0) evigrid::test::reseal_map_file(bytes);
  static const std::string file = evigrid::fuzz::scratch_path("map").string();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    check(static_cast<bool>(out), "the input file is written");
  }
  using evigrid::test::MapFileLayout;
  evigrid::GlobalMapParams expected{0.4, 8};
  const auto resolution = evigrid::test::read_at<double>(bytes, 12);
  const auto tile_cells = evigrid::test::read_at<std::int32_t>(bytes, MapFileLayout::kTileCellsAt);
  if (resolution > 0.0 && tile_cells > 0 && tile_cells <= 64) expected = {resolution, tile_cells};
  try {
    check_loaded(evigrid::load_map(file, expected));
  } catch (const evigrid::MapFileError&) {
    // refused: what a damaged file must get
  }
  return 0;
}
