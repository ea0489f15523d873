// The persistent map: save → load → continue equals an uninterrupted run; interrupted saves keep
// the previous file; damaged and mismatched files are refused with the file named.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "evigrid/atomic_file.hpp"
#include "evigrid/map_store.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/files.hpp"
#include "tests/support/map_file_reseal.hpp"
#include "tests/support/temp_dir.hpp"

namespace evigrid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A folder of its own per test, removed at the end.
struct TempDir : test::TempDir {
  TempDir() : test::TempDir("evigrid_map_store_") {}
};

GlobalMapParams tiling() { return GlobalMapParams{0.4, 32}; }

/// A local grid of seeded random evidence: a wall band occupied, the rest free or unknown.
EvidenceGrid random_local(std::mt19937& rng) {
  EvidenceGrid g(GridGeometry{0.4, -4.0, -6.0, 30, 30, Frame::kVehicle});
  std::uniform_real_distribution<float> u(0.0F, 1.0F);
  for (std::size_t i = 0; i < g.cells(); ++i) {
    const float r = u(rng);
    if (r < 0.2F) g.set(i, Bba{0.0F, 0.0F, 0.7F, 0.3F});
    else if (r < 0.7F) g.set(i, Bba{0.0F, 0.6F * u(rng), 0.0F, 0.0F});
    else continue;
    Bba m = g.at(i);
    m.omega = 1.0F - m.free - m.occ;
    g.set(i, m);
  }
  return g;
}

