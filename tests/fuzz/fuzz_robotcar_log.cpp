// libFuzzer target for the RobotCar log reader (drivers/replay/robotcar_reader.cpp): the index
// and text files a downloaded or hand-made log folder holds. The input is cut at each 0x01 byte
// into, in this order, gps/ins.csv, ldmrs.timestamps, stereo.timestamps, vo/vo.csv,
// extrinsics/ldmrs.txt, models/stereo_wide_left.txt and the LD-MRS scan file of the first listed
// scan; parts the input does not reach keep a valid file (a simulated log's), so each part is
// fuzzed on its own as well as together. Invariants (a violation traps):
//  * opening the folder gives a log or throws LogError, nothing else, and never crashes;
//  * per stream: the samples listed plus the lines refused never exceed the index's lines;
//    listed stamps strictly increase (the reader's own promise);
//  * reading the first scan gives kOk with one point per 24 bytes, or a refusal saying why.
// (Non-finite coordinates are passed on: the laser model rejects and counts them.)
// Built only with EVIGRID_FUZZ=ON; run by tools/fuzz.sh --target fuzz_robotcar_log.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "drivers/replay/robotcar_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace fs = std::filesystem;
namespace rp = evigrid::drivers::replay;

namespace {

using evigrid::fuzz::check;

constexpr std::string_view kIns =
    "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,velocity_north,"
    "velocity_east,velocity_down,roll,pitch,yaw\n"
    "1418381798000000,INS_SOLUTION_GOOD,51.75,-1.25,62.6,5735248.27,620348.51,-62.62,30U,0,0,0,-0.0095,0.03,0.005\n"
    "1418381798020000,INS_SOLUTION_GOOD,51.75,-1.25,62.6,5735248.37,620348.51,-62.62,30U,5,0,0,-0.0095,0.03,0.005\n";
constexpr std::string_view kLdmrsIndex = "1418381798003000 1\n1418381798083000 1\n";
constexpr std::string_view kStereoIndex = "1418381798001000 1\n1418381798063500 1\n";
constexpr std::string_view kVo = "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n"
                                 "1418381798063500,1418381798001000,0.3,0,0,0,0,0.001\n";
constexpr std::string_view kLdmrsExtrinsics = "1.5349 0.009 1.3777 0.0205 0.0767 -0.0299\n";
constexpr std::string_view kCamera = "983.044 983.044 643.647 493.379\n0 0 1 0\n1 0 0 0\n0 1 0 0\n0 0 0 1\n";
constexpr std::string_view kInsExtrinsics = "-1.7132 0.1181 1.1948 -0.0125 0.0058 0.0\n";
constexpr std::string_view kRight = "983.044 983.044 643.647 493.379\n0 0 1 0\n1 0 0 0.24\n0 1 0 0\n0 0 0 1\n";
// One LD-MRS point 10 m ahead (a RobotCar .bin: float64 x y z per point, 24 bytes, no header).
const std::string kScan = [] {
  const std::array<double, 3> p{10.0, 0.5, 0.2};
  return std::string(reinterpret_cast<const char*>(p.data()), sizeof(p));
}();

void put(const fs::path& file, std::string_view text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  check(static_cast<bool>(out), "a log file is written");
}

std::size_t lines_of(std::string_view text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + (text.empty() || text.back() == '\n' ? 0 : 1);
}

template <class Stamps>
void check_stream(const Stamps& stamps, const rp::StreamStats& stats, std::size_t lines, const char* what) {
  check(stats.listed == stamps.size(), what);
  check(stats.listed + stats.skipped_lines <= lines, what);
  for (std::size_t i = 1; i < stamps.size(); ++i) check(stamps[i - 1] < stamps[i], what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path folder = [] {
    spdlog::set_level(spdlog::level::off);  // skipped lines are logged; the counts are checked
    return evigrid::fuzz::scratch_path("robotcar");
  }();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::array<std::string_view, 7> part{kIns, kLdmrsIndex, kStereoIndex, kVo, kLdmrsExtrinsics, kCamera, kScan};
  std::size_t at = 0;
  for (std::size_t k = 0; k < part.size() && at <= input.size(); ++k) {
    const std::size_t end = std::min(input.find('\x01', at), input.size());
    part[k] = input.substr(at, end - at);
    at = end + 1;
  }
  fs::remove_all(folder);
  put(folder / "gps/ins.csv", part[0]);
  put(folder / "ldmrs.timestamps", part[1]);
  put(folder / "stereo.timestamps", part[2]);
  put(folder / "vo/vo.csv", part[3]);
  put(folder / "extrinsics/ldmrs.txt", part[4]);
  put(folder / "extrinsics/ins.txt", kInsExtrinsics);
  put(folder / "models/stereo_wide_left.txt", part[5]);
  put(folder / "models/stereo_wide_right.txt", kRight);
  try {
    rp::RobotcarLog log = rp::RobotcarLog::open(folder);
    check_stream(log.ldmrs_stamps(), log.ldmrs_stats(), lines_of(part[1]), "ldmrs.timestamps counts");
    check_stream(log.stereo_stamps(), log.stereo_stats(), lines_of(part[2]), "stereo.timestamps counts");
    check(log.ins().size() + log.ins_stats().skipped_lines <= lines_of(part[0]), "ins.csv counts");
    if (!log.ldmrs_stamps().empty()) {
      put(log.ldmrs_file(0), part[6]);
      evigrid::LaserScan scan;
      std::string why;
      const rp::ReadStatus s = log.read_ldmrs(0, scan, &why);
      check(s == rp::ReadStatus::kOk || !why.empty(), "a refused scan says why");
      check(s != rp::ReadStatus::kOk || scan.points.size() == part[6].size() / 24, "one point per 24 bytes");
    }
  } catch (const rp::LogError&) {
    // refused, naming the file: what an unusable log must get
  }
  return 0;
}
