// Saving and loading the persistent map (format in include/evigrid/map_store.hpp).
#include "evigrid/map_store.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "evigrid/atomic_file.hpp"

namespace evigrid {

namespace {

constexpr char kMagic[8] = {'E', 'V', 'I', 'G', 'M', 'A', 'P', '1'};
constexpr char kEndMagic[8] = {'E', 'V', 'I', 'G', 'E', 'N', 'D', '1'};
constexpr std::uint32_t kVersion = 3;  // 2: the hidden plane of each map tile; 3: its camera plane
constexpr std::uint32_t kOldestReadable = 2;  // a version-2 map loads with camera weights 1

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

// Values are written and read as they lie in memory: the format is little-endian, and so must be
// the machine (every target evigrid runs on is).
static_assert(std::endian::native == std::endian::little, "map_store reads and writes little-endian values in place");

/// Writes plain values (this machine and the format are little-endian) straight to a file through
/// a fixed buffer, keeping the CRC-32 of the current chunk as it goes: a save never holds the whole
/// file in memory (a map of a long drive is hundreds of MB). Write errors are thrown as MapFileError
/// naming the file.
class Writer {
 public:
  explicit Writer(AtomicFile& file) : file_(file) { buffer_.resize(kBufferBytes); }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put_raw(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_span(std::span<const T> s) {
    put_raw(reinterpret_cast<const char*>(s.data()), s.size_bytes());
  }
  void put_raw(const char* p, std::size_t n) {
    crc_ = crc32(p, n, crc_);
    total_ += n;
    while (n > 0) {
      const std::size_t k = std::min(n, buffer_.size() - used_);
      std::memcpy(buffer_.data() + used_, p, k);
      used_ += k;
      p += k;
      n -= k;
      if (used_ == buffer_.size()) flush();
    }
  }
  /// Starts a checksummed chunk; seal() appends the CRC-32 of everything put since.
  void begin_chunk() { crc_ = 0; }
  void seal() {
    const std::uint32_t c = crc_;
    put(c);
  }
  [[nodiscard]] std::size_t size() const { return total_; }
  void flush() {
    file_.write(buffer_.data(), used_);
    used_ = 0;
  }

 private:
  static constexpr std::size_t kBufferBytes = 1U << 20;
  AtomicFile& file_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::size_t total_ = 0;
  std::uint32_t crc_ = 0;
};

/// Reads plain values from a file through a stream, keeping the CRC-32 of the current chunk: a load
/// holds one tile at a time, not the whole file. A read past the end is "truncated" at its offset.
class Reader {
 public:
  Reader(const std::filesystem::path& file, std::string name) : in_(file, std::ios::binary), file_(std::move(name)) {
    if (!in_) throw MapFileError(file_ + ": cannot open the map file");
    std::error_code ec;
    size_ = static_cast<std::size_t>(std::filesystem::file_size(file, ec));
    if (ec) throw MapFileError(file_ + ": cannot read the file size: " + ec.message());
  }
  template <class T>
  T get(const char* what) {
    T v;
    get_raw(reinterpret_cast<char*>(&v), sizeof(T), what);
    return v;
  }
  template <class T>
  void get_span(std::span<T> out, const char* what) {
    get_raw(reinterpret_cast<char*>(out.data()), out.size_bytes(), what);
  }
  void get_raw(char* out, std::size_t n, const char* what) {
    if (pos_ + n > size_) {
      fail(pos_, std::string("truncated: the file ends while reading ") + what + " (" + std::to_string(size_) +
                     " bytes in the file)");
    }
    in_.read(out, static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(in_.gcount()) != n) fail(pos_, std::string("read failed while reading ") + what);
    crc_ = crc32(out, n, crc_);
    pos_ += n;
  }
  /// Starts a checksummed chunk; check() reads the CRC-32 that ends it and compares.
  void begin_chunk() { crc_ = 0; }
  void check(const std::string& chunk) {
    const std::size_t at = pos_;
    if (!checksum_matches()) fail(at, "checksum mismatch in " + chunk + ": the file is corrupt");
  }
  /// Reads the CRC-32 that ends the chunk; whether it matches.
  bool checksum_matches() {
    const std::uint32_t computed = crc_;
    return get<std::uint32_t>("a checksum") == computed;
  }
  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw MapFileError(file_ + ": byte " + std::to_string(at) + ": " + what);
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  std::ifstream in_;
  std::string file_;
  std::size_t size_ = 0;
  std::size_t pos_ = 0;
  std::uint32_t crc_ = 0;
};

void put_grid(Writer& w, const EvidenceGrid& g) {
  w.put_span(g.empty());
  w.put_span(g.free());
  w.put_span(g.occ());
  w.put_span(g.omega());
}

void get_grid(Reader& r, EvidenceGrid& g) {
  r.get_span(g.empty(), "a map tile");
  r.get_span(g.free(), "a map tile");
  r.get_span(g.occ(), "a map tile");
  r.get_span(g.omega(), "a map tile");
}

std::string tile_name(const char* kind, std::int32_t tx, std::int32_t ty) {
  return std::string(kind) + " tile (" + std::to_string(tx) + ", " + std::to_string(ty) + ")";
}

// A tile whose corner lies farther than this from the world origin (a whole-km UTM point near the
// first fix) is refused: a UTM zone is 668 km wide at the equator and its projection is useless far
// outside it, so no map reaches 4000 km; a writer's bug can, and rasters and cell indices of such
// a map would overflow (a tile at INT32_MIN used to crash the whole-map image).
constexpr double kMaxTileReachM = 4.0e6;

void check_tile_coord(const Reader& r, std::size_t at, const char* kind, TileCoord c, const GlobalMapParams& tiling) {
  const double tile_m = tiling.tile_cells * tiling.resolution_m;
  const std::array<std::pair<std::int32_t, std::size_t>, 2> parts{{{c.tx, at}, {c.ty, at + 4}}};
  for (const auto& [v, offset] : parts) {
    // The far corner of tile v is at v·tile_m (v < 0) or (v + 1)·tile_m.
    const double reach_m = (std::abs(static_cast<double>(v)) + (v >= 0 ? 1.0 : 0.0)) * tile_m;
    if (reach_m > kMaxTileReachM) {
      r.fail(offset, tile_name(kind, c.tx, c.ty) + " lies " + std::to_string(std::llround(reach_m / 1000.0)) +
                         " km from the world origin, beyond the 4000 km any map can reach (corrupt)");
    }
  }
}

// A checksum proves that the bytes are the ones written, not that the writer wrote a map: every
// value must also be one a map can hold, or a damaged writer's file would feed NaN or masses that
// do not sum to 1 into the next drive. `at` is the byte offset of the tile's first plane value.
constexpr float kMassSlack = 1e-3F;  // float rounding of masses that sum to 1, with a wide margin

bool unit_interval(float v) { return v >= 0.0F && v <= 1.0F; }  // false for NaN

void check_map_tile_values(const Reader& r, std::size_t at, const MapTile& t, std::size_t cells, bool camera_plane) {
  const std::string name = tile_name("map", t.coord.tx, t.coord.ty);
  const auto offset = [&](std::size_t plane, std::size_t cell) { return at + (plane * cells + cell) * sizeof(float); };
  const std::array<std::pair<const EvidenceGrid*, const char*>, 3> layers{
      {{&t.fused, "fused"}, {&t.laser, "laser-only"}, {&t.stereo, "stereo-only"}}};
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const EvidenceGrid& g = *layers[l].first;
    const std::array<std::span<const float>, 4> planes{g.empty(), g.free(), g.occ(), g.omega()};
    for (std::size_t i = 0; i < cells; ++i) {
      float sum = 0.0F;
      for (std::size_t p = 0; p < planes.size(); ++p) {
        const float m = planes[p][i];
        if (!unit_interval(m)) {
          r.fail(offset(l * 4 + p, i), name + ", " + layers[l].second + " layer, cell " + std::to_string(i) +
                                           ": mass " + std::to_string(m) + " outside [0, 1] (corrupt)");
        }
        sum += m;
      }
      if (std::abs(sum - 1.0F) > kMassSlack) {
        r.fail(offset(l * 4, i), name + ", " + layers[l].second + " layer, cell " + std::to_string(i) +
                                     ": masses sum to " + std::to_string(sum) + ", not 1 (corrupt)");
      }
    }
  }
  const std::array<std::pair<std::span<const float>, const char*>, 4> extra{{{t.conflict_arrived, "arrived conflict"},
                                                                             {t.conflict_left, "left conflict"},
                                                                             {t.hidden, "hidden belief"},
                                                                             {t.camera, "camera weight"}}};
  for (std::size_t k = 0; k < (camera_plane ? extra.size() : extra.size() - 1); ++k) {
    for (std::size_t i = 0; i < cells; ++i) {
      const float v = extra[k].first[i];
      // A camera weight is in (0, 1]: 0 would be certainty, which the merge never reaches.
      const bool ok = k == 3 ? v > 0.0F && v <= 1.0F : unit_interval(v);
      if (!ok) {
        r.fail(offset(12 + k, i), name + ", cell " + std::to_string(i) + ": " + extra[k].second + " " +
                                      std::to_string(v) + " out of range (corrupt)");
      }
    }
  }
}

void check_lifelong_tile_values(const Reader& r, std::size_t at, const LifelongTile& t, std::size_t cells,
                                const LifelongClock& clock) {
  const std::string name = tile_name("life-long", t.coord.tx, t.coord.ty);
  for (std::size_t i = 0; i < cells; ++i) {
    if (t.state[i] > static_cast<std::uint8_t>(LifelongState::kFO)) {
      r.fail(at + i, name + ", cell " + std::to_string(i) + ": unknown state " + std::to_string(t.state[i]));
    }
  }
  for (std::size_t i = 0; i < cells; ++i) {
    const float a = t.accumulator_s[i];
    if (!(std::isfinite(a) && a >= 0.0F)) {
      r.fail(at + cells + i * sizeof(float), name + ", cell " + std::to_string(i) + ": accumulator " +
                                                 std::to_string(a) + " is not a time (corrupt)");
    }
  }
  // A cell's timeout clock later than the layer's would never time out (the timeout is the
  // difference; the layer's clock only grows, so no map holds one). Its observation time has no
  // upper bound: log stamps may step back, and a gap to a later one counts as 0.
  const std::size_t update_at = at + cells * (1 + sizeof(float));
  const std::size_t clock_at = update_at + cells * sizeof(std::int64_t);
  for (std::size_t i = 0; i < cells; ++i) {
    if (t.last_update_us[i] < 0) {
      r.fail(update_at + i * sizeof(std::int64_t), name + ", cell " + std::to_string(i) + ": observation time " +
                                                       std::to_string(t.last_update_us[i]) + " us is negative (corrupt)");
    }
  }
  for (std::size_t i = 0; i < cells; ++i) {
    const std::int64_t c = t.last_clock_us[i];
    if (c < 0 || c > clock.timeout_clock_us) {
      r.fail(clock_at + i * sizeof(std::int64_t),
             name + ", cell " + std::to_string(i) + ": timeout clock " + std::to_string(c) + " us outside [0, " +
                 std::to_string(clock.timeout_clock_us) + "], the layer's clock in the header (corrupt)");
    }
  }
}

/// Writes the file through `write` into an AtomicFile (atomic_file.hpp: a temporary file beside
/// it, new for every save, created exclusively and never through a symlink, removed on every
/// failure), fsyncs it and renames it over `file`: an interrupted save never damages the previous
/// file. Returns what save_map returns: a warning, or empty.
template <class WriteFn>
std::string write_atomic(const std::filesystem::path& file, WriteFn&& write) {
  try {
    AtomicFile f(file);
    Writer w(f);
    write(w);
    w.flush();
    return f.commit(true);
  } catch (const AtomicFileError& e) {
    throw MapFileError(e.what());
  }
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

std::string save_map(const std::filesystem::path& file, const GlobalMap& map, const LifelongLayer& lifelong,
                     const MapOrigin& origin) {
  if (!(map.params() == lifelong.tiling())) {
    throw MapFileError(file.string() + ": the global map and the life-long layer have different tilings");
  }
  return write_atomic(file, [&](Writer& w) {
    w.begin_chunk();
    w.put_raw(kMagic, sizeof(kMagic));
    w.put(kVersion);
    w.put(map.params().resolution_m);
    w.put(static_cast<std::int32_t>(map.params().tile_cells));
    w.put(origin.northing_m);
    w.put(origin.easting_m);
    const LifelongClock& clock = lifelong.clock();
    w.put(static_cast<std::uint8_t>(clock.started ? 1 : 0));
    w.put(clock.last_update_us);
    w.put(clock.timeout_clock_us);
    w.put(static_cast<std::uint64_t>(map.tile_count()));
    w.put(static_cast<std::uint64_t>(lifelong.tile_count()));
    w.seal();
    map.for_each_tile([&](const MapTile& t) {
      w.begin_chunk();
      w.put(t.coord.tx);
      w.put(t.coord.ty);
      put_grid(w, t.fused);
      put_grid(w, t.laser);
      put_grid(w, t.stereo);
      w.put_span(std::span<const float>(t.conflict_arrived));
      w.put_span(std::span<const float>(t.conflict_left));
      w.put_span(std::span<const float>(t.hidden));
      w.put_span(std::span<const float>(t.camera));
      w.seal();
    });
    lifelong.for_each_tile([&](const LifelongTile& t) {
      w.begin_chunk();
      w.put(t.coord.tx);
      w.put(t.coord.ty);
      w.put_span(std::span<const std::uint8_t>(t.state));
      w.put_span(std::span<const float>(t.accumulator_s));
      w.put_span(std::span<const std::int64_t>(t.last_update_us));
      w.put_span(std::span<const std::int64_t>(t.last_clock_us));
      w.seal();
    });
    const auto total = static_cast<std::uint64_t>(w.size());
    w.begin_chunk();
    w.put_raw(kEndMagic, sizeof(kEndMagic));
    w.put(total);
    w.seal();
  });
}

StoredMap load_map(const std::filesystem::path& file, const GlobalMapParams& expected) {
  Reader r(file, file.string());

  r.begin_chunk();
  char magic[8];
  r.get_raw(magic, sizeof(magic), "the header");
  if (std::memcmp(magic, kMagic, sizeof(magic)) != 0) r.fail(0, "not an evigrid map file (bad magic)");
  const auto version = r.get<std::uint32_t>("the header");
  const bool readable = version >= kOldestReadable && version <= kVersion;
  const std::string versions = "this build reads versions " + std::to_string(kOldestReadable) + " to " + std::to_string(kVersion);
  GlobalMapParams tiling;
  tiling.resolution_m = r.get<double>("the header");
  tiling.tile_cells = r.get<std::int32_t>("the header");
  MapOrigin origin;
  origin.northing_m = r.get<double>("the header");
  origin.easting_m = r.get<double>("the header");
  LifelongClock clock;
  const auto started = r.get<std::uint8_t>("the header");
  clock.started = started != 0;
  clock.last_update_us = r.get<std::int64_t>("the header");
  clock.timeout_clock_us = r.get<std::int64_t>("the header");
  const auto map_tiles = r.get<std::uint64_t>("the header");
  const auto ll_tiles = r.get<std::uint64_t>("the header");
  // The checksum first, the version after: every version so far has this header, so a bit flip in
  // the version field reads as a corrupt file, not as "version 4194307". A file of a later version
  // with another header fails the checksum too, and the message says that it may be one.
  const std::size_t crc_at = r.pos();
  if (!r.checksum_matches()) {
    r.fail(crc_at, readable ? std::string("checksum mismatch in the header: the file is corrupt")
                            : "checksum mismatch in the header: the file is corrupt, or of a version whose header this "
                              "build cannot read (it says version " + std::to_string(version) + ", " + versions + ")");
  }
  if (!readable) r.fail(8, "map file version " + std::to_string(version) + ", " + versions);
  if (!(tiling.resolution_m > 0.0) || tiling.tile_cells <= 0 || tiling.tile_cells > 4096) {
    r.fail(12, "implausible tiling in the header");
  }
  if (!std::isfinite(origin.northing_m) || !std::isfinite(origin.easting_m)) {
    r.fail(24, "the world origin is not a finite UTM position (corrupt)");
  }
  if (started > 1) r.fail(40, "the life-long clock's started flag is " + std::to_string(started) + ", not 0 or 1 (corrupt)");
  if (clock.last_update_us < 0) {
    r.fail(41, "the life-long clock's last update " + std::to_string(clock.last_update_us) + " us is negative (corrupt)");
  }
  if (clock.timeout_clock_us < 0) {
    r.fail(49, "the life-long timeout clock " + std::to_string(clock.timeout_clock_us) + " us is negative (corrupt)");
  }
  if (!(tiling == expected)) {
    // The shortest form that reads back as the same double: 0.4000001 must not print as 0.400000.
    const auto metres = [](double v) {
      std::array<char, 32> buf{};
      const auto end = std::to_chars(buf.data(), buf.data() + buf.size(), v).ptr;
      return std::string(buf.data(), end);
    };
    r.fail(12, "the map has grid.resolution_m " + metres(tiling.resolution_m) + " and grid.tile_cells " +
                   std::to_string(tiling.tile_cells) + ", the configuration " + metres(expected.resolution_m) +
                   " and " + std::to_string(expected.tile_cells) +
                   " (a mismatched map: use the config it was made with)");
  }
  const std::size_t cells = static_cast<std::size_t>(tiling.tile_cells) * static_cast<std::size_t>(tiling.tile_cells);
  const bool camera_plane = version >= 3;
  // 3 layers × 4 planes, conflict_arrived, conflict_left, hidden (+ camera from version 3).
  const std::size_t map_tile_bytes = 8 + cells * 4 * (camera_plane ? 16 : 15) + 4;
  const std::size_t ll_tile_bytes = 8 + cells * (1 + 4 + 8 + 8) + 4;
  if (map_tiles > r.size() / map_tile_bytes + 1 || ll_tiles > r.size() / ll_tile_bytes + 1) {
    r.fail(r.pos(), "the header promises more tiles than the file can hold (truncated)");
  }

  StoredMap out{origin, GlobalMap(tiling), LifelongLayer(tiling)};
  for (std::uint64_t i = 0; i < map_tiles; ++i) {
    const std::size_t from = r.pos();
    r.begin_chunk();
    const TileCoord c{r.get<std::int32_t>("a map tile"), r.get<std::int32_t>("a map tile")};
    if (out.map.find_tile(c) != nullptr) r.fail(from, tile_name("map", c.tx, c.ty) + " appears twice");
    MapTile& t = out.map.insert_tile(c);
    get_grid(r, t.fused);
    get_grid(r, t.laser);
    get_grid(r, t.stereo);
    r.get_span(std::span<float>(t.conflict_arrived), "a map tile");
    r.get_span(std::span<float>(t.conflict_left), "a map tile");
    r.get_span(std::span<float>(t.hidden), "a map tile");
    if (camera_plane) r.get_span(std::span<float>(t.camera), "a map tile");  // else 1: no camera weight yet
    r.check(tile_name("map", c.tx, c.ty));
    check_tile_coord(r, from, "map", c, tiling);
    check_map_tile_values(r, from + 8, t, cells, camera_plane);
  }
  for (std::uint64_t i = 0; i < ll_tiles; ++i) {
    const std::size_t from = r.pos();
    r.begin_chunk();
    const TileCoord c{r.get<std::int32_t>("a life-long tile"), r.get<std::int32_t>("a life-long tile")};
    if (out.lifelong.find_tile(c) != nullptr) r.fail(from, tile_name("life-long", c.tx, c.ty) + " appears twice");
    LifelongTile& t = out.lifelong.insert_tile(c);
    r.get_span(std::span<std::uint8_t>(t.state), "a life-long tile");
    r.get_span(std::span<float>(t.accumulator_s), "a life-long tile");
    r.get_span(std::span<std::int64_t>(t.last_update_us), "a life-long tile");
    r.get_span(std::span<std::int64_t>(t.last_clock_us), "a life-long tile");
    r.check(tile_name("life-long", c.tx, c.ty));
    check_tile_coord(r, from, "life-long", c, tiling);
    check_lifelong_tile_values(r, from + 8, t, cells, clock);
  }
  const std::size_t trailer_at = r.pos();
  r.begin_chunk();
  char end_magic[8];
  r.get_raw(end_magic, sizeof(end_magic), "the trailer");
  if (std::memcmp(end_magic, kEndMagic, sizeof(end_magic)) != 0) r.fail(trailer_at, "no trailer where one should be (corrupt)");
  const auto total = r.get<std::uint64_t>("the trailer");
  r.check("the trailer");
  if (total != trailer_at) r.fail(trailer_at, "the trailer's length does not match (corrupt)");
  if (r.pos() != r.size()) r.fail(r.pos(), "unexpected bytes after the trailer");
  out.lifelong.set_clock(clock);
  return out;
}

}  // namespace evigrid