/// Runs frames [first, last) of a seeded drive into map + life-long layer.
void drive(GlobalMap& map, LifelongLayer& ll, int first, int last) {
  TemporalParams tp;
  tp.stereo_independence = 0.3F;  // the fused cells keep a camera weight (saved with the map)
  LifelongParams lp;
  MergeReport report;
  for (int f = first; f < last; ++f) {
    std::mt19937 rng(1000U + static_cast<unsigned>(f));  // per frame: continuing needs no RNG state
    const EvidenceGrid local = random_local(rng);
    // Every other occupied cell of every third frame is an obstacle outside the laser band.
    std::vector<float> hidden(local.cells(), 0.0F);
    for (std::size_t i = 0; f % 3 == 0 && i < local.cells(); i += 2) hidden[i] = local.at(i).occ > 0.0F ? 0.5F : 0.0F;
    const Pose2 pose{0.7 * f, 0.1 * f, 0.02 * f};
    // Half the occupied mass of every fourth occupied cell came from the camera.
    std::vector<float> stereo_occ(local.cells(), 0.0F);
    for (std::size_t i = 0; i < local.cells(); i += 4) stereo_occ[i] = 0.5F * local.at(i).occ;
    merge_into_global(map, local, pose, tp, MapLayer::kFused, report, hidden, stereo_occ);
    ll.update(report, from_micros(1'000'000LL + f * 80'000LL), 5.0, lp);
    MergeReport other;
    merge_into_global(map, local, pose, tp, MapLayer::kLaser, other);
  }
}

/// A map and its life-long layer after frames [first, last) of the seeded drive.
struct DrivenMap {
  DrivenMap(int first, int last) { drive(map, ll, first, last); }
  void save(const fs::path& file, MapOrigin origin = {}) const { save_map(file, map, ll, origin); }
  GlobalMap map{tiling()};
  LifelongLayer ll{tiling()};
};

/// What load_map says when it refuses `file` under `tiling`; empty when it loads.
std::string load_error(const fs::path& file, const GlobalMapParams& t = tiling()) {
  try {
    (void)load_map(file, t);
  } catch (const MapFileError& e) {
    return e.what();
  }
  return {};
}

template <class T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
bool same(const EvidenceGrid& a, const EvidenceGrid& b) {
  auto eq = [](std::span<const float> x, std::span<const float> y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
  };
  return a.geometry() == b.geometry() && eq(a.empty(), b.empty()) && eq(a.free(), b.free()) &&
         eq(a.occ(), b.occ()) && eq(a.omega(), b.omega());
}

void expect_identical(const GlobalMap& a, const LifelongLayer& la, const GlobalMap& b, const LifelongLayer& lb) {
  ASSERT_EQ(a.tile_coords(), b.tile_coords());
  for (const TileCoord c : a.tile_coords()) {
    const MapTile& x = *a.find_tile(c);
    const MapTile& y = *b.find_tile(c);
    EXPECT_TRUE(same(x.fused, y.fused) && same(x.laser, y.laser) && same(x.stereo, y.stereo));
    EXPECT_TRUE(same(x.conflict_arrived, y.conflict_arrived) && same(x.conflict_left, y.conflict_left));
    EXPECT_TRUE(same(x.hidden, y.hidden));
    EXPECT_TRUE(same(x.camera, y.camera));
  }
  ASSERT_EQ(la.tile_coords(), lb.tile_coords());
  for (const TileCoord c : la.tile_coords()) {
    const LifelongTile& x = *la.find_tile(c);
    const LifelongTile& y = *lb.find_tile(c);
    EXPECT_TRUE(same(x.state, y.state) && same(x.accumulator_s, y.accumulator_s) &&
                same(x.last_update_us, y.last_update_us) && same(x.last_clock_us, y.last_clock_us));
  }
  EXPECT_EQ(la.clock(), lb.clock());
}

/// A sound saved map as bytes, with where its map and life-long tiles start, to patch a value and
/// load the result resealed (checksums recomputed: only the value checks can refuse it).
struct PatchableMap {
  PatchableMap() {
    m.save(dir / "good.evigmap");
    good = evigrid::test::file_bytes(dir / "good.evigmap");
  }
  /// What load_map says of the good bytes after `patch`, written to bad.evigmap; empty when it loads.
  std::string load_patched(const std::function<void(std::string&)>& patch) const {
    std::string bad = good;
    patch(bad);
    EXPECT_TRUE(evigrid::test::reseal_map_file(bad));
    std::ofstream(dir / "bad.evigmap", std::ios::binary | std::ios::trunc) << bad;
    return load_error(dir / "bad.evigmap");
  }
  [[nodiscard]] fs::path bad_file() const { return dir / "bad.evigmap"; }

  TempDir dir;
  DrivenMap m{0, 5};
  std::string good;
  evigrid::test::MapFileLayout layout{3, tiling().tile_cells};
  std::size_t tile0 = evigrid::test::MapFileLayout::kHeader + 4;     // the first map tile
  std::size_t ll0 = tile0 + m.map.tile_count() * (layout.map_tile + 4);  // the first life-long tile
};

TEST(MapStore, SaveLoadContinueEqualsUninterruptedRun) {
  const TempDir dir;
  const fs::path file = dir / "drive.evigmap";
  GlobalMap whole(tiling());
  LifelongLayer whole_ll(tiling());
  drive(whole, whole_ll, 0, 40);

  const DrivenMap first(0, 25);
  first.save(file, MapOrigin{5734000.0, 620000.0});
  StoredMap loaded = load_map(file, tiling());
  EXPECT_EQ(loaded.origin, (MapOrigin{5734000.0, 620000.0}));
  expect_identical(first.map, first.ll, loaded.map, loaded.lifelong);
  drive(loaded.map, loaded.lifelong, 25, 40);
  ASSERT_GT(whole.tile_count(), 1U);
  bool camera_weights = false;  // the drive gave the camera plane something to carry
  whole.for_each_tile([&](const MapTile& t) {
    camera_weights = camera_weights || std::any_of(t.camera.begin(), t.camera.end(), [](float c) { return c < 1.0F; });
  });
  EXPECT_TRUE(camera_weights);
  expect_identical(whole, whole_ll, loaded.map, loaded.lifelong);
}

// The bytes of a version-3 file rewritten as the version 2 that had no camera plane: each map
// tile loses its last plane, every checksum and the trailer's length are recomputed (format in
// map_store.hpp). `version` lets a test write other version numbers.
std::string as_version_2(const std::string& v3, std::uint32_t version = 2) {
  using evigrid::test::MapFileLayout;
  const MapFileLayout layout(3, tiling().tile_cells);
  const MapFileLayout old_layout(2, tiling().tile_cells);
  constexpr std::size_t kHeader = MapFileLayout::kHeader;
  const auto map_tiles = evigrid::test::read_at<std::uint64_t>(v3, MapFileLayout::kMapTilesAt);
  // The same chunks with the camera plane cut and a placeholder checksum; reseal computes them all.
  std::string out = v3.substr(0, kHeader + 4);
  evigrid::test::write_at(out, MapFileLayout::kVersionAt, version);
  std::size_t at = kHeader + 4;
  for (std::uint64_t i = 0; i < map_tiles; ++i, at += layout.map_tile + 4) {
    out += v3.substr(at, old_layout.map_tile) + std::string(4, '\0');
  }
  out += v3.substr(at);  // life-long tiles and the trailer
  evigrid::test::reseal_map_file(out);
  return out;
}

TEST(MapStore, AVersion2MapLoadsWithCameraWeightsOneAndOtherVersionsAreRefused) {
  // A life-long map outlives the build that made it: the format before the camera plane loads.
  const TempDir dir;
  const DrivenMap m(0, 25);
  m.save(dir / "v3.evigmap");
  const std::string v3 = evigrid::test::file_bytes(dir / "v3.evigmap");
  std::ofstream(dir / "v2.evigmap", std::ios::binary) << as_version_2(v3);
  const StoredMap v2 = load_map(dir / "v2.evigmap", tiling());
  ASSERT_EQ(v2.map.tile_coords(), m.map.tile_coords());
  for (const TileCoord c : m.map.tile_coords()) {
    const MapTile& x = *m.map.find_tile(c);
    const MapTile& y = *v2.map.find_tile(c);
    EXPECT_TRUE(same(x.fused, y.fused) && same(x.laser, y.laser) && same(x.stereo, y.stereo) && same(x.hidden, y.hidden));
    EXPECT_TRUE(std::all_of(y.camera.begin(), y.camera.end(), [](float w) { return w == 1.0F; }));
  }
  EXPECT_EQ(v2.lifelong.clock(), m.ll.clock());
  // Saved again, it is a version-3 file.
  save_map(dir / "again.evigmap", v2.map, v2.lifelong, v2.origin);
  EXPECT_EQ(load_map(dir / "again.evigmap", tiling()).map.tile_count(), m.map.tile_count());
  for (const std::uint32_t bad : {1U, 4U}) {
    std::ofstream(dir / "bad.evigmap", std::ios::binary) << as_version_2(v3, bad);
    EXPECT_THAT(load_error(dir / "bad.evigmap"), HasSubstr("version " + std::to_string(bad) + ", this build reads versions 2 to 3"));
  }
}

TEST(MapStore, ABitFlipInTheVersionFieldIsACorruptFileNotAnotherVersion) {
  const TempDir dir;
  DrivenMap(0, 3).save(dir / "m.evigmap");
  std::string bytes = evigrid::test::file_bytes(dir / "m.evigmap");
  using evigrid::test::MapFileLayout;
  bytes[MapFileLayout::kVersionAt + 2] = static_cast<char>(bytes[MapFileLayout::kVersionAt + 2] ^ 0x40);  // 3 -> 4194307
  std::ofstream(dir / "flipped.evigmap", std::ios::binary) << bytes;
  const std::string error = load_error(dir / "flipped.evigmap");
  EXPECT_THAT(error, HasSubstr("byte " + std::to_string(MapFileLayout::kHeader) + ": checksum mismatch in the header: the file is corrupt"));
  EXPECT_THAT(error, HasSubstr("it says version 4194307"));
  EXPECT_THAT(error, ::testing::Not(HasSubstr("map file version")));
}

TEST(MapStore, LifelongClocksNoMapCanHoldAreRefused) {
  // The started flag is 0 or 1, clock times are not negative, and no cell's timeout clock is later
  // than the layer's (such a cell would never time out).
  const PatchableMap p;
  const std::size_t cells = p.layout.cells;
  const std::size_t update0 = p.ll0 + 8 + cells * 5, clock0 = update0 + cells * 8;
  const std::size_t cell = 37;
  const auto timeout_clock = evigrid::test::read_at<std::int64_t>(p.good, 49);
  ASSERT_GT(timeout_clock, 0);
  const auto write_and_load = [&](const std::function<void(std::string&)>& patch) { return p.load_patched(patch); };
  using evigrid::test::write_at;
  EXPECT_THAT(write_and_load([](std::string& b) { write_at<std::uint8_t>(b, 40, 7); }),
              HasSubstr("byte 40: the life-long clock's started flag is 7, not 0 or 1"));
  EXPECT_THAT(write_and_load([](std::string& b) { write_at<std::int64_t>(b, 41, -5); }),
              HasSubstr("byte 41: the life-long clock's last update -5 us is negative"));
  EXPECT_THAT(write_and_load([](std::string& b) { write_at<std::int64_t>(b, 49, -5); }),
              HasSubstr("byte 49: the life-long timeout clock -5 us is negative"));
  EXPECT_THAT(write_and_load([&](std::string& b) { write_at<std::int64_t>(b, update0 + cell * 8, -1); }),
              HasSubstr("byte " + std::to_string(update0 + cell * 8) + ": life-long tile"));
  EXPECT_THAT(write_and_load([&](std::string& b) { write_at<std::int64_t>(b, update0 + cell * 8, -1); }),
              HasSubstr("cell 37: observation time -1 us is negative"));
  EXPECT_THAT(write_and_load([&](std::string& b) { write_at<std::int64_t>(b, clock0 + cell * 8, timeout_clock + 1); }),
              HasSubstr("byte " + std::to_string(clock0 + cell * 8) + ": life-long tile"));
  EXPECT_THAT(write_and_load([&](std::string& b) { write_at<std::int64_t>(b, clock0 + cell * 8, timeout_clock + 1); }),
              HasSubstr("cell 37: timeout clock " + std::to_string(timeout_clock + 1) + " us outside [0, " +
                        std::to_string(timeout_clock) + "]"));
  // At the layer's clock exactly (a cell observed in the last update) it loads.
  EXPECT_EQ(write_and_load([&](std::string& b) { write_at<std::int64_t>(b, clock0 + cell * 8, timeout_clock); }), "");
}

TEST(MapStore, TruncatedFileIsRefusedNamingIt) {
  const TempDir dir;
  const fs::path file = dir / "short.evigmap";
  const DrivenMap m(0, 5);
  m.save(file);
  const auto full = fs::file_size(file);
  for (const auto cut : {full - 1, full / 2, std::uintmax_t{20}, std::uintmax_t{0}}) {
    fs::resize_file(file, cut);
    EXPECT_THAT(load_error(file), HasSubstr(file.string())) << "truncated to " << cut << " bytes";
    m.save(file);
  }
}

TEST(MapStore, CorruptByteIsRefused) {
  const TempDir dir;
  const fs::path file = dir / "corrupt.evigmap";
  DrivenMap(0, 5).save(file);
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 3));
  f.put('\x5A');
  f.close();
  EXPECT_THAT(load_error(file), HasSubstr("checksum"));
}

