// libFuzzer target for the candump-log reader and the CAN odometry decoding behind `evigrid replay`
// of a log's can/candump.log (drivers/can/candump_log.cpp, frame_handler.cpp, signal.cpp). The
// input is written as a log file and decoded with the default can.odometry signals (the LD-MRS
// ego-motion frames 0x303 / 0x306). Invariants (a violation traps):
//  * the reader never throws for a readable file and never crashes; every line is a frame, a
//    counted malformed line or a counted other-interface line;
//  * each line that parses formats back (format_candump_line) into a line that parses to the same
//    frame (id, flags, length, raw DLC, data, stamp);
//  * odometry values are finite.
// Built only with EVIGRID_FUZZ=ON; run by tools/fuzz.sh --target fuzz_candump.
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "drivers/can/candump_log.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace can = evigrid::drivers::can;

namespace {

using evigrid::fuzz::check;

bool same(const can::CanFrame& a, const can::CanFrame& b) {
  return a.stamp == b.stamp && a.id == b.id && a.extended == b.extended && a.remote == b.remote && a.error == b.error &&
         a.fd == b.fd && a.len == b.len && a.len8_dlc == b.len8_dlc && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = [] {
    spdlog::set_level(spdlog::level::off);  // malformed lines are logged; the counts are checked
    return true;
  }();
  (void)quiet;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t lines = 0;
  std::size_t parsed = 0;
  for (std::size_t at = 0; at < text.size(); ++lines) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    std::string error;
    const auto frame = can::parse_candump_line(line, &error);
    if (!frame) continue;
    ++parsed;
    const std::string again = can::format_candump_line(*frame, "can0");
    const auto back = can::parse_candump_line(again, &error);
    if (!back.has_value() || !same(*frame, *back)) {
      std::fprintf(stderr, "line: %.*s\nformatted: %s\n", static_cast<int>(line.size()), line.data(), again.c_str());
    }
    check(back.has_value() && same(*frame, *back), "a parsed line formats back into the same frame");
  }
  static const std::string file = evigrid::fuzz::scratch_path("candump").string();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    check(static_cast<bool>(out), "the input file is written");
  }
  can::CandumpOdometry r;
  try {
    r = can::odometry_from_candump(file, can::CanConfig{});
  } catch (const std::runtime_error& e) {
    // The one refusal: a file in which not one line is a frame.
    check(parsed == 0 && std::string_view(e.what()).find("no line is a candump -l frame") != std::string_view::npos,
          "only a file without a single frame line is refused");
    return 0;
  }
  check(r.stats.frames + r.stats.malformed + r.stats.other_interface <= r.stats.lines, "every line is accounted for");
  for (const evigrid::Odometry& o : r.odometry) {
    check(std::isfinite(o.speed_mps) && std::isfinite(o.yaw_rate_radps), "odometry values are finite");
  }
  return 0;
}