TEST(MapStore, ValuesNoMapCanHoldAreRefusedDespiteValidChecksums) {
  // A writer's bug is not a disk's: the checksums pass, the values do not.
  const PatchableMap p;
  const std::size_t tile0 = p.tile0, ll0 = p.ll0;
  const auto& layout = p.layout;
  std::string same_bytes = p.good;
  ASSERT_TRUE(evigrid::test::reseal_map_file(same_bytes));
  ASSERT_EQ(same_bytes, p.good);  // resealing a sound file changes nothing
  struct Case {
    std::size_t at;
    float value;
    const char* says;
  };
  const std::size_t cell = 37;
  const Case cases[] = {
      {tile0 + layout.map_value(2, cell), std::numeric_limits<float>::quiet_NaN(), "fused layer, cell 37: mass nan outside [0, 1]"},
      {tile0 + layout.map_value(5, cell), -0.25F, "laser-only layer, cell 37: mass -0.250000 outside [0, 1]"},
      {tile0 + layout.map_value(8, cell), 0.5F, "stereo-only layer, cell 37: masses sum to"},
      {tile0 + layout.map_value(14, cell), 2.0F, "cell 37: hidden belief 2.000000 out of range"},
      {tile0 + layout.map_value(15, cell), 0.0F, "cell 37: camera weight 0.000000 out of range"},
      {ll0 + layout.accumulator(cell), -1.0F, "cell 37: accumulator -1.000000 is not a time"},
      {ll0 + layout.accumulator(cell), std::numeric_limits<float>::infinity(), "accumulator inf is not a time"},
  };
  for (const Case& c : cases) {
    const std::string error = p.load_patched([&](std::string& b) { evigrid::test::write_at(b, c.at, c.value); });
    EXPECT_THAT(error, HasSubstr(c.says));
    // The offset named is where the value lies (for a bad sum the cell's m(∅), patched here).
    EXPECT_THAT(error, HasSubstr(p.bad_file().string() + ": byte " + std::to_string(c.at) + ":")) << c.says;
  }
  const std::string bad_state =
      p.load_patched([&](std::string& b) { evigrid::test::write_at<std::uint8_t>(b, ll0 + 8 + cell, 9); });
  EXPECT_THAT(bad_state, HasSubstr("byte " + std::to_string(ll0 + 8 + cell) + ": life-long tile"));
  EXPECT_THAT(bad_state, HasSubstr("cell 37: unknown state 9"));
  EXPECT_THAT(p.load_patched([](std::string& b) {
                evigrid::test::write_at(b, evigrid::test::MapFileLayout::kOriginAt,
                                        std::numeric_limits<double>::quiet_NaN());
              }),
              HasSubstr("byte 24: the world origin is not a finite UTM position"));
}

TEST(MapStore, TileCoordinatesBeyondAnyMapsReachAreRefused) {
  // A checksum-valid tile at (INT32_MIN, INT32_MAX) once mapped a whole log and then crashed the
  // whole-map image; the bound is 4000 km from the world origin (32 cells of 0.4 m: 12.8 m tiles).
  const PatchableMap p;
  const std::size_t tile0 = p.tile0, ll0 = p.ll0;
  constexpr std::int32_t far = 333'333;  // tiles: the far corner 4266.7 km out
  struct Case {
    std::size_t at;
    std::int32_t tx, ty;
    std::size_t says_at;
    const char* says;
  };
  const Case cases[] = {
      {tile0, INT32_MIN, INT32_MAX, tile0, "map tile (-2147483648, 2147483647) lies 27487791 km from the world origin"},
      {tile0, 0, far, tile0 + 4, "map tile (0, 333333) lies 4267 km"},
      {tile0, -far, 0, tile0, "map tile (-333333, 0) lies 4267 km"},
      {ll0, far, 0, ll0, "life-long tile (333333, 0) lies 4267 km"},
  };
  for (const Case& c : cases) {
    const std::string error = p.load_patched([&](std::string& b) {
      evigrid::test::write_at(b, c.at, c.tx);
      evigrid::test::write_at(b, c.at + 4, c.ty);
    });
    EXPECT_THAT(error, HasSubstr(c.says));
    EXPECT_THAT(error, HasSubstr("beyond the 4000 km"));
    EXPECT_THAT(error, HasSubstr(p.bad_file().string() + ": byte " + std::to_string(c.says_at) + ":")) << c.says;
  }
  // Just inside the bound loads: a tile whose far corner is 3999.99 km out.
  EXPECT_EQ(p.load_patched([&](std::string& b) { evigrid::test::write_at(b, tile0, std::int32_t{-312'499}); }), "");
}

TEST(MapStore, MismatchedTilingAndForeignFilesAreRefused) {
  const TempDir dir;
  DrivenMap(0, 3).save(dir / "a.evigmap");
  EXPECT_THAT(load_error(dir / "a.evigmap", GlobalMapParams{0.2, 32}), HasSubstr("mismatched"));
  // The config keys, and values exact enough to tell 0.4 from 0.4000001 (std::to_string printed
  // both as 0.400000).
  EXPECT_THAT(load_error(dir / "a.evigmap", GlobalMapParams{0.4000001, 64}),
              HasSubstr((dir / "a.evigmap").string() + ": byte 12: the map has grid.resolution_m 0.4 and "
                        "grid.tile_cells 32, the configuration 0.4000001 and 64 (a mismatched map"));
  std::ofstream(dir / "b.evigmap") << "P6 this is a picture, not a map";
  EXPECT_THAT(load_error(dir / "b.evigmap"), HasSubstr((dir / "b.evigmap").string()));
  EXPECT_THAT(load_error(dir / "missing.evigmap"), HasSubstr((dir / "missing.evigmap").string()));
}

TEST(MapStore, SavesNeverFollowASymlinkAtATemporaryNameAndLeaveNoTemporaryFile) {
  const TempDir dir;
  const fs::path file = dir / "m.evigmap";
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "not a map";
  // The name a save once used (pid alone), planted as a symlink: it was opened with O_TRUNC and
  // followed, so the save overwrote the victim and then renamed the link over the map.
  fs::create_symlink(victim, file.string() + ".saving." + std::to_string(::getpid()));
  const DrivenMap m(0, 3);
  m.save(file);
  m.save(file);
  EXPECT_EQ(evigrid::test::file_bytes(victim), "not a map");
  EXPECT_FALSE(fs::is_symlink(file));
  EXPECT_EQ(load_error(file), "");
  // A save that fails (the target is a folder with something in it) removes its temporary file.
  fs::create_directories(dir / "busy.evigmap" / "x");
  EXPECT_THROW(m.save(dir / "busy.evigmap"), MapFileError);
  std::size_t temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) {
    const std::string name = e.path().filename().string();
    temporaries += name.find(".saving.") != std::string::npos && !fs::is_symlink(e.path()) ? 1U : 0U;
  }
  EXPECT_EQ(temporaries, 0U);
}

TEST(MapStore, ASaveTheDiskCannotHoldFailsNamingTheFileAndLeavesThePreviousMap) {
  const TempDir dir;
  const fs::path file = dir / "full.evigmap";
  DrivenMap(0, 3).save(file);
  const std::string before = evigrid::test::file_bytes(file);
  const DrivenMap longer(0, 8);  // a different map: had the save gone through, the bytes would differ
  std::string error;
  {
    const evigrid::test::FileSizeLimit limit(before.size() / 2);
    ASSERT_TRUE(limit.ok());
    try {
      longer.save(file);
    } catch (const MapFileError& e) {
      error = e.what();
    }
  }
  EXPECT_THAT(error, HasSubstr("full.evigmap"));
  EXPECT_THAT(error, HasSubstr("write failed"));
  EXPECT_EQ(evigrid::test::file_bytes(file), before);
  EXPECT_EQ(load_error(file), "");
  for (const auto& e : fs::directory_iterator(dir.path)) {
    EXPECT_EQ(e.path().filename().string().find(".saving."), std::string::npos) << e.path();
  }
  longer.save(file);  // with room again, the same save goes through
  EXPECT_NE(evigrid::test::file_bytes(file), before);
}

TEST(MapStore, KillDuringSaveLeavesThePreviousMapLoadable) {
  const TempDir dir;
  const fs::path file = dir / "killed.evigmap";
  const DrivenMap small(0, 3);
  small.save(file);
  for (int attempt = 0; attempt < 3; ++attempt) {
    int pipefd[2];
    ASSERT_EQ(::pipe(pipefd), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(pipefd[0]);
      (void)!::write(pipefd[1], "x", 1);
      for (;;) {
        try {
          small.save(file);  // each save writes, fsyncs and renames
        } catch (...) {
        }
      }
    }
    ::close(pipefd[1]);
    char c;
    ASSERT_EQ(::read(pipefd[0], &c, 1), 1);
    ::close(pipefd[0]);
    ::usleep(static_cast<useconds_t>(2000 + attempt * 7000));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_NO_THROW(load_map(file, tiling())) << "attempt " << attempt;
  }
  // What the killed saves left beside the map goes at the next run's first save (MapSaveSink).
  const auto temporaries = [&] {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) n += e.path().filename().string().find(".saving.") != std::string::npos;
    return n;
  };
  const std::size_t left = temporaries();
  EXPECT_EQ(remove_abandoned_temporaries(file).size(), left);
  EXPECT_EQ(temporaries(), 0U);
  EXPECT_NO_THROW(load_map(file, tiling()));
}

}  // namespace
}  // namespace evigrid
